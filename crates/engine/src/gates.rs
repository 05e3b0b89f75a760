//! The checks of the stages before a run: the files are there, each shader's checks
//! (`wgsl:`, `entry-points:`, `interface:`, `bounds:`), the Rust builds. `engine.rs` fills them
//! in as it goes; each returns the planned check (`plan.rs`) with its verdict.
//!
//! Below both the stages (`engine.rs`) and the grading (`grade.rs`): `grade::shader_checks`
//! is re-exported there under its old path.

use crate::cargo_build::BuildOutcome;
use crate::course::ExerciseSpec;
use crate::diagnostic::{Diagnostic, Severity};
use crate::plan;
use crate::report::{CheckResult, Diagnosis};
use crate::submission::{SourceFile, Submission};
use crate::wgsl;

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

/// Fills in each shader's planned checks (`wgsl:`, `entry-points:`, and where planned
/// `interface:` and `bounds:`). Returns what keeps the scenes from running, in the course's
/// words: the first failed check that the run needs (invalid WGSL, a missing entry point, a
/// missing `arrayLength` guard), or `None`. An interface mismatch does not stop the run: the
/// scenes then show what it does. Public for [`crate::shader_report`], the path the fuzz
/// target drives.
pub fn shader_checks(
    exercise: &ExerciseSpec,
    files: &[SourceFile],
    checks: &mut Vec<CheckResult>,
) -> Option<String> {
    let mut blocking: Option<String> = None;
    let mut block = |why: String| {
        blocking.get_or_insert(why);
    };
    for spec in &exercise.shaders {
        let Some(file) = files.iter().find(|f| f.relative == spec.file) else {
            continue;
        };
        let outcome = wgsl::check_wgsl(&file.display, &file.bytes);
        let errors = outcome
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        let mut check = plan::wgsl(&spec.file);
        check = if errors == 0 {
            check.pass("No errors: it parses and its types check (naga, wgpu's WGSL compiler).")
        } else {
            block(format!(
                "Not run: fix the WGSL errors in {} above first.",
                spec.file
            ));
            let first = &outcome.diagnostics[0];
            let at = first
                .position()
                .map(|p| format!(" at {p}"))
                .unwrap_or_default();
            check.fail(format!("{}{at}.", first.message.trim_end_matches('.')))
        };
        check.diagnostics = outcome.diagnostics;
        checks.push(check);

        let not_valid = format!("Not run: {} is not valid WGSL (see above).", spec.file);
        let entry = plan::entry_points(&spec.file);
        let names = spec
            .entry_points
            .iter()
            .map(|e| format!("`{}`", e.name))
            .collect::<Vec<_>>()
            .join(" and ");
        let entry = match &outcome.module {
            None => entry.skip(not_valid.clone()),
            Some(module) => {
                let source = String::from_utf8_lossy(&file.bytes);
                let required: Vec<wgsl::EntryPointSpec> = spec
                    .entry_points
                    .iter()
                    .map(|e| wgsl::EntryPointSpec {
                        name: e.name.clone(),
                        stage: e.stage.to_naga(),
                    })
                    .collect();
                let found = wgsl::check_entry_points(&file.display, &source, module, &required);
                if found.is_empty() {
                    entry.pass(format!("Found {names}."))
                } else {
                    block(format!(
                        "Not run: {} lacks an entry point the course's Rust uses (above); add \
                         it first.",
                        spec.file
                    ));
                    let message = found
                        .iter()
                        .map(|d| d.message.trim_end_matches('.').to_string())
                        .collect::<Vec<_>>()
                        .join("; ");
                    let mut entry = entry
                        .fail(format!("{message}."))
                        .diagnose(Diagnosis::EntryPointMissing);
                    entry.diagnostics = found;
                    entry
                }
            }
        };
        checks.push(entry);

        // Reflection: the shader's interface against the Rust's layouts (`interface/`), where
        // the course file says the student writes the Rust.
        if exercise.interface_checked() {
            checks.push(match (&outcome.module, &outcome.info) {
                (Some(module), Some(info)) => {
                    crate::interface::grade_check(exercise, spec, file, module, info, files)
                }
                _ => plan::interface(&spec.file).skip(not_valid.clone()),
            });
        }

        if let Some(entry_point) = &spec.length_guard {
            let guard = plan::bounds(&spec.file);
            checks.push(match &outcome.module {
                None => guard.skip(not_valid.clone()),
                Some(module) => {
                    let source = String::from_utf8_lossy(&file.bytes);
                    match wgsl::missing_length_guard(&file.display, &source, module, entry_point) {
                        None => guard.pass(format!(
                            "`{entry_point}` returns early past the array's end."
                        )),
                        Some(d) => {
                            block(format!(
                                "Not run: {} is valid WGSL, but its compute entry point must \
                                 return early past the array's end (above); without that guard \
                                 the last workgroup would write out of bounds. Add the guard \
                                 first.",
                                spec.file
                            ));
                            let mut guard = guard
                                .fail(format!("{}.", d.message))
                                .diagnose(Diagnosis::MissingLengthGuard);
                            guard.diagnostics = vec![d];
                            guard
                        }
                    }
                }
            });
        }
    }
    blocking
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
