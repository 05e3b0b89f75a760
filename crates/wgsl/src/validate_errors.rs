//! naga's validation errors in course language: dispatch and the fallback (the context the
//! cases share is `validate_cx`).
//!
//! Validation errors are matched structurally (the enums are public), not by text; the
//! function- and interface-level cases live in `function_errors` and `interface_errors`.

use std::ops::Range;

use naga::valid::{Disalignment, GlobalVariableError, ValidationError};
use naga::{Module, WithSpan};

use super::render::Finding;
use super::source::tokens;
use super::types::handle_name;
use super::{function_errors, interface_errors};

// The context every translation shares and the helpers the function- and interface-level
// cases use (`validate_cx.rs`): below this dispatcher and those cases, so that neither imports
// the other.
use super::validate_cx::{capability, Cx, Owner};

/// Translates one validation error; `original` is naga's own drawing of it.
pub(crate) fn translate(
    src: &str,
    module: &Module,
    err: &WithSpan<ValidationError>,
    original: String,
) -> Finding {
    let spans = err
        .spans()
        .filter_map(|(span, label)| Some((span.to_range()?, label.clone())))
        .collect();
    let cx = Cx {
        src,
        toks: tokens(src),
        module,
        spans,
    };
    let mut owner = None;
    let translated = match err.as_inner() {
        ValidationError::EntryPoint {
            stage,
            name,
            source,
        } => {
            let ep = module
                .entry_points
                .iter()
                .find(|e| e.name == *name && e.stage == *stage);
            ep.and_then(|ep| {
                let o = Owner {
                    name: &ep.name,
                    stage: Some(ep.stage),
                    fun: &ep.function,
                };
                owner = Some(o);
                interface_errors::entry_point(&cx, ep, o, source)
            })
        }
        ValidationError::Function {
            handle,
            name,
            source,
        } => module.functions.try_get(*handle).ok().and_then(|fun| {
            let o = Owner {
                name,
                stage: None,
                fun,
            };
            owner = Some(o);
            function_errors::function(&cx, o, source)
        }),
        ValidationError::GlobalVariable { name, source, .. } => global(&cx, name, source),
        _ => None,
    };
    let mut f = translated.unwrap_or_else(|| fallback(&cx, owner, err));
    if f.labels.is_empty() {
        if let Some(r) = best_span(&cx).or_else(|| owner.and_then(|o| cx.fn_name_range(o.name))) {
            f.labels.push((r, "here".into()));
        }
    }
    f.original(original)
}

/// naga's most specific span: skip the whole-function context it adds around function errors.
fn best_span(cx: &Cx) -> Option<Range<usize>> {
    cx.spans
        .iter()
        .find(|(_, l)| !l.starts_with("naga::Function"))
        .or(cx.spans.first())
        .map(|(r, _)| r.clone())
}

/// naga's innermost cause, with handles replaced by the source they came from and IR dumps by
/// WGSL type names, prefixed with the function it happened in.
fn fallback(cx: &Cx, owner: Option<Owner>, err: &WithSpan<ValidationError>) -> Finding {
    let mut cause: &dyn std::error::Error = err.as_inner();
    while let Some(next) = cause.source() {
        cause = next;
    }
    let mut text = super::types::humanize_dumps(&cause.to_string());
    for (range, label) in &cx.spans {
        let Some(handle) = label.strip_prefix("naga::Expression ") else {
            continue;
        };
        // Prefer the `let` name bound to the expression: that is what the student wrote.
        let index: Option<usize> = handle.trim_matches(['[', ']']).parse().ok();
        let named = owner.and_then(|o| {
            o.fun
                .named_expressions
                .iter()
                .find(|(h, _)| Some(h.index()) == index)
                .map(|(_, n)| n.as_str())
        });
        if let Some(code) = named.or_else(|| cx.src.get(range.clone())) {
            text = text.replace(handle, &format!("`{code}`"));
        }
    }
    let message = match owner {
        Some(o) => format!("in {}: {}", o.describe(), lower_first(&text)),
        None => text,
    };
    Finding::new(message)
}

fn lower_first(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(first) if !s.starts_with("WGSL") => first.to_lowercase().chain(c).collect(),
        Some(_) => s.to_string(),
        None => String::new(),
    }
}

/// Errors in a module-scope `var` declaration.
fn global(cx: &Cx, name: &str, err: &GlobalVariableError) -> Option<Finding> {
    match *err {
        GlobalVariableError::Alignment(naga::AddressSpace::Uniform, ty, Disalignment::ArrayStride { stride, .. }) => {
            let ty = handle_name(cx.module, ty);
            Some(
                Finding::new(format!(
                    "in a uniform buffer every array element must start on a 16-byte boundary, but `{name}: {ty}` packs its elements every {stride} bytes"
                ))
                .hint(format!("bind it as a storage buffer, which has no such rule: `var<storage, read> {name}: {ty};` (and a storage binding in the Rust layout)"))
                .hint("or pad each element to 16 bytes, e.g. `array<vec4<f32>, N>`, and use `.x` of each element"),
            )
        }
        GlobalVariableError::Alignment(naga::AddressSpace::Uniform, _, ref d) => Some(
            Finding::new(format!("`{name}` breaks the uniform buffer layout rules: {d}"))
                .hint("in uniform buffers, vec3 and struct members align to 16 bytes; add padding fields or use a storage buffer (`var<storage, read>`)"),
        ),
        GlobalVariableError::InvalidBinding => Some(
            Finding::new(format!("`{name}` is a shader resource but has no `@group(..) @binding(..)`"))
                .hint(format!("write `@group(0) @binding(0)` before `var ... {name}`, with the numbers your Rust bind group layout uses")),
        ),
        GlobalVariableError::UnsupportedCapability(c) => Some(capability(c)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowers_only_the_first_letter() {
        assert_eq!(lower_first("The `if` condition"), "the `if` condition");
        assert_eq!(lower_first("WGSL says"), "WGSL says");
    }
}
