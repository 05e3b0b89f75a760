//! `dev check`: grades the course itself, as rustlings' `dev check` does. Every exercise of
//! `harness/course/` is checked, so a new exercise is covered as soon as its course file is:
//! the folders hold only the course's files, the references match the manifest, stubs equal
//! their solutions outside the marked solution regions, stubs carry `TODO(EX)` markers and the
//! course hints, every stub fails as shipped and every solution passes (which re-renders each
//! reference within its threshold). `dev mark` inserts solution markers where a stub differs.
//!
//! Exit status: 0 the course is sound, 1 it has problems (each printed with its path and what
//! to do), 2 the harness could not check (no Vulkan adapter, an unreadable course file).

pub mod content;
pub mod drift;
pub mod grading;
pub mod layout;
pub mod manifest;
pub mod mark;

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::grade::{self, CheckOptions};
use crate::reference::References;
use crate::render::style::Style;
use crate::render::Format;
use crate::submission::Submission;
use crate::workspace::Workspace;
use std::process::ExitCode;
use std::time::Instant;

// One problem with the course: its own module (`commands/finding.rs`), below `dev` and the
// edition check of `publish`, which both report them; re-exported so `dev::Finding` is what
// it was.
pub use super::finding::Finding;

/// One group of checks, as printed.
struct Group {
    title: String,
    findings: Vec<Finding>,
    notes: Vec<String>,
}

/// Runs `dev check`; `grading` false leaves out the slow part (building and running every stub
/// and solution), for a quick look while editing; `edition` false leaves out the student
/// edition's group (`commands::publish::edition_check`).
pub fn run_check(options: &CheckOptions, grading: bool, edition: bool) -> ExitCode {
    let style = Style::detect();
    let started = Instant::now();
    let workspace = Workspace::locate();
    let course = match Course::load() {
        Ok(c) => c,
        Err(e) => return harness_failure(&e, Format::Text),
    };
    let mut groups = static_checks(&workspace, &course);
    if grading {
        match grading_checks(&workspace, &course, options) {
            Ok(more) => groups.extend(more),
            Err(e) => return harness_failure(&e, Format::Text),
        }
    }
    if grading && edition {
        let first = course.exercises.first().map_or("ex1", |e| e.id.as_str());
        let outcome = crate::commands::publish::edition_check::run(
            &workspace,
            first,
            &options.adapter.to_string(),
            options.quiet,
        );
        groups.push(Group {
            title: crate::commands::publish::edition_check::TITLE.into(),
            findings: outcome.findings,
            notes: outcome.notes,
        });
    }
    let mut problems = 0;
    println!(
        "{} {} exercises of harness/course/ in {}",
        style.bold("dev check:"),
        course.exercises.len(),
        workspace.root.display()
    );
    for group in &groups {
        if group.findings.is_empty() {
            println!("  {} {}", style.good("✓"), group.title);
        } else {
            println!("  {} {}", style.bad("✗"), group.title);
        }
        for note in &group.notes {
            println!("      {}", style.dim(note));
        }
        for f in &group.findings {
            problems += 1;
            println!(
                "      {} [{}] {}: {}",
                style.bad("-"),
                f.check,
                f.path,
                f.message
            );
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if problems == 0 {
        println!(
            "{} ({} groups of checks, {seconds:.1} s){}",
            style.good("the course is sound"),
            groups.len(),
            if grading {
                ""
            } else {
                "; stubs and solutions not graded (--no-grading)"
            }
        );
        ExitCode::from(PASSED)
    } else {
        println!(
            "{} ({seconds:.1} s): fix each line marked - above, then rerun `cargo run -p harness -- dev check`",
            style.bad(&format!("{problems} problem(s) in the course"))
        );
        ExitCode::from(NOT_PASSED)
    }
}

/// The checks that read files only.
fn static_checks(workspace: &Workspace, course: &Course) -> Vec<Group> {
    let mut layout_findings =
        layout::check_exercise_folders(&workspace.exercises(), "exercises", course);
    layout_findings.extend(layout::check_exercise_folders(
        &workspace.solutions(),
        "solutions",
        course,
    ));
    layout_findings.extend(layout::check_reference_folder(
        &workspace.reference(),
        course,
    ));
    let mut drift_findings = Vec::new();
    let mut todo_findings = Vec::new();
    let mut hint_findings = Vec::new();
    for exercise in &course.exercises {
        let stub = workspace.exercises().join(&exercise.id);
        let solution = workspace.solutions().join(&exercise.id);
        drift_findings.extend(drift::check(&stub, &solution, exercise));
        todo_findings.extend(content::check_todos(&stub, &solution, exercise));
        hint_findings.extend(content::check_hints(exercise));
    }
    vec![
        Group {
            title: "exercises/, solutions/ and reference/ hold the course's files and nothing else"
                .into(),
            findings: layout_findings,
            notes: Vec::new(),
        },
        Group {
            title: "every reference exists and matches its hash in reference/manifest.json".into(),
            findings: manifest::check(&workspace.reference(), course),
            notes: Vec::new(),
        },
        Group {
            title: "every stub equals its solution outside the `kata:solution` regions".into(),
            findings: drift_findings,
            notes: Vec::new(),
        },
        Group {
            title: "every stub marks where to work with TODO(EX)".into(),
            findings: todo_findings,
            notes: Vec::new(),
        },
        Group {
            title: "every exercise has hints in harness/course/EX.toml".into(),
            findings: hint_findings,
            notes: Vec::new(),
        },
    ]
}

/// Grades every stub and solution, with a progress line per grading on stderr.
fn grading_checks(
    workspace: &Workspace,
    course: &Course,
    options: &CheckOptions,
) -> anyhow::Result<Vec<Group>> {
    let references = References::open(&workspace.reference())?;
    // The progress lines below replace cargo's own (which would interleave with them).
    let show_progress = !options.quiet;
    let options = CheckOptions {
        quiet: true,
        hidden_seed: None,
        ..options.clone()
    };
    let total = course.exercises.len() * 2;
    let mut done = 0;
    let mut stubs = Group {
        title: "every stub fails as shipped".into(),
        findings: Vec::new(),
        notes: Vec::new(),
    };
    let mut solutions = Group {
        title: "every solution passes, re-rendering each reference within its threshold".into(),
        findings: Vec::new(),
        notes: Vec::new(),
    };
    for exercise in &course.exercises {
        for (is_stub, dir) in [
            (true, workspace.exercises().join(&exercise.id)),
            (false, workspace.solutions().join(&exercise.id)),
        ] {
            done += 1;
            let submission = Submission::at(workspace, &dir);
            if show_progress {
                eprintln!("[{done}/{total}] grading {}…", submission.display);
            }
            let started = Instant::now();
            let report = grade::check(workspace, exercise, &submission, &references, &options)?;
            let seconds = started.elapsed().as_secs_f64();
            if is_stub {
                stubs
                    .findings
                    .extend(grading::judge_stub(exercise, &report));
                stubs.notes.push(format!(
                    "{}: {} points, first failure {} ({seconds:.1} s)",
                    submission.display,
                    kata_report::render::text::score_line(&report),
                    report
                        .checks
                        .iter()
                        .find(|c| !c.passed)
                        .map(|c| format!(
                            "{}{}",
                            c.name,
                            c.diagnosis
                                .as_ref()
                                .map(|d| format!(" ({d})"))
                                .unwrap_or_default()
                        ))
                        .unwrap_or_else(|| "none".into())
                ));
            } else {
                solutions
                    .findings
                    .extend(grading::judge_solution(exercise, &report));
                solutions.notes.push(format!(
                    "{}: {} points ({seconds:.1} s)",
                    submission.display,
                    kata_report::render::text::score_line(&report)
                ));
                solutions
                    .notes
                    .extend(grading::reference_lines(exercise, &report));
            }
        }
    }
    Ok(vec![stubs, solutions])
}

/// `dev migrate`: reads `reference/manifest.json` (migrating an older format in memory, see
/// [`crate::reference::Manifest::migrate`]) and writes it back in the current one.
pub fn migrate() -> ExitCode {
    let run = || -> anyhow::Result<()> {
        let workspace = Workspace::locate();
        let mut references = References::open(&workspace.reference())?;
        let unrecorded: Vec<String> = Course::load()?
            .exercises
            .iter()
            .filter(|e| e.scenes.iter().any(|s| !s.reference_names().is_empty()))
            .filter(|e| !references.manifest().fingerprints.contains_key(&e.id))
            .map(|e| e.id.clone())
            .collect();
        references.save()?;
        println!(
            "reference/{} written in format {}",
            crate::reference::MANIFEST_FILE,
            crate::reference::MANIFEST_VERSION
        );
        if !unrecorded.is_empty() {
            println!(
                "not migrated (their course files changed since bless, or were never blessed): {}; re-bless them",
                unrecorded.join(", ")
            );
        }
        Ok(())
    };
    match run() {
        Ok(()) => ExitCode::from(super::PASSED),
        Err(e) => super::harness_failure(&e, crate::render::Format::Text),
    }
}
