//! The path from a WGSL file's bytes to a rendered report, without cargo or Vulkan: the part of
//! a check that untrusted text reaches first. The fuzz target (`fuzz/`) and the regression tests
//! of its findings (`harness/tests/fuzz_regressions.rs`) both drive it, so a finding is
//! reproduced by the same code that found it.

use crate::course::{Course, ExerciseSpec};
use crate::render::{self, style::Style, Format};
use crate::report::{CheckResult, GradeReport, Timings};
use crate::submission::SourceFile;

/// Every output format, in the order they are rendered.
pub const FORMATS: [Format; 5] = [
    Format::Text,
    Format::Json,
    Format::Gradescope,
    Format::Classroom,
    Format::Junit,
];

/// What one WGSL file became.
#[derive(Debug)]
pub struct ShaderReport {
    /// The report holding the `wgsl:` and `entry-points:` checks.
    pub report: GradeReport,
    /// The report rendered in each of [`FORMATS`], in that order.
    pub rendered: Vec<String>,
}

/// The exercises that have a WGSL file, with the file's name: the fuzz target picks one by its
/// first byte so every exercise's entry-point rules are reached.
pub fn shader_exercises(course: &Course) -> Vec<(&ExerciseSpec, String)> {
    course
        .exercises
        .iter()
        .flat_map(|e| e.shaders.iter().map(move |s| (e, s.file.clone())))
        .collect()
}

/// Checks `bytes` as the exercise's shader `file` (the others present and valid, so only this
/// file can fail) and renders the report in every format.
pub fn check_and_render(exercise: &ExerciseSpec, file: &str, bytes: &[u8]) -> ShaderReport {
    let files: Vec<SourceFile> = exercise
        .shaders
        .iter()
        .filter(|s| s.file == file)
        .map(|s| SourceFile {
            relative: s.file.clone(),
            display: format!("submission/{}", s.file),
            bytes: bytes.to_vec(),
        })
        .collect();
    let mut checks: Vec<CheckResult> = Vec::new();
    crate::shader_checks::shader_checks(exercise, &files, &mut checks);
    let report = GradeReport::new(
        &exercise.id,
        &exercise.title,
        "submission".to_string(),
        None,
        checks,
        Timings::default(),
    );
    let style = Style::plain();
    let rendered = FORMATS
        .iter()
        .map(|&f| render::reports(f, std::slice::from_ref(&report), &style))
        .collect();
    ShaderReport { report, rendered }
}

/// The promises a report of one shader keeps, whatever the bytes: a `wgsl:` check that fails
/// exactly when there is an error diagnostic, every failing check with a message, and JSON that
/// reads back as the same report. Returns the first promise broken.
pub fn broken_promise(out: &ShaderReport) -> Option<String> {
    let report = &out.report;
    let Some(wgsl) = report
        .checks
        .iter()
        .find(|c| matches!(c.name, crate::check_id::CheckId::Wgsl(_)))
    else {
        return Some("no wgsl: check in the report".into());
    };
    let errors = wgsl
        .diagnostics
        .iter()
        .any(|d| d.severity == crate::diagnostic::Severity::Error);
    if errors == wgsl.passed {
        return Some(format!(
            "wgsl check passed={} with error diagnostics={errors}",
            wgsl.passed
        ));
    }
    for c in &report.checks {
        if !c.passed && c.message.trim().is_empty() {
            return Some(format!("check {} failed without a message", c.name));
        }
        for d in &c.diagnostics {
            if d.message.trim().is_empty() {
                return Some(format!(
                    "check {} has a diagnostic without a message",
                    c.name
                ));
            }
        }
    }
    if out.rendered.iter().any(|r| r.trim().is_empty()) {
        return Some("a format rendered nothing".into());
    }
    match serde_json::from_str::<GradeReport>(&out.rendered[1]) {
        Ok(back) if back == *report => None,
        Ok(_) => Some("the JSON report reads back different".into()),
        Err(e) => Some(format!("the JSON report does not read back: {e}")),
    }
}
