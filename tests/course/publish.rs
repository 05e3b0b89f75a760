//! The editions of the course (`harness publish`): the student edition holds no solution code
//! and its grader works there; the Gradescope autograder grades a submission end to end
//! through its own `run_autograder`, laid out in a temporary folder like `/autograder`.
//!
//! Both run the workspace's harness binary against the edition (`KATA_WORKSPACE`) and share the
//! workspace's target directory (`CARGO_TARGET_DIR`), so wgpu is never rebuilt: the edition's
//! grader sources are the workspace's, copied unchanged (`dev check` holds it to that).

use crate::support::{copy_tree, harness, harness_with_env, root, walk};
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shader-kata-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The target directory the workspace's builds use.
fn target_dir() -> String {
    std::env::var("CARGO_TARGET_DIR")
        .unwrap_or_else(|_| root().join("target").display().to_string())
}

/// A file's non-blank lines, trimmed.
fn code_lines(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

/// Runs of three consecutive non-blank lines (trimmed).
fn runs(lines: &[String]) -> impl Iterator<Item = [String; 3]> + '_ {
    lines
        .windows(3)
        .map(|w| [w[0].clone(), w[1].clone(), w[2].clone()])
}

/// Code only solutions have: every run of three consecutive lines inside a `kata:solution`
/// region of `solutions/` (40 characters or more together) that no stub and no framework file
/// (exercises/, headless/, shaders/) also has.
fn solution_only_runs() -> std::collections::HashSet<[String; 3]> {
    let mut shared = std::collections::HashSet::new();
    for folder in ["exercises", "headless", "shaders"] {
        for file in walk(&root().join(folder)) {
            if let Ok(text) = std::fs::read_to_string(&file) {
                shared.extend(runs(&code_lines(&text)));
            }
        }
    }
    let mut only = std::collections::HashSet::new();
    for file in walk(&root().join("solutions")) {
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        let mut region: Option<Vec<String>> = None;
        for line in code_lines(&text) {
            if line == harness::markers::BEGIN {
                region = Some(Vec::new());
            } else if line == harness::markers::END {
                for run in runs(&region.take().unwrap_or_default()) {
                    if run.iter().map(String::len).sum::<usize>() >= 40 && !shared.contains(&run) {
                        only.insert(run);
                    }
                }
            } else if let Some(region) = region.as_mut() {
                region.push(line);
            }
        }
    }
    only
}

/// Files of the grader that compute an expected output themselves, with the course's own code
/// for it (the student's grader needs them): ex4's `make_checkerboard`, printed in the course.
const GRADER_REFERENCES: &[&str] = &["crates/compare/src/facts.rs"];

/// The files under `dir` that hold a run of solution-only code, with the run.
fn files_with_solution_code(
    dir: &Path,
    only: &std::collections::HashSet<[String; 3]>,
) -> Vec<String> {
    let mut hits = Vec::new();
    for file in walk(dir) {
        let relative = file
            .strip_prefix(dir)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        if GRADER_REFERENCES.contains(&relative.as_str()) {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(&file) else {
            continue;
        };
        if let Some(run) = runs(&code_lines(&text)).find(|r| only.contains(r)) {
            hits.push(format!("{relative}: {}", run.join(" / ")));
        }
    }
    hits
}

#[test]
fn the_student_edition_holds_no_solution_code_and_grades_a_stub() {
    let dir = scratch("student-edition");
    let edition = dir.join("edition");
    let started = std::time::Instant::now();
    let publish = harness(&["publish", "student", edition.to_str().unwrap()]);
    assert_eq!(publish.code(), 0, "{}", publish.explain());
    eprintln!("publish student: {:.2} s", started.elapsed().as_secs_f64());

    // No solutions, no fixtures, no instructor-only tests; the workspace does not list them.
    for gone in [
        "solutions",
        "tests",
        "fuzz",
        "docs",
        ".ci",
        "ARCHITECTURE.md",
    ] {
        assert!(!edition.join(gone).exists(), "the edition holds {gone}");
    }
    let manifest: toml::Value =
        toml::from_str(&std::fs::read_to_string(edition.join("Cargo.toml")).unwrap()).unwrap();
    let members = manifest["workspace"]["members"].as_array().unwrap();
    assert!(members.iter().any(|m| m.as_str() == Some("exercises/*")));
    assert!(
        !members
            .iter()
            .any(|m| m.as_str().unwrap().contains("solutions")),
        "{members:?}"
    );
    let harness_manifest = std::fs::read_to_string(edition.join("harness/Cargo.toml")).unwrap();
    assert!(
        !harness_manifest.contains("tests/course"),
        "{harness_manifest}"
    );
    let lock = std::fs::read_to_string(edition.join("Cargo.lock")).unwrap();
    assert!(
        !lock.contains("-solution\""),
        "the lock still lists solution packages"
    );
    for kept in [
        "exercises/ex1/src/main.rs",
        "harness/course/ex1.toml",
        "headless/src/lib.rs",
        "reference/manifest.json",
        ".github/workflows/classroom.yml",
        ".github/classroom/grade.sh",
        "README.md",
    ] {
        assert!(edition.join(kept).is_file(), "the edition lacks {kept}");
    }

    // No file holds solution code. The same scan finds it in the solutions themselves and in
    // the grader's WGSL tests (which the edition leaves out), so it is a scan that can fail.
    let only = solution_only_runs();
    assert!(only.len() > 50, "too little solution code: {}", only.len());
    assert!(!files_with_solution_code(&root().join("solutions/ex2"), &only).is_empty());
    assert!(!files_with_solution_code(&root().join("crates/wgsl/src/tests"), &only).is_empty());
    let hits = files_with_solution_code(&edition, &only);
    assert!(
        hits.is_empty(),
        "solution code in the edition:\n{}",
        hits.join("\n")
    );

    // Nothing for students about a hidden seed: the workflow passes none, the README names none.
    for file in [
        ".github/workflows/classroom.yml",
        ".github/classroom/grade.sh",
        "README.md",
    ] {
        let text = std::fs::read_to_string(edition.join(file)).unwrap();
        for word in ["HIDDEN_SEED", "hidden-seed", "secrets."] {
            assert!(!text.contains(word), "{file} mentions {word}");
        }
    }
    let readme = std::fs::read_to_string(edition.join("README.md")).unwrap();
    assert!(readme.contains("## For students") && readme.contains("## Grading"));
    assert!(!readme.contains("## For instructors"));

    // The grader works there as here: check, hint, list, watch.
    let state = dir.join("kata-state.json");
    let env = [
        ("KATA_WORKSPACE", edition.to_str().unwrap()),
        ("KATA_STATE", state.to_str().unwrap()),
        ("CARGO_TARGET_DIR", &target_dir()),
    ];
    let started = std::time::Instant::now();
    let check = harness_with_env(&["check", "ex1", "--format", "json", "-q"], &env);
    eprintln!(
        "check ex1 in the edition: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    assert_eq!(check.code(), 1, "{}", check.explain());
    let report = check.json();
    assert_eq!(report["passed"], false);
    let failing: Vec<_> = report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["passed"] == false)
        .collect();
    assert!(
        failing.iter().any(|c| c["diagnosis"] == "todo"),
        "{}",
        check.explain()
    );
    let hint = harness_with_env(&["hint", "ex1"], &env);
    assert_eq!(hint.code(), 0, "{}", hint.explain());
    assert!(!hint.stdout().trim().is_empty());
    let list = harness_with_env(&["list"], &env);
    assert_eq!(list.code(), 0, "{}", list.explain());
    assert!(list.stdout().contains("ex1"), "{}", list.explain());
    let watch = harness_with_env(&["watch", "ex1", "--once", "-q"], &env);
    assert_eq!(watch.code(), 1, "{}", watch.explain());

    // Hidden variants need the solutions: a plain message and exit 2, not a crash.
    let hidden = harness_with_env(&["check", "ex1", "--hidden-seed", "5", "-q"], &env);
    assert_eq!(hidden.code(), 2, "{}", hidden.explain());
    assert!(
        String::from_utf8_lossy(&hidden.output.stderr).contains("instructor's autograder"),
        "{}",
        hidden.explain()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn publish_refuses_a_folder_that_is_not_empty() {
    let dir = scratch("student-edition-full");
    std::fs::write(dir.join("keep.txt"), "mine").unwrap();
    let publish = harness(&["publish", "student", dir.to_str().unwrap()]);
    assert_eq!(publish.code(), 2, "{}", publish.explain());
    assert!(String::from_utf8_lossy(&publish.output.stderr).contains("not empty"));
    assert_eq!(
        std::fs::read_to_string(dir.join("keep.txt")).unwrap(),
        "mine"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Extracts `zip` into `into` with Info-ZIP's unzip, which checks every entry's CRC.
fn unzip(zip: &Path, into: &Path) {
    std::fs::create_dir_all(into).unwrap();
    let output = Command::new("unzip")
        .arg("-q")
        .arg(zip)
        .arg("-d")
        .arg(into)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run unzip ({e}): install it (apt-get install -y unzip)")
        });
    assert!(
        output.status.success(),
        "unzip failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn the_gradescope_autograder_grades_a_submission_end_to_end() {
    let dir = scratch("gradescope");
    let zip = dir.join("autograder.zip");
    let started = std::time::Instant::now();
    let publish = harness(&[
        "publish",
        "gradescope",
        zip.to_str().unwrap(),
        "--hidden-seed",
        "7",
    ]);
    assert_eq!(publish.code(), 0, "{}", publish.explain());
    eprintln!(
        "publish gradescope: {:.2} s",
        started.elapsed().as_secs_f64()
    );

    // Laid out like /autograder: Gradescope unzips into source/ and puts the submission beside.
    let autograder = dir.join("autograder");
    let source = autograder.join("source");
    unzip(&zip, &source);
    for script in ["setup.sh", "run_autograder"] {
        let path = source.join(script);
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(&path).unwrap().permissions().mode();
        assert_eq!(mode & 0o111, 0o111, "{script} is not executable");
        let syntax = Command::new("bash").arg("-n").arg(&path).output().unwrap();
        assert!(syntax.status.success(), "{script}: {syntax:?}");
    }
    let setup = std::fs::read_to_string(source.join("setup.sh")).unwrap();
    assert!(setup.contains("mesa-vulkan-drivers") && setup.contains("rustup"));
    let run = std::fs::read_to_string(source.join("run_autograder")).unwrap();
    assert!(run.contains("--require-sandbox") && run.contains("results.json"));
    let config = std::fs::read_to_string(source.join("kata-autograder.toml")).unwrap();
    assert!(config.contains("hidden_seed = 7"), "{config}");
    assert!(source.join("course/solutions/ex2/src/main.rs").is_file());
    assert!(!source.join("course/tests").exists());

    // The student's submission: their repository with exercise 1 as shipped, and exercise 2
    // solved (the solution as a student would write it, without markers) at the top.
    let submission = autograder.join("submission");
    std::fs::create_dir_all(submission.join("exercises/ex1")).unwrap();
    copy_tree(
        &root().join("exercises/ex1"),
        &submission.join("exercises/ex1"),
    );
    std::fs::create_dir_all(submission.join("ex2")).unwrap();
    copy_tree(&root().join("solutions/ex2"), &submission.join("ex2"));
    for file in walk(&submission.join("ex2")) {
        let text = std::fs::read_to_string(&file).unwrap();
        std::fs::write(&file, harness::markers::strip(&text)).unwrap();
    }

    // run_autograder as Gradescope runs it, with the workspace's harness and target directory,
    // and without --require-sandbox (that flag comes with the sandbox, not on this branch).
    let started = std::time::Instant::now();
    let output = Command::new("bash")
        .arg(source.join("run_autograder"))
        .env("KATA_AUTOGRADER_ROOT", &autograder)
        .env("KATA_AUTOGRADER_FLAGS", "")
        .env("KATA_HARNESS", env!("CARGO_BIN_EXE_harness"))
        .env("CARGO_TARGET_DIR", target_dir())
        .env("NO_COLOR", "1")
        .env_remove("KATA_HIDDEN_SEED")
        .env_remove("KATA_ADAPTER")
        .env_remove("KATA_WORKSPACE")
        .output()
        .unwrap();
    eprintln!("run_autograder: {:.1} s", started.elapsed().as_secs_f64());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "run_autograder: {}\n{stderr}",
        output.status
    );
    let results: serde_json::Value =
        serde_json::from_slice(&std::fs::read(autograder.join("results/results.json")).unwrap())
            .unwrap_or_else(|e| panic!("results.json is not JSON: {e}\n{stderr}"));

    // Gradescope's schema: a score, tests with name, score, max_score, status, visibility.
    let tests = results["tests"].as_array().expect("tests");
    let mut by_exercise = std::collections::BTreeMap::<String, (f64, f64, usize, usize)>::new();
    for test in tests {
        assert!(test["name"].is_string(), "{test:#}");
        let score = test["score"].as_f64().expect("score");
        let max = test["max_score"].as_f64().expect("max_score");
        assert!(["passed", "failed"].contains(&test["status"].as_str().unwrap()));
        let exercise = test["extra_data"]["exercise"].as_str().unwrap().to_string();
        let entry = by_exercise.entry(exercise).or_default();
        entry.0 += score;
        entry.1 += max;
        if test["visibility"] == "after_due_date" {
            entry.2 += 1;
        }
        if test["status"] == "failed" {
            entry.3 += 1;
        }
    }
    assert_eq!(
        by_exercise.keys().collect::<Vec<_>>(),
        ["ex1", "ex2"],
        "{results:#}"
    );
    let (ex1, ex2) = (by_exercise["ex1"], by_exercise["ex2"]);
    assert_eq!(ex1.0, 0.0, "the stub earns nothing: {results:#}");
    assert!(ex1.3 > 0, "the stub fails checks");
    assert_eq!(ex2.0, ex2.1, "the solution earns every point: {results:#}");
    assert_eq!(ex2.3, 0, "the solution fails nothing: {results:#}");
    // The hidden variants of the autograder's seed were graded, shown after the due date.
    assert!(ex1.2 > 0 && ex2.2 > 0, "no hidden checks: {results:#}");
    assert_eq!(results["score"].as_f64().unwrap(), ex2.1, "{results:#}");
    let _ = std::fs::remove_dir_all(&dir);
}
