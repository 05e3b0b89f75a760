//! A submission: a folder laid out like an exercise's, read (never written) by the harness.

use crate::course::ExerciseSpec;
use crate::diagnostic::Diagnostic;
use crate::workspace::Workspace;
use std::path::{Path, PathBuf};

/// The Rust entry file every exercise has.
pub const MAIN_RS: &str = "src/main.rs";

/// Largest source file the harness reads: far above any real exercise, well below trouble.
const MAX_SOURCE_BYTES: u64 = 4 * 1024 * 1024;

/// A folder to grade and how to name it in feedback.
#[derive(Debug, Clone)]
pub struct Submission {
    /// The folder, absolute.
    pub dir: PathBuf,
    /// The folder as the student knows it (`exercises/ex2`, or the path they passed).
    pub display: String,
}

/// One source file of a submission, as read.
#[derive(Debug, Clone)]
pub struct SourceFile {
    /// Path inside the submission, e.g. `src/main.rs`.
    pub relative: String,
    /// Path as feedback names it, e.g. `exercises/ex2/src/main.rs`.
    pub display: String,
    /// The bytes, unchanged.
    pub bytes: Vec<u8>,
}

impl Submission {
    /// A submission at `dir`, named relative to the workspace when inside it.
    pub fn at(workspace: &Workspace, dir: &Path) -> Submission {
        let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
        Submission {
            display: workspace.display(&dir),
            dir,
        }
    }

    /// The path of a file of the submission as feedback names it.
    pub fn display_path(&self, relative: &str) -> String {
        format!("{}/{}", self.display.trim_end_matches('/'), relative)
    }

    /// Reads the files an exercise needs: `src/main.rs` and its shaders. Every file that is
    /// missing or unreadable becomes a diagnostic instead.
    pub fn read(&self, exercise: &ExerciseSpec) -> (Vec<SourceFile>, Vec<Diagnostic>) {
        let mut files = Vec::new();
        let mut problems = Vec::new();
        if !self.dir.is_dir() {
            problems.push(
                Diagnostic::error(format!("the folder {} does not exist", self.display)).with_hint(
                    format!(
                        "pass a folder laid out like exercises/{}: src/main.rs{}",
                        exercise.id,
                        exercise
                            .shaders
                            .iter()
                            .map(|s| format!(" and {}", s.file))
                            .collect::<String>()
                    ),
                ),
            );
            return (files, problems);
        }
        let wanted = std::iter::once(MAIN_RS.to_string())
            .chain(exercise.shaders.iter().map(|s| s.file.clone()));
        for relative in wanted {
            match self.read_one(&relative) {
                Ok(file) => files.push(file),
                Err(d) => problems.push(*d),
            }
        }
        (files, problems)
    }

    /// A diagnostic when `path` is a symbolic link or lies, through a linked folder, outside
    /// the submission: the grader never follows links (one could name any file on the
    /// machine, a reference included), and the build skips them too.
    fn link_refusal(&self, path: &Path, display: &str) -> Option<Diagnostic> {
        let is_link = std::fs::symlink_metadata(path)
            .map(|m| m.file_type().is_symlink())
            .unwrap_or(false);
        let real = path.canonicalize().ok();
        let outside = real.as_ref().is_some_and(|r| !r.starts_with(&self.dir));
        if !is_link && !outside {
            return None;
        }
        let target = std::fs::read_link(path)
            .ok()
            .or(real)
            .map(|t| t.display().to_string())
            .unwrap_or_else(|| "a missing file".to_string());
        let where_ = if outside {
            "outside the submission"
        } else {
            "inside the submission"
        };
        Some(
            Diagnostic::error(format!(
                "{display} is a symbolic link to {target} ({where_}); the grader reads only regular files inside the submission and does not follow links"
            ))
            .at(display, None, None)
            .with_hint(format!(
                "replace the link with a copy of the file: `cp --remove-destination \"$(readlink -f {display})\" {display}`"
            )),
        )
    }

    fn read_one(&self, relative: &str) -> Result<SourceFile, Box<Diagnostic>> {
        let path = self.dir.join(relative);
        let display = self.display_path(relative);
        if let Some(d) = self.link_refusal(&path, &display) {
            return Err(Box::new(d));
        }
        let meta = std::fs::metadata(&path).map_err(|_| {
            Box::new(Diagnostic::error(format!("{display} is missing"))
                .at(&display, None, None)
                .with_hint(format!(
                    "the exercise needs this file: restore it from the stub with `git checkout -- {display}` if you deleted it"
                )))
        })?;
        if !meta.is_file() {
            return Err(Box::new(
                Diagnostic::error(format!("{display} is not a regular file"))
                    .at(&display, None, None),
            ));
        }
        if meta.len() > MAX_SOURCE_BYTES {
            return Err(Box::new(Diagnostic::error(format!(
                "{display} is {} bytes; the grader reads source files of at most {MAX_SOURCE_BYTES} bytes",
                meta.len()
            ))
            .at(&display, None, None)));
        }
        let bytes = std::fs::read(&path).map_err(|e| {
            Box::new(
                Diagnostic::error(format!("cannot read {display}: {e}")).at(&display, None, None),
            )
        })?;
        Ok(SourceFile {
            relative: relative.to_string(),
            display,
            bytes,
        })
    }
}
