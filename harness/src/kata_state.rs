//! The kata state file: which exercise `watch` is on, which have passed, and how many hints of
//! each `hint` has shown. Kept at `.kata-state.json` in the workspace root (git-ignored), as
//! rustlings keeps its own: never inside `exercises/`, which is the student's.
//!
//! Writes are atomic (a temporary file renamed over the old one), so `watch` and `hint` run in
//! two terminals cannot leave half a file; an unreadable file is a fresh start, never an error.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The file's name in the workspace root.
pub const FILE_NAME: &str = ".kata-state.json";

/// Overrides where the state file is (tests, or a student keeping it elsewhere).
pub const STATE_ENV: &str = "KATA_STATE";

/// What the kata remembers between runs.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct KataState {
    /// 1; bumped on incompatible changes.
    pub version: u32,
    /// The exercise `watch` is working on.
    pub current: Option<String>,
    /// Exercises that have passed under `watch`.
    pub passed: BTreeSet<String>,
    /// For each passed exercise, the `progress::content_hash` of the files that passed: a
    /// pass is remembered for those files only, and a changed folder is graded again.
    pub passed_content: BTreeMap<String, String>,
    /// How many hints of each exercise have been shown.
    pub hints_shown: BTreeMap<String, usize>,
}

impl KataState {
    /// The state file's path: `KATA_STATE` if set, else `.kata-state.json` in `root`.
    pub fn path(root: &Path) -> PathBuf {
        std::env::var_os(STATE_ENV)
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join(FILE_NAME))
    }

    /// Reads the state; a missing or unreadable file is a fresh start.
    pub fn load(path: &Path) -> KataState {
        std::fs::read(path)
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or(KataState {
                version: 1,
                ..Default::default()
            })
    }

    /// Whether `id` passed with the files whose hash is `now` (a pass recorded without a hash,
    /// by an older harness, is not trusted).
    pub fn passes_now(&self, id: &str, now: Option<&str>) -> bool {
        self.passed.contains(id)
            && now.is_some()
            && self.passed_content.get(id).map(String::as_str) == now
    }

    /// Whether `id` passed once but its files have changed since.
    pub fn changed_since_pass(&self, id: &str, now: Option<&str>) -> bool {
        self.passed.contains(id) && !self.passes_now(id, now)
    }

    /// Records the grading of `id` from files whose hash is `content`.
    pub fn record(&mut self, id: &str, passed: bool, content: Option<String>) {
        match (passed, content) {
            (true, Some(hash)) => {
                self.passed.insert(id.to_string());
                self.passed_content.insert(id.to_string(), hash);
            }
            _ => {
                self.passed.remove(id);
                self.passed_content.remove(id);
            }
        }
    }

    /// Writes the state atomically.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let json = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let tmp = path.with_extension(format!("tmp{}", std::process::id()));
        std::fs::write(&tmp, json)?;
        std::fs::rename(&tmp, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_survives_garbage() {
        let dir = std::env::temp_dir().join(format!("kata-state-{}", std::process::id()));
        let path = dir.join("state.json");
        let mut s = KataState::load(&path);
        assert_eq!(s.version, 1);
        s.current = Some("ex2".into());
        s.hints_shown.insert("ex2".into(), 2);
        s.save(&path).unwrap();
        assert_eq!(KataState::load(&path), s);
        std::fs::write(&path, b"{not json").unwrap();
        assert_eq!(KataState::load(&path).current, None);
        let _ = std::fs::remove_dir_all(dir);
    }
}
