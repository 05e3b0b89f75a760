//! The progress file: the last result of each exercise in `exercises/`, for `list`.
//! Kept at `target/kata/progress.json`; deleting it only forgets the statuses.
//!
//! A result is only as good as the files it was graded from: each status keeps the
//! [`content_hash`] of the submission's graded files, and a status whose hash no longer matches
//! the folder is shown as changed, never as passed (`list`, `watch`).

use crate::course::ExerciseSpec;
use crate::report::GradeReport;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The SHA-256 (hex) of the files grading reads from an exercise folder: every `.rs` file under
/// `src/` (dot files and `target/` left out, as `watch` leaves them out) and the exercise's
/// shaders, each with its path relative to the folder. A missing shader counts as missing, so
/// deleting one changes the hash. Returns `None` when `src/` cannot be read at all.
pub fn content_hash(dir: &Path, exercise: &ExerciseSpec) -> Option<String> {
    let mut files: Vec<PathBuf> = Vec::new();
    let mut stack = vec![dir.join("src")];
    std::fs::read_dir(&stack[0]).ok()?;
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            if name == "target" || name.to_string_lossy().starts_with('.') {
                continue;
            }
            let path = entry.path();
            match entry.file_type() {
                Ok(t) if t.is_dir() => stack.push(path),
                Ok(_) if path.extension().is_some_and(|e| e == "rs") => files.push(path),
                _ => {}
            }
        }
    }
    files.extend(exercise.shaders.iter().map(|s| dir.join(&s.file)));
    let mut named: Vec<(String, PathBuf)> = files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(dir)
                .unwrap_or(&p)
                .to_string_lossy()
                .into_owned();
            (rel.replace('\\', "/"), p)
        })
        .collect();
    named.sort();
    named.dedup_by(|a, b| a.0 == b.0);
    let mut hasher = Sha256::new();
    for (rel, path) in &named {
        hasher.update((rel.len() as u64).to_le_bytes());
        hasher.update(rel.as_bytes());
        match std::fs::read(path) {
            Ok(bytes) => {
                hasher.update([1]);
                hasher.update((bytes.len() as u64).to_le_bytes());
                hasher.update(&bytes);
            }
            Err(_) => hasher.update([0]),
        }
    }
    Some(
        hasher
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect(),
    )
}

/// The last check of one exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Every check passed.
    pub passed: bool,
    /// Points earned.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
    /// [`content_hash`] of the files this status was graded from (absent in files written
    /// before it was kept: such a status is never trusted as current).
    #[serde(default)]
    pub content: Option<String>,
}

impl Status {
    /// Whether this status describes the folder as it is now (its hash is `now`).
    pub fn is_current(&self, now: Option<&str>) -> bool {
        self.content.is_some() && self.content.as_deref() == now
    }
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

    /// Records a report graded from files whose [`content_hash`] is `content`, and writes the
    /// file (best effort: progress is a convenience).
    pub fn record(kata_dir: &Path, report: &GradeReport, content: Option<String>) {
        let mut progress = Progress::load(kata_dir);
        progress.exercises.insert(
            report.exercise.clone(),
            Status {
                passed: report.passed,
                score: report.score,
                max_score: report.max_score,
                content,
            },
        );
        let _ = std::fs::create_dir_all(kata_dir);
        if let Ok(json) = serde_json::to_vec_pretty(&progress) {
            let _ = std::fs::write(file(kata_dir), json);
        }
    }
}
