//! `check`: grade one exercise (or all) and print the report.

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::grade::{self, CheckOptions};
use crate::page::{Shown, View};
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

/// Runs `check` for the given exercises and prints the reports (and, with `view`, writes the
/// student's page or prints thumbnails: [`crate::page`]).
pub fn run(
    exercises: &[String],
    source: &Source,
    format: Format,
    options: &CheckOptions,
    view: View,
) -> ExitCode {
    match check_all(exercises, source, options, view) {
        Ok((reports, shown)) => {
            let style = Style::detect();
            if format == Format::Text && shown.iter().any(|s| !s.previews.is_empty()) {
                let texts: Vec<String> = reports
                    .iter()
                    .zip(&shown)
                    .map(|(report, shown)| {
                        let mut text = render::text::report(report, &style);
                        shown.insert_previews(&mut text);
                        text
                    })
                    .collect();
                print!("{}", texts.join("\n"));
            } else {
                print!("{}", render::reports(format, &reports, &style));
            }
            crate::page::announce(&shown, format);
            if reports.iter().all(|r| r.passed) {
                ExitCode::from(PASSED)
            } else {
                ExitCode::from(NOT_PASSED)
            }
        }
        Err(e) => harness_failure(&e, format),
    }
}

type Checked = (Vec<crate::report::GradeReport>, Vec<Shown>);

fn check_all(
    exercises: &[String],
    source: &Source,
    options: &CheckOptions,
    view: View,
) -> anyhow::Result<Checked> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let references = References::open(&workspace.reference())?;
    let mut reports = Vec::new();
    let mut shown = Vec::new();
    let grade_one = |id: &String| -> anyhow::Result<_> {
        let exercise = course.exercise(id)?;
        let dir = match source {
            Source::Exercise => workspace.exercises().join(id),
            Source::Solution => workspace.solutions().join(id),
            Source::Folder(dir) => dir.clone(),
        };
        let submission = Submission::at(&workspace, &dir);
        // Hashed before grading: a save during the grading makes the status stale, not wrong.
        let content = crate::progress::content_hash(&dir, exercise);
        let (report, outputs) = if view.keeps_images() {
            grade::check_keeping(&workspace, exercise, &submission, &references, options)?
        } else {
            let report = grade::check(&workspace, exercise, &submission, &references, options)?;
            (report, None)
        };
        Ok((exercise, submission, content, report, outputs))
    };
    // Two exercises at a time where there are two cores (each grades in its own run folder,
    // as a batch's workers do): one's child waits on its GPU submits while the other's runs or
    // compares. Reports, progress and pages still come in course order.
    let jobs = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(2);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(id) = exercises.get(i) else { break };
                let result = grade_one(id);
                done.lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .push((i, result));
            });
        }
    });
    let mut graded = done.into_inner().unwrap_or_else(|p| p.into_inner());
    graded.sort_by_key(|(i, _)| *i);
    for (_, result) in graded {
        let (exercise, submission, content, report, outputs) = result?;
        if matches!(source, Source::Exercise) {
            Progress::record(&workspace.kata(), &report, content);
        }
        let label = grade::output_label(&workspace, exercise, &submission);
        shown.push(crate::page::show(
            &workspace,
            exercise,
            &report,
            outputs.as_ref(),
            &references,
            &label,
            view,
            None,
        )?);
        reports.push(report);
    }
    Ok((reports, shown))
}
