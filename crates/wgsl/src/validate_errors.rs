//! naga's validation errors in course language: dispatch, shared context and the fallback.
//!
//! Validation errors are matched structurally (the enums are public), not by text; the
//! function- and interface-level cases live in `function_errors` and `interface_errors`.

use std::ops::Range;

use naga::valid::{Capabilities, Disalignment, GlobalVariableError, ValidationError};
use naga::{Block, Function, Module, ShaderStage, Span, Statement, WithSpan};

use super::render::Finding;
use super::source::{find_fn, tokens, Token};
use super::types::handle_name;
use super::{function_errors, interface_errors};

/// What every translation may look at.
pub(crate) struct Cx<'a> {
    pub src: &'a str,
    pub toks: Vec<Token<'a>>,
    pub module: &'a Module,
    /// naga's spans with their labels (`naga::Expression [3]`, ...).
    pub spans: Vec<(Range<usize>, String)>,
}

/// The function an error is in.
#[derive(Clone, Copy)]
pub(crate) struct Owner<'a> {
    pub name: &'a str,
    pub stage: Option<ShaderStage>,
    pub fun: &'a Function,
}

impl Owner<'_> {
    /// "the vertex shader `vs_main`", "function `helper`".
    pub fn describe(&self) -> String {
        match self.stage {
            Some(s) => format!("the {} shader `{}`", stage_word(s), self.name),
            None => format!("function `{}`", self.name),
        }
    }
}

pub(crate) fn stage_word(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "vertex",
        ShaderStage::Fragment => "fragment",
        ShaderStage::Compute => "compute",
    }
}

impl<'a> Cx<'a> {
    /// The range of a function's name where it is defined, for errors without a span.
    pub fn fn_name_range(&self, name: &str) -> Option<Range<usize>> {
        find_fn(&self.toks, name).map(|p| self.toks[p.name].range())
    }
}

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

/// A shader that needs a device feature the default device lacks.
pub(crate) fn capability(c: Capabilities) -> Finding {
    let what = if c.contains(Capabilities::FLOAT64) {
        "`f64` needs the `SHADER_F64` device feature"
    } else if c.contains(Capabilities::PUSH_CONSTANT) {
        "`var<push_constant>` needs the `PUSH_CONSTANTS` device feature"
    } else if c.contains(Capabilities::SHADER_INT64) {
        "`i64`/`u64` need the `SHADER_INT64` device feature"
    } else if c.contains(Capabilities::PRIMITIVE_INDEX) {
        "`@builtin(primitive_index)` needs the `SHADER_PRIMITIVE_INDEX` device feature"
    } else {
        "this needs a device feature"
    };
    Finding::new(format!(
        "{what}, which the course's device (created with default features) does not have"
    ))
    .hint("use `f32`, `i32` and `u32` and plain WGSL: every exercise can be solved without extra features")
}

/// The span of the first statement in `block` (or nested blocks) that `want` accepts.
pub(crate) fn find_statement(block: &Block, want: &dyn Fn(&Statement) -> bool) -> Option<Span> {
    for (stmt, span) in block.span_iter() {
        if want(stmt) {
            return Some(*span);
        }
        let nested = match *stmt {
            Statement::Block(ref b) => find_statement(b, want),
            Statement::If {
                ref accept,
                ref reject,
                ..
            } => find_statement(accept, want).or_else(|| find_statement(reject, want)),
            Statement::Loop {
                ref body,
                ref continuing,
                ..
            } => find_statement(body, want).or_else(|| find_statement(continuing, want)),
            Statement::Switch { ref cases, .. } => {
                cases.iter().find_map(|c| find_statement(&c.body, want))
            }
            _ => None,
        };
        if nested.is_some() {
            return nested;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowers_only_the_first_letter() {
        assert_eq!(lower_first("The `if` condition"), "the `if` condition");
        assert_eq!(lower_first("WGSL says"), "WGSL says");
    }

    #[test]
    fn finds_nested_statements() {
        let src = "fn f(x: f32) -> f32 { if x > 0.0 { return 1.0; } return 2.0; }";
        let module = naga::front::wgsl::parse_str(src).unwrap();
        let (_, fun) = module.functions.iter().next().unwrap();
        let span = find_statement(&fun.body, &|s| matches!(s, Statement::Return { .. })).unwrap();
        assert_eq!(&src[span.to_range().unwrap()], "return 1.0;");
    }
}
