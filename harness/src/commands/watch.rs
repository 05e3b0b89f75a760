//! `watch`: grade the current exercise, then again on every save; when it passes, move on to
//! the next exercise that has not. Progress is kept in the kata state file (`kata_state.rs`).
//!
//! Saves are found by polling modification times and sizes (every 300 ms by default): it needs
//! no file-notification crate, works on every file system (network mounts and containers
//! included) and without a terminal, where it prints plain lines instead of clearing the
//! screen. `--once` and `--max-iterations` bound it, for scripts and tests.

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::{Course, ExerciseSpec};
use crate::grade::{self, CheckOptions};
use crate::kata_state::KataState;
use crate::progress::{content_hash, Progress};
use crate::reference::References;
use crate::render::{self, style::Style, Format};
use crate::submission::Submission;
use crate::workspace::Workspace;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, SystemTime};

/// How `watch` runs.
#[derive(Debug, Clone)]
pub struct WatchOptions {
    /// Start here instead of where the state file left off.
    pub exercise: Option<String>,
    /// The folder holding one folder per exercise (default: the workspace's `exercises/`).
    pub exercises_dir: Option<PathBuf>,
    /// Stop after this many gradings (`--once` is 1 round: grade, and move on while passing).
    pub max_iterations: Option<usize>,
    /// Grade once and exit (moving on through every exercise that already passes).
    pub once: bool,
    /// How often to look for saves.
    pub interval: Duration,
    /// How each grading renders and runs.
    pub check: CheckOptions,
    /// Write the student's page after each grading, live (`--page`; [`crate::page`]).
    pub view: crate::page::View,
    /// Also serve the page over HTTP on this address (`--serve`; implies `--page`).
    pub serve: Option<String>,
}

/// What a folder looks like: every file's path, size and modification time.
type Snapshot = Vec<(PathBuf, u64, Option<SystemTime>)>;

/// The files of a submission folder that grading reads (everything but build output).
fn snapshot(dir: &Path) -> Snapshot {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let name = entry.file_name();
            if name == "target" || name.to_string_lossy().starts_with('.') {
                continue;
            }
            let Ok(meta) = entry.metadata() else { continue };
            if meta.is_dir() {
                stack.push(path);
            } else {
                out.push((path, meta.len(), meta.modified().ok()));
            }
        }
    }
    out.sort();
    out
}

/// The first exercise at or after `from` in course order that has not passed with the files it
/// has now (a remembered pass counts only while the folder's content hash is the one that
/// passed).
fn next_unpassed<'a>(
    course: &'a Course,
    state: &KataState,
    dir_of_all: &Path,
    from: usize,
) -> Option<&'a ExerciseSpec> {
    course.exercises[from..]
        .iter()
        .chain(&course.exercises[..from])
        .find(|e| !state.passes_now(&e.id, content_hash(&dir_of_all.join(&e.id), e).as_deref()))
}

/// Runs `watch`.
pub fn run(options: &WatchOptions) -> ExitCode {
    match watch(options) {
        Ok(code) => ExitCode::from(code),
        Err(e) => harness_failure(&e, Format::Text),
    }
}

fn watch(options: &WatchOptions) -> anyhow::Result<u8> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let references = References::open(&workspace.reference())?;
    let dir_of_all = options
        .exercises_dir
        .clone()
        .unwrap_or_else(|| workspace.exercises());
    let state_path = KataState::path(&workspace.root);
    let mut state = KataState::load(&state_path);
    let style = Style::detect();
    let terminal = std::io::stdout().is_terminal();

    // A pass that `check` recorded (the progress file, which `list` shows) counts here too,
    // for the same files: a student who passed ex1-ex4 with `check` and then ran `watch`
    // was taken back to ex1 (student trial).
    if dir_of_all == workspace.exercises() {
        let progress = Progress::load(&workspace.kata());
        for exercise in &course.exercises {
            let now = content_hash(&dir_of_all.join(&exercise.id), exercise);
            let checked = progress
                .exercises
                .get(&exercise.id)
                .is_some_and(|s| s.passed && s.is_current(now.as_deref()));
            if checked && !state.passes_now(&exercise.id, now.as_deref()) {
                state.record(&exercise.id, true, now);
            }
        }
    }
    // Where watch left off, unless that exercise passes now: then the next that does not.
    let resume = state.current.as_deref().and_then(|id| {
        let at = course.exercises.iter().position(|e| e.id == id)?;
        let e = &course.exercises[at];
        if state.passes_now(id, content_hash(&dir_of_all.join(id), e).as_deref()) {
            next_unpassed(&course, &state, &dir_of_all, at).map(|e| e.id.as_str())
        } else {
            Some(id)
        }
    });
    let mut current = match options.exercise.as_deref().or(resume) {
        Some(id) => course.exercise(id)?,
        None => match next_unpassed(&course, &state, &dir_of_all, 0) {
            Some(e) => e,
            None => {
                println!("Every exercise passes. Well done.");
                return Ok(PASSED);
            }
        },
    };
    let limit = if options.once {
        Some(1)
    } else {
        options.max_iterations
    };
    let mut rounds = 0usize;
    let view = crate::page::View {
        page: options.view.page || options.serve.is_some(),
        ..options.view
    };
    let server = match &options.serve {
        Some(address) => Some(super::serve::start(
            crate::page::dir(&workspace),
            address,
            &crate::page::file_name(&current.id),
        )?),
        None => None,
    };
    if let Some(server) = &server {
        if !server.address.ip().is_loopback() {
            eprintln!(
                "warning: serving on {}, which other machines may reach",
                server.address
            );
        }
    }
    loop {
        // One round: grade, and while the exercise passes, move on and grade the next
        // (`--once`: grade the current exercise only, and say which comes next).
        let exit = loop {
            let dir = dir_of_all.join(&current.id);
            state.current = Some(current.id.clone());
            let submission = Submission::at(&workspace, &dir);
            if terminal {
                // Clear the screen so each grading reads from the top, as rustlings does.
                print!("\x1b[2J\x1b[H");
            }
            // Hashed before grading: a save during the grading makes the result stale, not
            // wrongly trusted.
            let content = content_hash(&dir, current);
            if state.changed_since_pass(&current.id, content.as_deref()) {
                println!(
                    "{}",
                    style.dim(&format!(
                        "{} changed since it passed: grading it again.",
                        current.id
                    ))
                );
            }
            let label = grade::output_label(&workspace, current, &submission);
            let page_file = crate::page::file_name(&label);
            if view.page {
                crate::page::live::grading(&workspace, &page_file);
            }
            let (report, outputs) = grade::check_keeping(
                &workspace,
                current,
                &submission,
                &references,
                &options.check,
            )?;
            if dir == workspace.exercises().join(&current.id) {
                Progress::record(&workspace.kata(), &report, content.clone());
            }
            let live = crate::page::live::Live::next();
            let shown = crate::page::show(
                &workspace,
                current,
                &report,
                outputs.as_ref().filter(|_| view.keeps_images()),
                &references,
                &label,
                view,
                Some(live.clone()),
            )?;
            if view.page {
                crate::page::live::graded(&workspace, &page_file, &live);
                if let Some(server) = &server {
                    if let Ok(mut c) = server.current.lock() {
                        c.clone_from(&page_file);
                    }
                }
            }
            let mut text = render::reports(Format::Text, std::slice::from_ref(&report), &style);
            shown.insert_previews(&mut text);
            print!("{text}");
            crate::page::announce(std::slice::from_ref(&shown), Format::Text);
            if let Some(server) = &server {
                println!("served at {}{page_file}", server.url());
            }
            state.record(&current.id, report.passed, content);
            if !report.passed {
                break NOT_PASSED;
            }
            let index = course
                .exercises
                .iter()
                .position(|e| e.id == current.id)
                .unwrap_or(0);
            match next_unpassed(&course, &state, &dir_of_all, index + 1) {
                Some(next) if options.once => {
                    println!(
                        "{}",
                        style.good(&format!(
                            "{} passes. Next: {} (`cargo run -p harness -- watch` grades it).",
                            current.id, next.id
                        ))
                    );
                    state.current = Some(next.id.clone());
                    break PASSED;
                }
                Some(next) => {
                    println!(
                        "{}",
                        style.good(&format!("{} passes: on to {}.", current.id, next.id))
                    );
                    current = next;
                }
                None => {
                    state.current = None;
                    save(&state, &state_path);
                    println!("{}", style.good("Every exercise passes. Well done."));
                    return Ok(PASSED);
                }
            }
        };
        save(&state, &state_path);
        rounds += 1;
        if limit.is_some_and(|n| rounds >= n) {
            return Ok(exit);
        }
        let dir = dir_of_all.join(&current.id);
        // Seen before saying so: a save made right after the line below is never missed.
        let before = snapshot(&dir);
        println!(
            "{}",
            style.dim(&format!(
                "Watching {} for changes (Ctrl-C to stop; `cargo run -p harness -- hint {}` for a hint).",
                Workspace::display(&workspace, &dir),
                current.id
            ))
        );
        let _ = std::io::stdout().flush();
        wait_for_change(&dir, &before, options.interval);
    }
}

fn save(state: &KataState, path: &Path) {
    if let Err(e) = state.save(path) {
        eprintln!(
            "warning: could not save progress to {}: {e}",
            path.display()
        );
    }
}

/// Blocks until a file under `dir` differs from `before`, then a little longer, so that an editor's
/// save-in-several-writes is graded once, complete.
fn wait_for_change(dir: &Path, before: &Snapshot, interval: Duration) {
    loop {
        std::thread::sleep(interval);
        if snapshot(dir) != *before {
            std::thread::sleep(interval.min(Duration::from_millis(200)));
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_file_changes_the_snapshot_and_target_does_not() {
        let dir = std::env::temp_dir().join(format!("kata-watch-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("src")).unwrap();
        std::fs::create_dir_all(dir.join("target")).unwrap();
        std::fs::write(dir.join("src/main.rs"), "fn main() {}").unwrap();
        let a = snapshot(&dir);
        std::fs::write(dir.join("target/junk"), "x").unwrap();
        assert_eq!(snapshot(&dir), a);
        std::fs::write(dir.join("src/main.rs"), "fn main() { }").unwrap();
        assert_ne!(snapshot(&dir), a);
        let _ = std::fs::remove_dir_all(dir);
    }
}
