//! Fixture submissions, each failing on the check it targets with the diagnosis it must get, or
//! passing when it is a correct-but-different solution. The harness builds each one from a
//! folder outside the workspace. One test iterates the course, so a new exercise's fixtures
//! are run with no test of its own; the exercises are graded in parallel (one worker per core,
//! taking exercises from a queue), as one test function per exercise used to be.
//! `KATA_FIXTURES=ex2,ex3` runs those exercises' fixtures only.

use crate::support::{check, fixtures, harness, listing, materialise};
use std::sync::Mutex;

/// A terminal screen: the most lines a report for one mistake may take.
const MAX_REPORT_LINES: usize = 50;

#[test]
fn every_exercises_fixtures_get_their_diagnosis() {
    let only = std::env::var("KATA_FIXTURES").ok();
    let exercises: Vec<String> = harness::course::Course::load()
        .unwrap()
        .exercises
        .into_iter()
        .map(|e| e.id)
        .filter(|id| {
            only.as_deref()
                .is_none_or(|o| o.split(',').any(|x| x == id))
        })
        .collect();
    assert!(
        !exercises.is_empty(),
        "no exercise matches KATA_FIXTURES={only:?}"
    );
    let workers = std::thread::available_parallelism()
        .map_or(2, usize::from)
        .min(exercises.len());
    let queue = Mutex::new(exercises.into_iter());
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                scope.spawn(|| {
                    let mut failures = Vec::new();
                    loop {
                        let next = queue.lock().unwrap().next();
                        let Some(exercise) = next else { break };
                        failures.extend(fixture_failures(&exercise));
                    }
                    failures
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| {
                h.join()
                    .unwrap_or_else(|_| vec!["a fixture worker panicked (see above)".into()])
            })
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// What is wrong with each of an exercise's fixtures, one text per fixture that failed.
fn fixture_failures(exercise: &str) -> Vec<String> {
    let names = fixtures(exercise);
    if names.is_empty() {
        return vec![format!("no fixtures for {exercise}")];
    }
    let mut failures = Vec::new();
    for name in &names {
        let (dir, fixture) = materialise(exercise, name);
        let before = listing(&dir);
        let mut args = vec![
            "check",
            exercise,
            "--submission",
            dir.to_str().unwrap(),
            "--format",
            "json",
            "-q",
        ];
        args.extend(fixture.args.iter().map(String::as_str));
        let run = harness(&args);
        let report = run.json();
        let expect = &fixture.expect;
        let mut problems = Vec::new();
        if listing(&dir) != before {
            problems.push("the harness changed files in the submission folder".to_string());
        }
        if report["passed"] != expect.passed {
            problems.push(format!(
                "passed is {}, expected {}",
                report["passed"], expect.passed
            ));
        }
        let want_code = if expect.passed { 0 } else { 1 };
        if run.code() != want_code {
            problems.push(format!("exit code {}, expected {want_code}", run.code()));
        }
        if let Some(name) = &expect.check {
            let c = check(&report, name);
            if c["passed"] != false {
                problems.push(format!("check {name} passed, expected it to fail"));
            }
            if let Some(d) = &expect.diagnosis {
                if c["diagnosis"] != d.as_str() {
                    problems.push(format!(
                        "check {name} diagnosis {}, expected {d}",
                        c["diagnosis"]
                    ));
                }
            }
            if let Some(words) = &expect.message_contains {
                if !c["message"].as_str().unwrap_or("").contains(words.as_str()) {
                    problems.push(format!(
                        "check {name} message lacks {words:?}: {}",
                        c["message"]
                    ));
                }
            }
            if let Some(words) = &expect.hint_contains {
                let diagnostics = c["diagnostics"].as_array().cloned().unwrap_or_default();
                let hints: Vec<&str> =
                    c["hints"]
                        .as_array()
                        .into_iter()
                        .flatten()
                        .chain(diagnostics.iter().flat_map(|d| {
                            d["hints"].as_array().map(|h| h.as_slice()).unwrap_or(&[])
                        }))
                        .filter_map(|h| h.as_str())
                        .collect();
                if !hints.iter().any(|h| h.contains(words.as_str())) {
                    problems.push(format!(
                        "check {name} has no hint with {words:?}: {hints:?}"
                    ));
                }
            }
        }
        // One mistake, one screen: the text report a student reads for a fixture fits in
        // MAX_REPORT_LINES (rendered from this same report, as `check` prints it).
        if let Ok(parsed) = serde_json::from_value::<harness::report::GradeReport>(report.clone()) {
            let text = harness::render::reports(
                harness::render::Format::Text,
                &[parsed],
                &harness::render::style::Style::plain(),
            );
            let lines = text.lines().count();
            if lines > MAX_REPORT_LINES {
                problems.push(format!(
                    "the text report has {lines} lines, more than a screen ({MAX_REPORT_LINES}):\n{text}"
                ));
            }
        }
        if expect.public_passes {
            for c in report["checks"].as_array().unwrap() {
                if c["hidden"] == false && c["passed"] != true {
                    problems.push(format!("public check {} failed", c["name"]));
                }
            }
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{exercise}/{name}: {}\n{}",
                problems.join("; "),
                run.explain()
            ));
        }
    }
    failures
}
