//! The progress file: the last result of each exercise in `exercises/`, for `list`.
//! Kept at `target/kata/progress.json`; deleting it only forgets the statuses.

use crate::report::GradeReport;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The last check of one exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Every check passed.
    pub passed: bool,
    /// Points earned.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
}

/// All recorded statuses, by exercise id.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Exercise id to its last status.
    pub exercises: BTreeMap<String, Status>,
}

fn file(kata_dir: &Path) -> PathBuf {
    kata_dir.join("progress.json")
}

impl Progress {
    /// Reads the progress file; a missing or unreadable one is empty progress.
    pub fn load(kata_dir: &Path) -> Progress {
        std::fs::read(file(kata_dir))
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or_default()
    }

    /// Records a report and writes the file (best effort: progress is a convenience).
    pub fn record(kata_dir: &Path, report: &GradeReport) {
        let mut progress = Progress::load(kata_dir);
        progress.exercises.insert(
            report.exercise.clone(),
            Status {
                passed: report.passed,
                score: report.score,
                max_score: report.max_score,
            },
        );
        let _ = std::fs::create_dir_all(kata_dir);
        if let Ok(json) = serde_json::to_vec_pretty(&progress) {
            let _ = std::fs::write(file(kata_dir), json);
        }
    }
}
