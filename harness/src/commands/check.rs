//! `check`: grade one exercise (or all) and print the report.

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::grade::{self, CheckOptions};
use crate::progress::Progress;
use crate::reference::References;
use crate::render::{self, style::Style, Format};
use crate::submission::Submission;
use crate::workspace::Workspace;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which folder to grade.
#[derive(Debug, Clone)]
pub enum Source {
    /// The student's stub under `exercises/`.
    Exercise,
    /// The instructor's solution under `solutions/`.
    Solution,
    /// Any folder laid out like the exercise's.
    Folder(PathBuf),
}

/// Runs `check` for the given exercises and prints the reports.
pub fn run(
    exercises: &[String],
    source: &Source,
    format: Format,
    options: &CheckOptions,
) -> ExitCode {
    match check_all(exercises, source, options) {
        Ok(reports) => {
            print!("{}", render::reports(format, &reports, &Style::detect()));
            if reports.iter().all(|r| r.passed) {
                ExitCode::from(PASSED)
            } else {
                ExitCode::from(NOT_PASSED)
            }
        }
        Err(e) => harness_failure(&e, format),
    }
}

fn check_all(
    exercises: &[String],
    source: &Source,
    options: &CheckOptions,
) -> anyhow::Result<Vec<crate::report::GradeReport>> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let references = References::open(&workspace.reference())?;
    let mut reports = Vec::new();
    for id in exercises {
        let exercise = course.exercise(id)?;
        let dir = match source {
            Source::Exercise => workspace.exercises().join(id),
            Source::Solution => workspace.solutions().join(id),
            Source::Folder(dir) => dir.clone(),
        };
        let submission = Submission::at(&workspace, &dir);
        // Hashed before grading: a save during the grading makes the status stale, not wrong.
        let content = crate::progress::content_hash(&dir, exercise);
        let report = grade::check(&workspace, exercise, &submission, &references, options)?;
        if matches!(source, Source::Exercise) {
            Progress::record(&workspace.kata(), &report, content);
        }
        reports.push(report);
    }
    Ok(reports)
}
