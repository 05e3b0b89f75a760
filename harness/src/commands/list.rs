//! `list`: every exercise in course order, with its status from the progress file.

use super::{harness_failure, PASSED};
use crate::course::Course;
use crate::progress::Progress;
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
    for ex in &course.exercises {
        let status = match progress.exercises.get(&ex.id) {
            Some(s) if s.passed => style.good("passed"),
            Some(s) => style.bad(&format!(
                "not passed ({}/{})",
                fmt_points(s.score),
                fmt_points(s.max_score)
            )),
            None => style.dim("not checked"),
        };
        if next.is_none() && !progress.exercises.get(&ex.id).is_some_and(|s| s.passed) {
            next = Some(ex.id.clone());
        }
        println!(
            "{:<5} {:<44} {:<32} {}",
            ex.id, ex.title, ex.section, status
        );
    }
    match next {
        Some(id) => println!("\nNext: cargo run -p harness -- check {id}"),
        None => println!("\nEvery exercise passes. Well done."),
    }
    ExitCode::from(PASSED)
}
