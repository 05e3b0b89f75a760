//! Where things are: the course workspace and the folders the harness reads and writes.

use std::path::{Path, PathBuf};

/// The course workspace being graded. The harness only writes under `target/kata/` (and
/// `reference/`, when an instructor blesses).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The folder holding the workspace `Cargo.toml`.
    pub root: PathBuf,
    /// How it was found, for the report.
    pub found_by: FoundBy,
}

/// How the harness found its workspace: recorded in every report, so it lives with the report.
pub use crate::report::FoundBy;

/// Whether `dir` is a course workspace: a Cargo workspace with the course's files.
fn is_course(dir: &Path) -> bool {
    dir.join("harness/course/course.toml").is_file()
        && std::fs::read_to_string(dir.join("Cargo.toml")).is_ok_and(|t| t.contains("[workspace]"))
}

impl Workspace {
    /// The workspace to grade: `KATA_WORKSPACE` when set (an explicit choice wins, as cargo's
    /// own variables do; tests grade scratch copies of the course this way); else the course
    /// the current directory is in, found upward; else the folder this harness was compiled in.
    pub fn locate() -> Workspace {
        let (root, found_by) = if let Some(dir) = std::env::var_os("KATA_WORKSPACE") {
            (PathBuf::from(dir), FoundBy::Environment)
        } else if let Some(dir) = std::env::current_dir().ok().and_then(|cwd| {
            cwd.ancestors()
                .find(|d| is_course(d))
                .map(Path::to_path_buf)
        }) {
            (dir, FoundBy::CurrentDirectory)
        } else {
            (
                Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."),
                FoundBy::CompiledIn,
            )
        };
        let root = root.canonicalize().unwrap_or(root);
        Workspace { root, found_by }
    }

    /// The workspace at `root`, as named by the caller (tests, tools).
    pub fn at(root: &Path) -> Workspace {
        Workspace {
            root: root.canonicalize().unwrap_or_else(|_| root.to_path_buf()),
            found_by: FoundBy::Environment,
        }
    }

    /// The students' stubs.
    pub fn exercises(&self) -> PathBuf {
        self.root.join("exercises")
    }

    /// The instructor's solutions.
    pub fn solutions(&self) -> PathBuf {
        self.root.join("solutions")
    }

    /// Committed reference outputs.
    pub fn reference(&self) -> PathBuf {
        self.root.join("reference")
    }

    /// The framework crate every submission links.
    pub fn headless(&self) -> PathBuf {
        self.root.join("headless")
    }

    /// The runner protocol's crate, which the framework depends on: a staged build reads it
    /// too, and its sources are part of the framework's key.
    pub fn protocol(&self) -> PathBuf {
        self.root.join("crates").join("protocol")
    }

    /// Everything the harness writes while grading.
    pub fn kata(&self) -> PathBuf {
        self.root.join("target").join("kata")
    }

    /// `path` relative to the workspace when inside it, for messages a student can click.
    pub fn display(&self, path: &Path) -> String {
        let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        match path.strip_prefix(&self.root) {
            Ok(rel) => rel.display().to_string(),
            Err(_) => path.display().to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_course_is_recognised_by_its_files_and_found_upward() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        assert!(is_course(&root));
        assert!(!is_course(&root.join("harness")));
        let found = root
            .join("harness/src")
            .ancestors()
            .find(|d| is_course(d))
            .map(|d| d.canonicalize().unwrap());
        assert_eq!(found, Some(root.canonicalize().unwrap()));
        assert!(!is_course(Path::new("/")));
    }
}
