//! Each shader's checks, from its bytes alone: `wgsl:` (naga's parse and validation),
//! `entry-points:`, and where the plan has them `interface:` (the shader against the Rust's
//! layouts, [`crate::interface`]) and `bounds:` (the compute entry point's length guard). No
//! cargo, no GPU: the part of a check untrusted text reaches first, which the fuzz target
//! drives through [`crate::shader_report`].

use crate::course::ExerciseSpec;
use crate::diagnostic::Severity;
use crate::plan;
use crate::report::{CheckResult, Diagnosis};
use crate::submission::SourceFile;
use crate::wgsl;

/// Fills in each shader's planned checks (`wgsl:`, `entry-points:`, and where planned
/// `interface:` and `bounds:`). Returns what keeps the scenes from running, in the course's
/// words: the first failed check that the run needs (invalid WGSL, a missing entry point, a
/// missing `arrayLength` guard), or `None`. An interface mismatch does not stop the run: the
/// scenes then show what it does. [`crate::shader_report`] drives it for the fuzz target.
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
