//! What a stub must carry for a student: `TODO(EX)` markers in every file where the solution has
//! a region to fill in, and hints in the course's declared hint source (the `hints` list of
//! `harness/course/EX.toml`, which `check` shows and `harness hint` reads).

use super::layout::list_exercise;
use super::Finding;
use crate::course::ExerciseSpec;
use crate::markers;
use std::path::Path;

/// TODO markers of one stub: at least one `TODO(EX)` in the stub, and one in every stub file
/// whose solution marks a region (the student must be told where to work).
pub fn check_todos(stub_dir: &Path, solution_dir: &Path, exercise: &ExerciseSpec) -> Vec<Finding> {
    let id = &exercise.id;
    let marker = format!("TODO({id})");
    let mut findings = Vec::new();
    let mut any = false;
    for file in list_exercise(stub_dir, exercise).sources {
        let stub = std::fs::read_to_string(stub_dir.join(&file)).unwrap_or_default();
        let has = stub.contains(&marker);
        any |= has;
        let regions = std::fs::read_to_string(solution_dir.join(&file))
            .ok()
            .and_then(|s| markers::parse(&s).ok().map(|m| m.regions()))
            .unwrap_or(0);
        if regions > 0 && !has {
            findings.push(Finding::new(
                "todo",
                format!("exercises/{id}/{file}"),
                format!(
                    "has no `{marker}` comment, but its solution marks {regions} region(s) to fill \
                     in: say there what to write and where the course teaches it"
                ),
            ));
        }
    }
    if !any {
        findings.push(Finding::new(
            "todo",
            format!("exercises/{id}"),
            format!("has no `{marker}` comment in any file"),
        ));
    }
    findings
}

/// The exercise's hints: at least one, none blank, none repeated.
pub fn check_hints(exercise: &ExerciseSpec) -> Vec<Finding> {
    let id = &exercise.id;
    let path = format!("harness/course/{id}.toml");
    let mut findings = Vec::new();
    if exercise.hints.is_empty() {
        findings.push(Finding::new(
            "hints",
            path.clone(),
            "declares no hints: add `hints = [...]`, gentlest first",
        ));
    }
    for (i, hint) in exercise.hints.iter().enumerate() {
        if hint.trim().is_empty() {
            findings.push(Finding::new(
                "hints",
                path.clone(),
                format!("hint {} is blank", i + 1),
            ));
        } else if exercise.hints[..i].contains(hint) {
            findings.push(Finding::new(
                "hints",
                path.clone(),
                format!("hint {} repeats an earlier one", i + 1),
            ));
        }
    }
    findings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::Course;

    #[test]
    fn missing_blank_and_repeated_hints_are_findings() {
        let course = Course::load().unwrap();
        let mut ex = course.exercise("ex2").unwrap().clone();
        assert!(check_hints(&ex).is_empty(), "the course's own hints pass");
        ex.hints = vec!["a".into(), " ".into(), "a".into()];
        let messages: Vec<String> = check_hints(&ex).into_iter().map(|f| f.message).collect();
        assert_eq!(
            messages,
            ["hint 2 is blank", "hint 3 repeats an earlier one"]
        );
        ex.hints.clear();
        assert!(check_hints(&ex)[0].message.contains("declares no hints"));
    }
}
