//! The `dev check` group for the student edition: publish a fresh one under
//! `target/kata/edition-check/`, check that it compiles (`cargo check --workspace
//! --all-targets`, sharing the workspace's target directory so wgpu is not rebuilt), that it
//! holds no `solutions/`, and that its grader grades a stub there (fails it with guidance) and
//! refuses hidden variants with the plain message. `dev check --no-edition` leaves it out.

use super::rules::Edition;
use crate::commands::finding::Finding;
use crate::workspace::Workspace;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

/// What the group found, and notes (timings) to print under it.
pub struct Outcome {
    pub findings: Vec<Finding>,
    pub notes: Vec<String>,
}

/// The group's title as `dev check` prints it.
pub const TITLE: &str =
    "a fresh student edition has no solutions, builds, and grades a stub (--no-edition skips)";

const CHECK: &str = "edition";

/// Runs the group for the workspace, grading `exercise` (a stub) in the edition with `adapter`.
pub fn run(workspace: &Workspace, exercise: &str, adapter: &str, quiet: bool) -> Outcome {
    let mut findings = Vec::new();
    let mut notes = Vec::new();
    let out = workspace.kata().join("edition-check").join("student");
    let _ = std::fs::remove_dir_all(&out);
    let started = Instant::now();
    if !quiet {
        eprintln!("publishing the student edition into {}…", out.display());
    }
    let count = match super::student::write(&workspace.root, &out) {
        Ok(n) => n,
        Err(e) => {
            findings.push(Finding::new(
                CHECK,
                "harness/src/commands/publish/rules.rs",
                format!("publish student failed: {e:#}"),
            ));
            return Outcome { findings, notes };
        }
    };
    notes.push(format!(
        "published {count} files in {:.1} s",
        started.elapsed().as_secs_f64()
    ));
    findings.extend(static_findings(&workspace.root, &out));

    let target = crate::cargo_build::target_dir(workspace);
    let started = Instant::now();
    if !quiet {
        eprintln!("cargo check --workspace --all-targets in the student edition…");
    }
    let built = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
        .args([
            "check",
            "--workspace",
            "--all-targets",
            "--message-format",
            "short",
        ])
        .current_dir(&out)
        .env("CARGO_TARGET_DIR", &target)
        .output();
    match built {
        Ok(o) if o.status.success() => notes.push(format!(
            "the edition compiles (cargo check, all targets): {:.1} s",
            started.elapsed().as_secs_f64()
        )),
        Ok(o) => findings.push(Finding::new(
            CHECK,
            out.display().to_string(),
            format!(
                "the student edition does not compile: {}",
                tail(&String::from_utf8_lossy(&o.stderr))
            ),
        )),
        Err(e) => findings.push(Finding::new(
            CHECK,
            "cargo",
            format!("cannot run cargo: {e}"),
        )),
    }

    // The edition's grader is this one: its sources are copied unchanged (checked below), so
    // this binary run against the edition is what a student's build of it does.
    let Ok(exe) = std::env::current_exe() else {
        findings.push(Finding::new(
            CHECK,
            "harness",
            "cannot find the harness binary",
        ));
        return Outcome { findings, notes };
    };
    let harness = |args: &[&str]| {
        Command::new(&exe)
            .args(args)
            .args(["--adapter", adapter, "--format", "json", "-q"])
            .env("KATA_WORKSPACE", &out)
            .env("CARGO_TARGET_DIR", &target)
            .env("NO_COLOR", "1")
            .env_remove(crate::hidden::SEED_ENV)
            .output()
    };
    let started = Instant::now();
    match harness(&["check", exercise]) {
        Ok(o) => {
            let report: serde_json::Value =
                serde_json::from_slice(&o.stdout).unwrap_or(serde_json::Value::Null);
            let failing = report["checks"]
                .as_array()
                .and_then(|c| c.iter().find(|c| c["passed"] == false));
            let guided = failing.is_some_and(|c| {
                c["message"].as_str().is_some_and(|m| !m.is_empty())
                    || c["diagnosis"].as_str().is_some()
            });
            if o.status.code() == Some(1) && report["passed"] == false && guided {
                notes.push(format!(
                    "check {exercise} in the edition fails the stub with guidance ({}): {:.1} s",
                    failing.and_then(|c| c["name"].as_str()).unwrap_or_default(),
                    started.elapsed().as_secs_f64()
                ));
            } else {
                findings.push(Finding::new(
                    CHECK,
                    format!("exercises/{exercise}"),
                    format!(
                        "check {exercise} in the student edition should fail the stub with \
                         guidance (exit 1); it exited {:?}: {}",
                        o.status.code(),
                        tail(&String::from_utf8_lossy(&o.stderr))
                    ),
                ));
            }
        }
        Err(e) => findings.push(Finding::new(CHECK, "harness", format!("cannot run: {e}"))),
    }
    match harness(&["check", exercise, "--hidden-seed", "1"]) {
        Ok(o)
            if o.status.code() == Some(2)
                && String::from_utf8_lossy(&o.stderr).contains("instructor's autograder") => {}
        Ok(o) => findings.push(Finding::new(
            CHECK,
            "crates/engine/src/hidden.rs",
            format!(
                "hidden variants in the student edition should exit 2 saying the instructor's \
                 autograder grades them; exit {:?}: {}",
                o.status.code(),
                tail(&String::from_utf8_lossy(&o.stderr))
            ),
        )),
        Err(e) => findings.push(Finding::new(CHECK, "harness", format!("cannot run: {e}"))),
    }
    Outcome { findings, notes }
}

/// What a student edition at `out` must not hold, and that its grader is the workspace's.
pub fn static_findings(root: &Path, out: &Path) -> Vec<Finding> {
    let mut findings = Vec::new();
    for gone in ["solutions", "tests"] {
        if out.join(gone).exists() {
            findings.push(Finding::new(
                CHECK,
                gone,
                format!("the student edition holds {gone}/: see TOP_LEVEL in publish/rules.rs"),
            ));
        }
    }
    let manifest = std::fs::read_to_string(out.join("Cargo.toml")).unwrap_or_default();
    if manifest.contains("solutions/") {
        findings.push(Finding::new(
            CHECK,
            "Cargo.toml",
            "the student edition's workspace still lists solutions/*",
        ));
    }
    match super::files(root, Edition::Student) {
        Ok(files) => {
            for file in files.iter().filter(|f| f.path.starts_with("harness/src/")) {
                if std::fs::read(root.join(&file.path)).ok().as_deref() != Some(&file.bytes[..]) {
                    findings.push(Finding::new(
                        CHECK,
                        file.path.clone(),
                        "the edition's grader differs from the workspace's: editions copy \
                         harness/src/ unchanged",
                    ));
                }
            }
        }
        Err(e) => findings.push(Finding::new(CHECK, "publish", format!("{e:#}"))),
    }
    findings
}

/// The last lines of a tool's output, for a finding.
fn tail(text: &str) -> String {
    let lines: Vec<_> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(6)..].join(" | ")
}
