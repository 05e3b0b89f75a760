//! Where things are: the course workspace and the folders the harness reads and writes.

use std::path::{Path, PathBuf};

/// The course workspace the harness belongs to. The harness only writes under `target/kata/`
/// (and `reference/`, when an instructor blesses).
#[derive(Debug, Clone)]
pub struct Workspace {
    /// The folder holding the workspace `Cargo.toml`.
    pub root: PathBuf,
}

impl Workspace {
    /// The workspace this harness was built in. `KATA_WORKSPACE` overrides it (for a harness
    /// binary copied elsewhere).
    pub fn locate() -> Workspace {
        let root = std::env::var_os("KATA_WORKSPACE")
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join(".."));
        let root = root.canonicalize().unwrap_or(root);
        Workspace { root }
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
