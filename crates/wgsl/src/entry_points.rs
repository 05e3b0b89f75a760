//! Does the shader have the entry points the exercise's Rust code asks for, by name and stage?
//!
//! A misnamed entry point only fails later, when wgpu creates the pipeline; here it gets a
//! message naming both spellings, at the line of the function the student wrote.

use naga::{Module, ShaderStage};

use super::names::is_near;
use super::render::{to_diagnostic, Finding};
use super::source::{all_fns, attributes_before, tokens};
use super::validate_cx::stage_word;
use kata_diagnostic::Diagnostic;

/// What an exercise requires of a shader: an entry point by name and stage.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EntryPointSpec {
    pub name: String,
    pub stage: naga::ShaderStage,
}

impl EntryPointSpec {
    pub fn new(name: impl Into<String>, stage: naga::ShaderStage) -> Self {
        EntryPointSpec {
            name: name.into(),
            stage,
        }
    }
}

/// `"vertex"`, `"fragment"` or `"compute"` (as exercise metadata spells stages).
pub fn parse_stage(s: &str) -> Option<ShaderStage> {
    match s.trim().to_ascii_lowercase().as_str() {
        "vertex" | "vs" => Some(ShaderStage::Vertex),
        "fragment" | "fs" => Some(ShaderStage::Fragment),
        "compute" | "cs" => Some(ShaderStage::Compute),
        _ => None,
    }
}

/// The attribute that marks a stage.
fn stage_attr(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "@vertex",
        ShaderStage::Fragment => "@fragment",
        ShaderStage::Compute => "@compute",
    }
}

/// The first line of an entry point of this stage, as the course writes it.
fn signature(spec: &EntryPointSpec) -> String {
    let n = &spec.name;
    match spec.stage {
        ShaderStage::Vertex => format!("@vertex\nfn {n}(in: VertexInput) -> VertexOutput {{"),
        ShaderStage::Fragment => {
            format!("@fragment\nfn {n}(in: VertexOutput) -> @location(0) vec4<f32> {{")
        }
        ShaderStage::Compute => {
            format!("@compute @workgroup_size(64)\nfn {n}(@builtin(global_invocation_id) id: vec3<u32>) {{")
        }
    }
}

/// Missing or misnamed entry points, as diagnostics on `display_path` (at the misnamed
/// function's line when there is one).
pub fn check_entry_points(
    display_path: &str,
    source: &str,
    module: &Module,
    required: &[EntryPointSpec],
) -> Vec<Diagnostic> {
    // Lines and columns as `check_wgsl` counts them: without a byte-order mark.
    let source = source.strip_prefix('\u{feff}').unwrap_or(source);
    let toks = tokens(source);
    let fns = all_fns(&toks);
    let line_of = |name: &str| {
        fns.iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, i)| toks[i].range())
    };
    let satisfied = |s: &EntryPointSpec| {
        module
            .entry_points
            .iter()
            .any(|e| e.name == s.name && e.stage == s.stage)
    };
    // A function that another requirement names is not a typo of this one (`fs_main` is one
    // edit from `vs_main`).
    let claimed = |name: &str| required.iter().any(|s| s.name == name);

    let mut out = Vec::new();
    for spec in required.iter().filter(|s| !satisfied(s)) {
        let want = format!("`{} fn {}`", stage_attr(spec.stage), spec.name);
        let finding = if let Some(ep) = module.entry_points.iter().find(|e| e.name == spec.name) {
            Finding::new(format!(
                "`{}` is marked `{}`, but the exercise expects it to be a {} entry point ({want})",
                spec.name,
                stage_attr(ep.stage),
                stage_word(spec.stage)
            ))
            .hint(format!(
                "replace `{}` with `{}` above `fn {}`",
                stage_attr(ep.stage),
                stage_attr(spec.stage),
                spec.name
            ))
            .labels_at(line_of(&spec.name), "wrong stage")
        } else if let Some(&(_, at)) = fns.iter().find(|(n, _)| *n == spec.name) {
            // The function exists but is not an entry point: the stage attribute is missing.
            Finding::new(format!(
                "`fn {}` is not marked `{}`, so it is not an entry point",
                spec.name,
                stage_attr(spec.stage)
            ))
            .hint(format!(
                "put `{}` on the line above `fn {}`",
                stage_attr(spec.stage),
                spec.name
            ))
            .labels_at(Some(toks[at].range()), "not an entry point")
        } else if let Some((found, at, stage)) = near_miss(spec, &fns, &toks, module, &claimed) {
            let mut f = Finding::new(format!("found `{found}`, the exercise expects `{}`", spec.name))
                .hint(format!("rename `fn {found}` to `fn {}`: the Rust code asks for the entry point by this name", spec.name))
                .labels_at(Some(toks[at].range()), format!("expected `{}`", spec.name));
            if stage != Some(spec.stage) {
                f = f.hint(format!("and mark it `{}`", stage_attr(spec.stage)));
            }
            f
        } else {
            Finding::new(format!("no {want} in {display_path}")).hint(format!(
                "add an entry point that starts:\n{}",
                signature(spec)
            ))
        };
        out.push(to_diagnostic(display_path, source, finding));
    }
    out
}

/// A function or entry point whose name is a near miss of the required one: case or a couple
/// of typos apart, or else the only unclaimed entry point of the required stage.
fn near_miss<'s>(
    spec: &EntryPointSpec,
    fns: &[(&'s str, usize)],
    toks: &[super::source::Token],
    module: &Module,
    claimed: &dyn Fn(&str) -> bool,
) -> Option<(&'s str, usize, Option<ShaderStage>)> {
    let stage_of = |name: &str| {
        module
            .entry_points
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.stage)
    };
    let stage_from_attrs = |at: usize| -> Option<ShaderStage> {
        attributes_before(toks, at.checked_sub(1)?)
            .iter()
            .find_map(|a| super::entry_points::parse_stage(a))
    };
    let candidates: Vec<(&str, usize, Option<ShaderStage>)> = fns
        .iter()
        .filter(|(n, _)| !claimed(n))
        .map(|&(n, at)| (n, at, stage_of(n).or_else(|| stage_from_attrs(at))))
        .collect();
    // An entry point of another stage is that stage's shader, not a typo (`fs_main` is one edit
    // from `cs_main`), unless only the case differs.
    let plausible = |(n, _, st): &&(&str, usize, Option<ShaderStage>)| {
        st.is_none() || *st == Some(spec.stage) || n.eq_ignore_ascii_case(&spec.name)
    };
    // Prefer candidates already of the right stage, then the closest spelling.
    let mut near: Vec<_> = candidates
        .iter()
        .filter(|c| is_near(c.0, &spec.name))
        .filter(plausible)
        .collect();
    near.sort_by_key(|(n, _, st)| {
        (
            *st != Some(spec.stage),
            super::names::edit_distance(&n.to_lowercase(), &spec.name.to_lowercase()),
        )
    });
    if let Some(&&c) = near.first() {
        return Some(c);
    }
    let same_stage: Vec<_> = candidates
        .iter()
        .filter(|(_, _, st)| *st == Some(spec.stage))
        .collect();
    match same_stage.as_slice() {
        [only] => Some(**only),
        _ => None,
    }
}

impl Finding {
    fn labels_at(self, range: Option<std::ops::Range<usize>>, text: impl Into<String>) -> Self {
        match range {
            Some(r) => self.label(r, text),
            None => self,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_stage_names() {
        assert_eq!(parse_stage("Vertex"), Some(ShaderStage::Vertex));
        assert_eq!(parse_stage("compute"), Some(ShaderStage::Compute));
        assert_eq!(parse_stage("geometry"), None);
    }
}
