//! `list`: every exercise in course order, with its status from the progress file. A status is
//! shown only while the exercise's files are the ones it was graded from (their content hash);
//! an exercise changed since is shown as changed, never as passed.

use super::{harness_failure, PASSED};
use crate::course::Course;
use crate::progress::{content_hash, Progress};
use crate::render::style::Style;
use crate::render::text::fmt_points;
use crate::render::Format;
use crate::workspace::Workspace;
use std::process::ExitCode;

/// Prints the exercise list.
pub fn run() -> ExitCode {
    let course = match Course::load() {
        Ok(c) => c,
        Err(e) => return harness_failure(&e, Format::Text),
    };
    let workspace = Workspace::locate();
    let progress = Progress::load(&workspace.kata());
    let style = Style::detect();
    let mut next = None;
    // Columns as wide as their longest entry: a course's titles and sections are its own.
    let width = |text: fn(&crate::course::ExerciseSpec) -> &str| {
        course
            .exercises
            .iter()
            .map(|e| text(e).chars().count())
            .max()
            .unwrap_or(0)
    };
    let (id_width, title_width, section_width) =
        (width(|e| &e.id), width(|e| &e.title), width(|e| &e.section));
    for ex in &course.exercises {
        let now = content_hash(&workspace.exercises().join(&ex.id), ex);
        let recorded = progress.exercises.get(&ex.id);
        let current = recorded.filter(|s| s.is_current(now.as_deref()));
        let status = match (recorded, current) {
            (_, Some(s)) if s.passed => style.good("passed"),
            (_, Some(s)) => style.bad(&format!(
                "not passed ({}/{})",
                fmt_points(s.score),
                fmt_points(s.max_score)
            )),
            (Some(s), None) if s.passed => style.dim("changed since it passed: run check"),
            (Some(_), None) => style.dim("changed since its last check: run check"),
            (None, _) => style.dim("not checked"),
        };
        if next.is_none() && !current.is_some_and(|s| s.passed) {
            next = Some(ex.id.clone());
        }
        println!(
            "{:<id_width$}  {:<title_width$}  {:<section_width$}  {}",
            ex.id, ex.title, ex.section, status
        );
    }
    match next {
        Some(id) => println!("\nNext: cargo run -p harness -- check {id}"),
        None => println!("\nEvery exercise passes. Well done."),
    }
    ExitCode::from(PASSED)
}
