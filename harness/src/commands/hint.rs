//! `hint EX`: the exercise's hints one level at a time. Each run shows the hints seen so far and
//! one more, and remembers the level in the kata state file; `--reset` starts over.

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::kata_state::KataState;
use crate::render::style::Style;
use crate::render::Format;
use crate::workspace::Workspace;
use std::process::ExitCode;

/// What `hint` prints for `exercise` at `level` hints shown before this run (pure, for tests).
pub fn text(id: &str, title: &str, hints: &[String], before: usize, style: &Style) -> String {
    let total = hints.len();
    if total == 0 {
        return format!(
            "{id} has no hints yet: ask your instructor, or read the course section again.\n"
        );
    }
    let shown = (before + 1).min(total);
    let mut out = format!("{} {}\n", style.bold(id), title);
    for (i, hint) in hints.iter().take(shown).enumerate() {
        out.push_str(&format!("\nHint {} of {total}: {hint}\n", i + 1));
    }
    out.push('\n');
    if shown < total {
        out.push_str(&style.dim(&format!(
            "Run `cargo run -p harness -- hint {id}` again for the next hint ({} left).",
            total - shown
        )));
    } else {
        out.push_str(&style.dim(&format!(
            "That was the last hint. `cargo run -p harness -- hint {id} --reset` starts over."
        )));
    }
    out.push('\n');
    out
}

/// Prints the next hint of `id` and records it.
pub fn run(id: &str, reset: bool) -> ExitCode {
    let course = match Course::load() {
        Ok(c) => c,
        Err(e) => return harness_failure(&e, Format::Text),
    };
    let exercise = match course.exercise(id) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {e:#}");
            return ExitCode::from(NOT_PASSED);
        }
    };
    let workspace = Workspace::locate();
    let path = KataState::path(&workspace.root);
    let mut state = KataState::load(&path);
    if reset {
        state.hints_shown.remove(id);
    }
    let before = state.hints_shown.get(id).copied().unwrap_or(0);
    print!(
        "{}",
        text(
            id,
            &exercise.title,
            &exercise.hints,
            before,
            &Style::detect()
        )
    );
    let shown = (before + 1).min(exercise.hints.len());
    state.hints_shown.insert(id.to_string(), shown);
    if let Err(e) = state.save(&path) {
        eprintln!(
            "warning: could not remember the hint level in {}: {e}",
            path.display()
        );
    }
    ExitCode::from(PASSED)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_more_hint_each_time_then_the_last() {
        let hints = vec!["first".to_string(), "second".to_string()];
        let one = text("ex2", "Triangle", &hints, 0, &Style::plain());
        assert!(one.contains("Hint 1 of 2: first"));
        assert!(!one.contains("second"));
        assert!(one.contains("again for the next hint (1 left)"));
        let two = text("ex2", "Triangle", &hints, 1, &Style::plain());
        assert!(two.contains("Hint 1 of 2: first") && two.contains("Hint 2 of 2: second"));
        assert!(two.contains("That was the last hint"));
        assert_eq!(text("ex2", "Triangle", &hints, 5, &Style::plain()), two);
    }
}
