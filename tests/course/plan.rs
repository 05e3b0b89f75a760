//! The plan holds whatever a submission does: every exercise lists the same checks with the
//! same points for its solution, its stub and every way of failing (invalid WGSL, Rust that
//! does not compile, a program that panics, one that runs past the timeout), so that a class
//! summary, Gradescope's statistics and a CSV compare like with like.

use crate::support::{copy_tree, harness, root, walk};
use std::path::{Path, PathBuf};

/// The course's exercises, from the course itself (a new exercise is covered by its file).
fn exercises() -> Vec<harness::course::ExerciseSpec> {
    harness::course::Course::load().unwrap().exercises
}

/// (check name, its max_score) in report order, and the report's max_score.
fn shape(report: &serde_json::Value) -> (Vec<(String, f64)>, f64) {
    let checks = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                c["max_score"].as_f64().unwrap(),
            )
        })
        .collect();
    (checks, report["max_score"].as_f64().unwrap())
}

/// A copy of the exercise's solution, without solution markers, in a fresh folder.
fn solution_copy(exercise: &str, mode: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "shader-kata-plan-{}-{exercise}-{mode}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    copy_tree(&root().join("solutions").join(exercise), &dir);
    for file in walk(&dir) {
        if let Ok(text) = std::fs::read_to_string(&file) {
            std::fs::write(&file, harness::markers::strip(&text)).unwrap();
        }
    }
    dir
}

/// Puts `line` first in `fn main()`'s body.
fn at_start_of_main(dir: &Path, line: &str) {
    let main = dir.join("src/main.rs");
    let text = std::fs::read_to_string(&main).unwrap();
    let at = text.find("fn main()").expect("src/main.rs has fn main()");
    let brace = at + text[at..].find('{').unwrap() + 1;
    let edited = format!("{}\n    {line}\n{}", &text[..brace], &text[brace..]);
    std::fs::write(&main, edited).unwrap();
}

#[test]
fn every_way_of_failing_keeps_the_checks_and_the_points() {
    for exercise in exercises() {
        let id = exercise.id.as_str();
        let grade = |dir: &Path, extra: &[&str]| {
            let mut args = vec![
                "check",
                id,
                "--submission",
                dir.to_str().unwrap(),
                "--format",
                "json",
                "-q",
            ];
            args.extend_from_slice(extra);
            let run = harness(&args);
            assert!(run.code() <= 1, "{}", run.explain());
            (shape(&run.json()), run)
        };
        let solution = solution_copy(id, "solution");
        let (expected, run) = grade(&solution, &[]);
        assert_eq!(run.code(), 0, "{}", run.explain());

        let mut modes: Vec<(&str, PathBuf, Vec<&str>)> = Vec::new();
        modes.push(("stub", root().join("exercises").join(id), vec![]));
        if let Some(shader) = exercise.shaders.first() {
            let dir = solution_copy(id, "wgsl");
            let path = dir.join(&shader.file);
            let text = std::fs::read_to_string(&path).unwrap();
            std::fs::write(&path, format!("this is not WGSL\n{text}")).unwrap();
            modes.push(("invalid WGSL", dir, vec![]));
        }
        let dir = solution_copy(id, "compile");
        at_start_of_main(&dir, "let x: u32 = \"not a number\";");
        modes.push(("Rust that does not compile", dir, vec![]));
        let dir = solution_copy(id, "panic");
        at_start_of_main(&dir, "panic!(\"the plan test panics here\");");
        modes.push(("a panic", dir, vec![]));
        let dir = solution_copy(id, "timeout");
        at_start_of_main(
            &dir,
            "std::thread::sleep(std::time::Duration::from_secs(600));",
        );
        modes.push(("a timeout", dir, vec!["--timeout", "1"]));

        for (mode, dir, extra) in modes {
            let (got, run) = grade(&dir, &extra);
            assert_eq!(run.code(), 1, "{id}, {mode}: {}", run.explain());
            assert_eq!(got, expected, "{id}, {mode}: {}", run.explain());
            // Nothing is silently dropped: every check that did not run says why.
            for check in run.json()["checks"].as_array().unwrap() {
                assert!(
                    !check["message"].as_str().unwrap().is_empty(),
                    "{id}, {mode}: {check:#}"
                );
            }
        }
        for mode in ["solution", "wgsl", "compile", "panic", "timeout"] {
            let _ = std::fs::remove_dir_all(std::env::temp_dir().join(format!(
                "shader-kata-plan-{}-{id}-{mode}",
                std::process::id()
            )));
        }
    }
}

#[test]
fn a_scene_that_does_not_render_does_not_blame_the_checks_that_needed_it() {
    // Exercise 4 with the solution's render panicking: the checkerboard fact says it was not
    // checked because the scene did not render, instead of "your code gave no output".
    let dir = solution_copy("ex4", "blame");
    at_start_of_main(&dir, "panic!(\"the plan test panics here\");");
    let run = harness(&[
        "check",
        "ex4",
        "--submission",
        dir.to_str().unwrap(),
        "--format",
        "json",
        "-q",
    ]);
    assert_eq!(run.code(), 1, "{}", run.explain());
    let report = run.json();
    let fact = crate::support::check(&report, "output:quad:checkerboard");
    assert_eq!(fact["verdict"], "skipped", "{fact:#}");
    assert!(
        fact["message"]
            .as_str()
            .unwrap()
            .contains("scene quad did not render"),
        "{fact:#}"
    );
    let _ = std::fs::remove_dir_all(dir);
}
