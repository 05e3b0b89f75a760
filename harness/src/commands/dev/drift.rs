//! Stubs cannot drift from their solutions: every graded source file of a stub must equal the
//! solution's outside the solution's `kata:solution` regions ([`crate::markers`]), and the two
//! `Cargo.toml`s may differ only in the package name.

use super::layout::list_exercise;
use super::Finding;
use crate::course::ExerciseSpec;
use crate::markers;
use std::path::Path;

/// Drift between `exercises/EX` and `solutions/EX`.
pub fn check(stub_dir: &Path, solution_dir: &Path, exercise: &ExerciseSpec) -> Vec<Finding> {
    let id = &exercise.id;
    let mut findings = Vec::new();
    let stub = list_exercise(stub_dir, exercise);
    let solution = list_exercise(solution_dir, exercise);
    for file in &solution.sources {
        if !stub.sources.contains(file) {
            findings.push(Finding::new(
                "drift",
                format!("exercises/{id}/{file}"),
                format!("is missing: solutions/{id}/{file} has no stub counterpart"),
            ));
        }
    }
    for file in &stub.sources {
        if !solution.sources.contains(file) {
            findings.push(Finding::new(
                "drift",
                format!("solutions/{id}/{file}"),
                format!("is missing: exercises/{id}/{file} has no solution counterpart"),
            ));
        }
    }
    for file in solution.sources.iter().filter(|f| stub.sources.contains(f)) {
        let (Ok(solution_text), Ok(stub_text)) = (
            std::fs::read_to_string(solution_dir.join(file)),
            std::fs::read_to_string(stub_dir.join(file)),
        ) else {
            findings.push(Finding::new(
                "drift",
                format!("{id}/{file}"),
                "cannot be read as UTF-8 text in the stub or the solution",
            ));
            continue;
        };
        if let Some(finding) = compare(id, file, &solution_text, &stub_text) {
            findings.push(finding);
        }
    }
    findings.extend(manifests(id, stub_dir, solution_dir));
    findings
}

/// One file's drift, if any.
pub fn compare(id: &str, file: &str, solution: &str, stub: &str) -> Option<Finding> {
    let marked = match markers::parse(solution) {
        Ok(m) => m,
        Err(e) => {
            return Some(Finding::new(
                "drift",
                format!("solutions/{id}/{file}:{}", e.line),
                e.message,
            ))
        }
    };
    if stub.lines().any(markers::is_marker_line) {
        return Some(Finding::new(
            "drift",
            format!("exercises/{id}/{file}"),
            "has a kata:solution marker: markers belong in the solution only (students never \
             see them)",
        ));
    }
    markers::conform(&marked, stub).err().map(|drift| {
        let at = drift
            .stub_line
            .map(|l| format!(" (stub line {l})"))
            .unwrap_or_default();
        Finding::new(
            "drift",
            format!("solutions/{id}/{file}:{}", drift.solution_line),
            format!(
                "exercises/{id}/{file} differs from its solution outside the solution regions{at}: \
                 {}. Put the part that differs between `{}` and `{}` lines in the solution \
                 (`cargo run -p harness -- dev mark {id}` marks every difference), or make the \
                 stub match",
                drift.message,
                markers::BEGIN,
                markers::END
            ),
        )
    })
}

/// The two manifests, with the `name = ...` line of `[package]` and comments set aside.
fn manifests(id: &str, stub_dir: &Path, solution_dir: &Path) -> Option<Finding> {
    let read = |dir: &Path| std::fs::read_to_string(dir.join("Cargo.toml")).ok();
    let (stub, solution) = (read(stub_dir)?, read(solution_dir)?);
    let without_name = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| !l.trim_start().starts_with("name =") && !l.trim_start().starts_with('#'))
            .map(|l| l.trim_end().to_string())
            .collect()
    };
    (without_name(&stub) != without_name(&solution)).then(|| {
        Finding::new(
            "drift",
            format!("exercises/{id}/Cargo.toml"),
            format!(
                "differs from solutions/{id}/Cargo.toml in more than the package name and comments: \
                 submissions build against one set of dependencies, so keep the two the same"
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stub_edit_outside_a_region_is_named_with_its_line() {
        let solution =
            "use x;\n// kata:solution begin\nfn f() {}\n// kata:solution end\nfn main() {}\n";
        assert_eq!(
            compare(
                "ex9",
                "src/main.rs",
                solution,
                "use x;\n// TODO\nfn main() {}\n"
            ),
            None
        );
        let finding = compare("ex9", "src/main.rs", solution, "use y;\nfn main() {}\n").unwrap();
        assert_eq!(finding.path, "solutions/ex9/src/main.rs:1");
        assert!(finding.message.contains("`use x;`"), "{}", finding.message);
        assert!(
            finding.message.contains("dev mark ex9"),
            "{}",
            finding.message
        );
    }

    #[test]
    fn markers_in_a_stub_are_drift() {
        let finding = compare("ex9", "a.wgsl", "x\n", "// kata:solution begin\n").unwrap();
        assert!(finding.message.contains("solution only"));
    }
}
