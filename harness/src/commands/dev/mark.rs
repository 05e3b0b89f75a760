//! `dev mark EX…`: inserts `kata:solution` markers into a solution around every run of lines
//! where it differs from its stub, so that a new exercise passes the drift check. It shows what
//! it would change and writes only with `--yes`; a file that already has markers is left alone
//! (review and widen regions by hand).

use super::layout::list_exercise;
use crate::commands::{NOT_PASSED, PASSED};
use crate::course::Course;
use crate::markers;
use crate::render::Format;
use crate::workspace::Workspace;
use std::process::ExitCode;

/// Marks the given exercises' solutions.
pub fn run(exercises: &[String], yes: bool) -> ExitCode {
    match mark_all(exercises, yes) {
        Ok(true) if !yes => {
            println!("nothing written: rerun with --yes to write these markers into solutions/");
            ExitCode::from(NOT_PASSED)
        }
        Ok(_) => ExitCode::from(PASSED),
        Err(e) => super::harness_failure(&e, Format::Text),
    }
}

/// Returns whether any file would change (or did).
fn mark_all(exercises: &[String], yes: bool) -> anyhow::Result<bool> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let mut changed = false;
    for id in exercises {
        let exercise = course.exercise(id)?;
        let stub_dir = workspace.exercises().join(id);
        let solution_dir = workspace.solutions().join(id);
        let stub_files = list_exercise(&stub_dir, exercise).sources;
        for file in list_exercise(&solution_dir, exercise).sources {
            if !stub_files.contains(&file) {
                continue;
            }
            let solution = std::fs::read_to_string(solution_dir.join(&file))?;
            let stub = std::fs::read_to_string(stub_dir.join(&file))?;
            let marked = markers::mark(&solution, &stub);
            let path = format!("solutions/{id}/{file}");
            if marked == solution {
                let why = if solution.lines().any(markers::is_marker_line) {
                    "already marked"
                } else {
                    "equal to its stub"
                };
                println!("{path}: unchanged ({why})");
                continue;
            }
            changed = true;
            let regions = markers::parse(&marked).map(|m| m.regions()).unwrap_or(0);
            if yes {
                std::fs::write(solution_dir.join(&file), &marked)?;
                println!("{path}: marked {regions} region(s)");
            } else {
                println!("{path}: would mark {regions} region(s)");
            }
        }
    }
    Ok(changed)
}
