//! Test support: materialise fixture submissions outside the workspace and run the real harness
//! binary on them.
//!
//! A fixture is a folder `tests/fixtures/EX/NAME/` with a `fixture.toml`:
//! ```toml
//! base = "solution"            # start from solutions/EX (or "stub": exercises/EX)
//! args = ["--timeout", "3"]    # optional extra arguments for `check`
//! embed_references = true      # optional: reference/EX/*.png as src/SCENE.rgba, for cheats
//! [[edit]]                     # exact text replacements; the test fails if `find` is absent,
//! file = "shader.wgsl"         # so a fixture cannot silently stop testing anything
//! find = "in.color, 1.0"
//! replace = "in.color.bgr, 1.0"
//! [expect]
//! passed = false
//! check = "scene:triangle"     # the check that must fail
//! diagnosis = "channels_swapped"
//! ```
//! Any other file in the fixture folder (e.g. `src/main.rs`) replaces the base's copy.
//! A solution base is copied without its `kata:solution` marker lines.

use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap()
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fixture {
    pub base: String,
    /// Extra arguments for `check`, e.g. a short `--timeout`.
    #[serde(default)]
    pub args: Vec<String>,
    /// Write each committed reference of the exercise into `src/SCENE.rgba` (raw RGBA8), for
    /// fixtures that cheat by copying them.
    #[serde(default)]
    pub embed_references: bool,
    #[serde(default)]
    pub edit: Vec<harness::fixture::Edit>,
    pub expect: Expect,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Expect {
    pub passed: bool,
    /// With a hidden seed: the public scenes' checks must all pass (a cheat passes them).
    #[serde(default)]
    pub public_passes: bool,
    /// The check that must fail (when `passed` is false).
    pub check: Option<String>,
    /// The diagnosis that check must carry.
    pub diagnosis: Option<String>,
    /// Text the failing check's message must contain.
    pub message_contains: Option<String>,
    /// Text one of the failing check's hints (its own or its diagnostics') must contain: the
    /// next step the student is given.
    pub hint_contains: Option<String>,
}

/// The result of one harness run.
pub struct Run {
    pub output: Output,
    pub command: String,
}

impl Run {
    pub fn code(&self) -> i32 {
        self.output.status.code().unwrap_or(-1)
    }

    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    /// stdout as JSON. A report (an object with `checks`) must also deserialise into the
    /// harness's own `GradeReport`: the documented schema is the type.
    pub fn json(&self) -> serde_json::Value {
        let value: serde_json::Value = serde_json::from_slice(&self.output.stdout)
            .unwrap_or_else(|e| panic!("{}\nstdout is not JSON: {e}", self.explain()));
        if value.get("checks").is_some() {
            serde_json::from_value::<harness::report::GradeReport>(value.clone())
                .unwrap_or_else(|e| panic!("{}\nnot a GradeReport: {e}", self.explain()));
        }
        value
    }

    /// Everything needed to investigate a failure: the command, its status and its output.
    pub fn explain(&self) -> String {
        format!(
            "command: {}\nstatus: {}\n--- stdout\n{}\n--- stderr\n{}",
            self.command,
            self.output.status,
            self.stdout(),
            String::from_utf8_lossy(&self.output.stderr)
        )
    }
}

/// Runs the harness binary with `args`.
pub fn harness(args: &[&str]) -> Run {
    harness_with_env(args, &[])
}

/// Runs the harness binary with `args` and extra environment variables.
pub fn harness_with_env(args: &[&str], env: &[(&str, &str)]) -> Run {
    let output = Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(args)
        .env("NO_COLOR", "1")
        .env_remove("KATA_ADAPTER")
        .envs(env.iter().copied())
        .output()
        .expect("the harness binary runs");
    Run {
        output,
        command: format!("harness {}", args.join(" ")),
    }
}

/// Copies `from` (the files an exercise has) into `to`.
pub fn copy_tree(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let path = entry.path();
        let dest = to.join(entry.file_name());
        if path.is_dir() {
            std::fs::create_dir_all(&dest).unwrap();
            copy_tree(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).unwrap();
        }
    }
}

/// Builds a fixture's submission in a fresh folder outside the workspace and returns it with
/// the fixture's expectations.
pub fn materialise(exercise: &str, name: &str) -> (PathBuf, Fixture) {
    let fixture_dir = root().join("tests/fixtures").join(exercise).join(name);
    let fixture: Fixture = toml::from_str(
        &std::fs::read_to_string(fixture_dir.join("fixture.toml"))
            .unwrap_or_else(|e| panic!("{}: {e}", fixture_dir.display())),
    )
    .unwrap_or_else(|e| panic!("{}/fixture.toml: {e}", fixture_dir.display()));
    // A folder per call: tests run in parallel and may use the same fixture.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir()
        .join("shader-kata-fixtures")
        .join(format!("{exercise}-{name}-{}-{call}", std::process::id()));
    let recipe = harness::fixture::Recipe {
        base: &fixture.base,
        embed_references: fixture.embed_references,
        edits: &fixture.edit,
    };
    harness::fixture::write(&root(), exercise, &fixture_dir, recipe, &dir)
        .unwrap_or_else(|e| panic!("fixture {exercise}/{name}: {e:#}"));
    (dir, fixture)
}

/// Every file under `dir` with its size and modification time, to prove a run changed nothing.
pub fn listing(dir: &Path) -> Vec<(PathBuf, u64, std::time::SystemTime)> {
    let mut files: Vec<_> = walk(dir)
        .into_iter()
        .map(|p| {
            let meta = std::fs::metadata(&p).unwrap();
            (p, meta.len(), meta.modified().unwrap())
        })
        .collect();
    files.sort();
    files
}

/// Every file under `dir`, recursively (folders left out).
pub fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            files.extend(walk(&path));
        } else {
            files.push(path);
        }
    }
    files
}

/// The fixture names of an exercise.
pub fn fixtures(exercise: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(root().join("tests/fixtures").join(exercise))
        .map(|d| {
            d.flatten()
                .filter(|e| e.path().join("fixture.toml").exists())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// The check named `name` in a JSON report.
pub fn check<'a>(report: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    report["checks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no check {name} in {report:#}"))
}
