//! `autograde SUBMISSION`: what the Gradescope autograder's `run_autograder` runs. Grades every
//! exercise found in a submission folder (the student's repository as it is, `exercises/EX`, or
//! folders `EX` at its root) and prints one report for all of them, as `check --all` does.
//! The hidden seed and the exercises of the assignment come from the autograder's settings file
//! (`kata-autograder.toml`, written by `publish gradescope`).

use crate::commands::{harness_failure, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::grade::{self, CheckOptions};
use crate::reference::References;
use crate::render::{self, style::Style, Format};
use crate::submission::Submission;
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The autograder's settings (`kata-autograder.toml`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// The seed of the hidden variants.
    pub hidden_seed: Option<u64>,
    /// The exercises this assignment grades; empty: those found in the submission.
    #[serde(default)]
    pub exercises: Vec<String>,
}

impl Config {
    pub fn read(path: &Path) -> anyhow::Result<Config> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the autograder's settings {}", path.display()))?;
        toml::from_str(&text).with_context(|| format!("{} is not valid", path.display()))
    }
}

/// The folders of `submission` to grade, by exercise id, in course order.
pub fn find(
    course: &Course,
    submission: &Path,
    wanted: &[String],
) -> anyhow::Result<Vec<(String, PathBuf)>> {
    let located = |id: &str| {
        [submission.join("exercises").join(id), submission.join(id)]
            .into_iter()
            .find(|d| d.is_dir())
    };
    if !wanted.is_empty() {
        for id in wanted {
            course.exercise(id)?;
        }
        // One exercise uploaded as loose files (src/main.rs and the shaders at the top).
        if let [id] = wanted {
            if located(id).is_none() && submission.join("src").join("main.rs").is_file() {
                return Ok(vec![(id.clone(), submission.to_path_buf())]);
            }
        }
        return Ok(course
            .exercises
            .iter()
            .filter(|e| wanted.contains(&e.id))
            .map(|e| {
                let dir =
                    located(&e.id).unwrap_or_else(|| submission.join("exercises").join(&e.id));
                (e.id.clone(), dir)
            })
            .collect());
    }
    let found: Vec<_> = course
        .exercises
        .iter()
        .filter_map(|e| located(&e.id).map(|d| (e.id.clone(), d)))
        .collect();
    if found.is_empty() {
        let ids: Vec<_> = course.exercises.iter().map(|e| e.id.as_str()).collect();
        bail!(
            "no exercise folder in the submission: submit your repository as it is (with \
             exercises/{first}/ …) or the exercise folders themselves ({})",
            ids.join(", "),
            first = ids.first().copied().unwrap_or("ex1")
        );
    }
    Ok(found)
}

/// Runs `autograde`.
pub fn run(
    submission: &Path,
    config: Option<&Path>,
    format: Format,
    options: &CheckOptions,
) -> ExitCode {
    match grade_all(submission, config, options) {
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

fn grade_all(
    submission: &Path,
    config: Option<&Path>,
    options: &CheckOptions,
) -> anyhow::Result<Vec<crate::report::GradeReport>> {
    let config = match config {
        Some(path) => Config::read(path)?,
        None => Config::default(),
    };
    let options = CheckOptions {
        hidden_seed: options.hidden_seed.or(config.hidden_seed),
        ..options.clone()
    };
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let references = References::open(&workspace.reference())?;
    let mut reports = Vec::new();
    for (id, dir) in find(&course, submission, &config.exercises)? {
        let exercise = course.exercise(&id)?;
        let folder = Submission::at(&workspace, &dir);
        reports.push(grade::check(
            &workspace,
            exercise,
            &folder,
            &references,
            &options,
        )?);
    }
    Ok(reports)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exercise_folders_in_either_layout_and_says_what_to_submit() {
        let course = Course::load().unwrap();
        let dir = std::env::temp_dir().join(format!("kata-autograde-find-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("exercises/ex3")).unwrap();
        std::fs::create_dir_all(dir.join("ex1")).unwrap();
        let found: Vec<_> = find(&course, &dir, &[])
            .unwrap()
            .into_iter()
            .map(|(id, d)| (id, d.strip_prefix(&dir).unwrap().display().to_string()))
            .collect();
        assert_eq!(
            found,
            [
                ("ex1".to_string(), "ex1".to_string()),
                ("ex3".to_string(), "exercises/ex3".to_string())
            ]
        );
        // The assignment's exercises are graded even when missing (their files check fails).
        let wanted = find(&course, &dir, &["ex2".to_string()]).unwrap();
        assert_eq!(wanted, [("ex2".to_string(), dir.join("exercises/ex2"))]);
        let empty = dir.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        let e = find(&course, &empty, &[]).unwrap_err().to_string();
        assert!(e.contains("exercises/ex1/"), "{e}");
        // Loose files of the one exercise the assignment grades.
        std::fs::create_dir_all(empty.join("src")).unwrap();
        std::fs::write(empty.join("src/main.rs"), "fn main() {}").unwrap();
        let loose = find(&course, &empty, &["ex4".to_string()]).unwrap();
        assert_eq!(loose, [("ex4".to_string(), empty.clone())]);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
