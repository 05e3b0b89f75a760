//! The `interface:FILE` check of the report: one shader file against the submission's Rust.

use crate::course::{ExerciseSpec, ShaderSpec};
use crate::diagnostic::Severity;
use crate::report::{CheckResult, Diagnosis};
use crate::submission::SourceFile;

use super::{check, RustSide, ShaderFile};

/// The check for `spec`'s file, when it validated (naga's IR is needed); `None` otherwise.
/// A mismatch fails the check but does not stop the run: the student sees the scenes too.
pub fn grade_check(
    exercise: &ExerciseSpec,
    spec: &ShaderSpec,
    file: &SourceFile,
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    files: &[SourceFile],
) -> CheckResult {
    let rust = RustSide::of_submission(files);
    let vertex_of = |s: &ShaderSpec| {
        s.entry_points
            .iter()
            .find(|e| e.stage.to_naga() == naga::ShaderStage::Vertex)
            .map(|e| e.name.clone())
    };
    let vertex_files = exercise
        .shaders
        .iter()
        .filter(|s| vertex_of(s).is_some())
        .count();
    let vertex_entry = vertex_of(spec);
    let source = String::from_utf8_lossy(&file.bytes);
    let shader = ShaderFile {
        display: &file.display,
        source: &source,
        module,
        info,
        vertex_entry: vertex_entry.as_deref(),
    };
    let diagnostics = check(&shader, &rust, vertex_files);
    let result = crate::plan::interface(&spec.file);
    let errors: Vec<_> = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect();
    let mut result = match errors.first() {
        None => result.pass(
            "The shader's vertex inputs and bindings match the Rust's layouts (as far as the Rust writes them as literal values; computed ones are not checked).",
        ),
        Some(first) => {
            let at = first
                .position()
                .map(|p| format!(" at {p}"))
                .unwrap_or_default();
            result
                .fail(format!(
                    "{} mismatch(es) between the shader and the Rust; the first{at}: {}.",
                    errors.len().div_ceil(2).max(1),
                    first.message
                ))
                .diagnose(Diagnosis::InterfaceMismatch)
                .hint("Each mismatch is shown at both places: change whichever side is wrong.")
        }
    };
    result.diagnostics = diagnostics;
    result
}
