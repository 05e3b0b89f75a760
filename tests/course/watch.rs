//! `hint` and `watch` through the real binary: hint levels kept in the state file, watch moving
//! on past a passing exercise, and re-grading when a file is saved.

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
fn watch_once_moves_past_a_passing_exercise_and_remembers_where_it_stopped() {
    let dir = scratch("once");
    let state = dir.join("state.json");
    copy_exercise(&root().join("solutions/ex1"), &dir, "ex1");
    copy_exercise(&root().join("exercises/ex2"), &dir, "ex2");
    let before = std::fs::read(dir.join("ex2/src/main.rs")).unwrap();
    let run = harness_with_env(
        &[
            "watch",
            "--once",
            "-q",
            "--exercises-dir",
            dir.to_str().unwrap(),
        ],
        &[("KATA_STATE", state.to_str().unwrap())],
    );
    assert_eq!(run.code(), 1, "ex2 is a stub: {}", run.explain());
    let out = run.stdout();
    assert!(out.contains("ex1 passes: on to ex2."), "{}", run.explain());
    assert!(
        out.contains("TODO"),
        "the stub's feedback is shown: {}",
        run.explain()
    );
    let saved: serde_json::Value = serde_json::from_slice(&std::fs::read(&state).unwrap()).unwrap();
    assert_eq!(saved["current"], "ex2");
    assert_eq!(saved["passed"], serde_json::json!(["ex1"]));
    assert_eq!(std::fs::read(dir.join("ex2/src/main.rs")).unwrap(), before);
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
