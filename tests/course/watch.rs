//! `hint`, `watch` and `list` through the real binary: hint levels kept in the state file, watch
//! grading the current exercise, re-grading when a file is saved, and a remembered pass trusted
//! only while the files are the ones that passed.

use crate::support::{copy_tree, harness_with_env, root};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A fresh folder for one test's state file and exercises.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join("shader-kata-watch")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `from` (solutions/EX or exercises/EX) copied to `dir/EX`, sources and shaders only.
fn copy_exercise(from: &Path, dir: &Path, id: &str) {
    let to = dir.join(id);
    std::fs::create_dir_all(to.join("src")).unwrap();
    copy_tree(&from.join("src"), &to.join("src"));
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        if entry.path().extension().is_some_and(|e| e == "wgsl") {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

#[test]
fn hints_come_one_level_at_a_time_and_reset() {
    let dir = scratch("hint");
    let state = dir.join("state.json");
    let env = [("KATA_STATE", state.to_str().unwrap())];
    let first = harness_with_env(&["hint", "ex2"], &env);
    assert_eq!(first.code(), 0, "{}", first.explain());
    assert!(
        first.stdout().contains("Hint 1 of 4:"),
        "{}",
        first.explain()
    );
    assert!(!first.stdout().contains("Hint 2 of 4:"));
    let second = harness_with_env(&["hint", "ex2"], &env);
    assert!(
        second.stdout().contains("Hint 2 of 4:"),
        "{}",
        second.explain()
    );
    let saved: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(saved["hints_shown"]["ex2"], 2);
    let reset = harness_with_env(&["hint", "ex2", "--reset"], &env);
    assert!(reset.stdout().contains("Hint 1 of 4:") && !reset.stdout().contains("Hint 2 of 4:"));
    let unknown = harness_with_env(&["hint", "ex99"], &env);
    assert_eq!(unknown.code(), 1, "{}", unknown.explain());
}

#[test]
fn watch_once_grades_the_current_exercise_only_and_remembers_where_it_stopped() {
    let dir = scratch("once");
    let state = dir.join("state.json");
    copy_exercise(&root().join("solutions/ex1"), &dir, "ex1");
    copy_exercise(&root().join("exercises/ex2"), &dir, "ex2");
    let before = std::fs::read(dir.join("ex2/src/main.rs")).unwrap();
    let args = [
        "watch",
        "--once",
        "-q",
        "--exercises-dir",
        dir.to_str().unwrap(),
    ];
    let env = [("KATA_STATE", state.to_str().unwrap())];
    let run = harness_with_env(&args, &env);
    assert_eq!(run.code(), 0, "ex1 passes: {}", run.explain());
    let out = run.stdout();
    assert!(out.contains("ex1 passes. Next: ex2"), "{}", run.explain());
    assert!(
        !out.contains("ex2 Draw"),
        "--once grades one exercise: {}",
        run.explain()
    );
    let saved: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(saved["current"], "ex2");
    assert_eq!(saved["passed"], serde_json::json!(["ex1"]));
    // The next `--once` takes up where the last stopped: the stub of ex2.
    let run = harness_with_env(&args, &env);
    assert_eq!(run.code(), 1, "ex2 is a stub: {}", run.explain());
    assert!(
        run.stdout().contains("TODO"),
        "the stub's feedback is shown: {}",
        run.explain()
    );
    assert_eq!(std::fs::read(dir.join("ex2/src/main.rs")).unwrap(), before);
}

/// Every exercise of the course copied from the solutions into `dir`, and the content hash of
/// each as `watch` and `list` compute it.
fn every_solution(dir: &Path) -> Vec<(String, String)> {
    let course = harness::course::Course::load().unwrap();
    course
        .exercises
        .iter()
        .map(|e| {
            copy_exercise(&root().join("solutions").join(&e.id), dir, &e.id);
            let hash = harness::progress::content_hash(&dir.join(&e.id), e).unwrap();
            (e.id.clone(), hash)
        })
        .collect()
}

/// ex3's solution turned the wrong way round (as the fixture `ex3/wrong_direction`).
fn break_ex3(dir: &Path) {
    let shader = dir.join("ex3/shader.wgsl");
    let text = std::fs::read_to_string(&shader).unwrap();
    let broken = text.replace(
        "in.position.x * cos_a - in.position.y * sin_a,",
        "in.position.x * cos_a + in.position.y * sin_a,",
    );
    assert_ne!(broken, text, "the ex3 solution changed: update break_ex3");
    std::fs::write(&shader, broken).unwrap();
}

#[test]
fn watch_once_regrades_an_exercise_changed_since_it_passed() {
    let dir = scratch("changed");
    let state = dir.join("state.json");
    let hashes = every_solution(&dir);
    let remembered = serde_json::json!({
        "version": 1,
        "current": null,
        "passed": hashes.iter().map(|(id, _)| id).collect::<Vec<_>>(),
        "passed_content": hashes.iter().cloned().collect::<std::collections::BTreeMap<_, _>>(),
    });
    std::fs::write(&state, serde_json::to_vec(&remembered).unwrap()).unwrap();
    let args = [
        "watch",
        "--once",
        "-q",
        "--exercises-dir",
        dir.to_str().unwrap(),
    ];
    let env = [("KATA_STATE", state.to_str().unwrap())];
    let run = harness_with_env(&args, &env);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(
        run.stdout().contains("Every exercise passes"),
        "{}",
        run.explain()
    );

    break_ex3(&dir);
    let run = harness_with_env(&args, &env);
    let out = run.stdout();
    assert_eq!(run.code(), 1, "the broken ex3 fails: {}", run.explain());
    assert!(
        !out.contains("Every exercise passes"),
        "a remembered pass is not trusted over the files: {}",
        run.explain()
    );
    assert!(
        out.contains("ex3 changed since it passed: grading it again."),
        "{}",
        run.explain()
    );
    assert!(
        out.contains("ex3 Animate"),
        "ex3 is graded: {}",
        run.explain()
    );
    let graded = out.lines().filter(|l| l.starts_with("ex")).count();
    assert_eq!(
        graded, 2,
        "one exercise graded (its note and its report): {out}"
    );
    let saved: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(saved["current"], "ex3");
    assert!(
        !saved["passed"].as_array().unwrap().contains(&"ex3".into()),
        "{saved:#}"
    );
}

/// Writes `workspace`'s progress file as `check` would after each exercise passed with the
/// files whose content hashes `hashes` gives.
fn record_passes(workspace: &Path, hashes: &[(String, String)]) {
    let progress: std::collections::BTreeMap<_, _> = hashes
        .iter()
        .map(|(id, hash)| {
            let status = serde_json::json!({
                "passed": true, "score": 10.0, "max_score": 10.0, "content": hash,
            });
            (id.clone(), status)
        })
        .collect();
    let kata = workspace.join("target/kata");
    std::fs::create_dir_all(&kata).unwrap();
    std::fs::write(
        kata.join("progress.json"),
        serde_json::to_vec(&serde_json::json!({ "exercises": progress })).unwrap(),
    )
    .unwrap();
}

#[test]
fn list_shows_an_exercise_changed_since_it_passed_as_changed() {
    // A scratch workspace: `list` reads only the course (compiled in), exercises/ and the
    // progress file under target/kata/.
    let workspace = scratch("list");
    let exercises = workspace.join("exercises");
    std::fs::create_dir_all(&exercises).unwrap();
    record_passes(&workspace, &every_solution(&exercises));
    let env = [("KATA_WORKSPACE", workspace.to_str().unwrap())];
    let line = |out: &str, id: &str| {
        out.lines()
            .find(|l| l.starts_with(&format!("{id} ")))
            .unwrap_or_else(|| panic!("no line for {id}:\n{out}"))
            .to_string()
    };
    let run = harness_with_env(&["list"], &env);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(
        line(&run.stdout(), "ex3").ends_with("passed"),
        "{}",
        run.explain()
    );
    assert!(
        run.stdout().contains("Every exercise passes"),
        "{}",
        run.explain()
    );

    break_ex3(&exercises);
    let run = harness_with_env(&["list"], &env);
    let out = run.stdout();
    assert!(
        line(&out, "ex3").ends_with("changed since it passed: run check"),
        "{}",
        run.explain()
    );
    assert!(line(&out, "ex2").ends_with("passed"), "{}", run.explain());
    assert!(
        out.contains("Next: cargo run -p harness -- check ex3"),
        "{}",
        run.explain()
    );
}

#[test]
fn watch_regrades_when_a_file_is_saved() {
    let dir = scratch("save");
    let state = dir.join("state.json");
    copy_exercise(&root().join("exercises/ex2"), &dir, "ex2");
    let mut child = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args([
            "watch",
            "ex2",
            "-q",
            "--max-iterations",
            "2",
            "--interval-ms",
            "100",
        ])
        .arg("--exercises-dir")
        .arg(&dir)
        .env("NO_COLOR", "1")
        .env("KATA_STATE", &state)
        .env_remove("KATA_ADAPTER")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut seen = Vec::new();
    let mut saved = false;
    // A watcher that never wakes must fail the test, not hang it.
    let deadline = Duration::from_secs(600);
    while let Some(Ok(line)) = lines.next() {
        assert!(
            started.elapsed() < deadline,
            "watch took too long:\n{}",
            seen.join("\n")
        );
        if line.starts_with("Watching") && !saved {
            let shader = dir.join("ex2/shader.wgsl");
            let mut text = std::fs::read_to_string(&shader).unwrap();
            text.push_str("\n// saved again\n");
            std::fs::write(&shader, text).unwrap();
            saved = true;
        }
        seen.push(line);
    }
    let status = child.wait().unwrap();
    let all = seen.join("\n");
    assert!(saved, "watch never said it was watching:\n{all}");
    assert_eq!(status.code(), Some(1), "{all}");
    let reports = seen.iter().filter(|l| l.starts_with("ex2 ")).count();
    assert_eq!(
        reports, 2,
        "one report before the save and one after:\n{all}"
    );
}

#[test]
fn watch_counts_the_passes_that_check_recorded() {
    // Student trial: ex1-ex4 passed with `check` (the progress file `list` reads), yet `watch`
    // went back to ex1, because its state file had only its own passes. Every exercise passed
    // with `check` here, and the state file says watch was on ex1 with nothing passed: watch
    // grades nothing (nothing to build) and says so.
    let workspace = scratch("checked");
    let exercises = workspace.join("exercises");
    std::fs::create_dir_all(&exercises).unwrap();
    std::os::unix::fs::symlink(root().join("reference"), workspace.join("reference")).unwrap();
    record_passes(&workspace, &every_solution(&exercises));
    let state = workspace.join("state.json");
    std::fs::write(&state, r#"{"version": 1, "current": "ex1"}"#).unwrap();
    let env = [
        ("KATA_WORKSPACE", workspace.to_str().unwrap()),
        ("KATA_STATE", state.to_str().unwrap()),
    ];
    let run = harness_with_env(&["watch", "--once"], &env);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(
        run.stdout().contains("Every exercise passes"),
        "{}",
        run.explain()
    );
    assert!(!run.stdout().contains("Building"), "{}", run.explain());
}
