//! The checks of the stages before a run: the files are there, each shader's checks
//! (`wgsl:`, `entry-points:`, `interface:`, `bounds:`; kata-plan's `shader_checks`, which
//! the fuzz target drives without this crate), the Rust builds. `engine.rs` fills them in as
//! it goes; each returns the planned check (`plan.rs`) with its verdict.
//!
//! Below both the stages (`engine.rs`) and the grading (`grade.rs`): `grade::shader_checks`
//! is re-exported there under its old path.

use crate::cargo_build::BuildOutcome;
use crate::course::ExerciseSpec;
use crate::diagnostic::{Diagnostic, Severity};
use crate::plan;
use crate::report::{CheckResult, Diagnosis};

pub use crate::shader_checks::shader_checks;
use crate::submission::Submission;

pub(crate) fn files_check(
    exercise: &ExerciseSpec,
    submission: &Submission,
    missing: Vec<Diagnostic>,
) -> CheckResult {
    let check = crate::plan::files();
    if missing.is_empty() {
        let names: Vec<String> = std::iter::once("src/main.rs".to_string())
            .chain(exercise.shaders.iter().map(|s| s.file.clone()))
            .collect();
        return check.pass(format!(
            "Found {} in {}.",
            names.join(" and "),
            submission.display
        ));
    }
    let mut check = check.fail(
        missing
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
            + ".",
    );
    check.hints = missing.iter().flat_map(|d| d.hints.clone()).collect();
    check.diagnostics = missing;
    check
}

pub(crate) fn build_check(outcome: &BuildOutcome) -> CheckResult {
    let seconds = outcome.duration.as_secs_f64();
    let mut check = plan::build();
    check = if outcome.binary.is_some() && outcome.cached {
        check.pass("Unchanged since it last built: reused that build.")
    } else if outcome.binary.is_some() {
        check.pass(format!("cargo build succeeded ({seconds:.1} s)."))
    } else if let Some(first) = outcome
        .diagnostics
        .iter()
        .find(|d| d.severity == Severity::Error)
    {
        let errors = outcome
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        let at = first
            .position()
            .map(|p| format!(" at {p}"))
            .unwrap_or_default();
        check
            .fail(format!(
                "The Rust code does not compile: {errors} error(s); the first is `{}`{at}.",
                first.message
            ))
            .diagnose(Diagnosis::CompileError)
            .hint("Fix the first error first: later ones often follow from it.")
    } else {
        check.fail(format!(
            "cargo build failed without a compiler error:\n{}",
            outcome.cargo_error.clone().unwrap_or_default()
        ))
    };
    check.diagnostics = outcome.diagnostics.clone();
    check
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Verdict;
    use std::time::Duration;

    fn outcome(
        diagnostics: Vec<Diagnostic>,
        binary: bool,
        cargo_error: Option<&str>,
    ) -> BuildOutcome {
        BuildOutcome {
            binary: binary.then(|| std::path::PathBuf::from("/nonexistent/kata-ex2")),
            diagnostics,
            cargo_error: cargo_error.map(str::to_string),
            duration: Duration::from_millis(2_400),
            cached: false,
        }
    }

    #[test]
    fn a_build_check_names_the_first_compiler_error_and_where_it_is() {
        let warning = Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error("unused variable `x`")
        };
        let first = Diagnostic::error("mismatched types").at(
            "exercises/ex2/src/main.rs",
            Some(12),
            Some(5),
        );
        let second = Diagnostic::error("cannot find value `y`");
        let check = build_check(&outcome(vec![warning, first, second], false, None));
        assert_eq!(check.verdict, Verdict::Fail);
        assert_eq!(
            check.message,
            "The Rust code does not compile: 2 error(s); the first is `mismatched types` at \
             exercises/ex2/src/main.rs:12:5."
        );
        assert_eq!(check.diagnosis, Some(Diagnosis::CompileError));
        assert_eq!(
            check.diagnostics.len(),
            3,
            "every diagnostic is kept for the report"
        );

        let cargo = build_check(&outcome(
            Vec::new(),
            false,
            Some("error: failed to parse manifest"),
        ));
        assert_eq!(cargo.verdict, Verdict::Fail);
        assert!(
            cargo.message.ends_with("error: failed to parse manifest"),
            "{}",
            cargo.message
        );

        assert!(build_check(&outcome(Vec::new(), true, None))
            .message
            .contains("2.4 s"));
        let cached = BuildOutcome {
            cached: true,
            ..outcome(Vec::new(), true, None)
        };
        assert!(build_check(&cached)
            .message
            .starts_with("Unchanged since it last built"));
    }
}
