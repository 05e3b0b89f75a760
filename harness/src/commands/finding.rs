//! One problem with the course, as `dev check` (commands/dev/) and the student edition's check
//! (`publish::edition_check`) report it. A module of its own below both, so that `dev`, which
//! runs the edition check, and the edition check, which makes findings, do not import each
//! other.

/// One problem with the course.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// Which check found it: `layout`, `stray`, `manifest`, `drift`, `todo`, `hints`,
    /// `stub-fails`, `solution-passes`.
    pub check: &'static str,
    /// The file or folder (workspace-relative, with `:LINE` where one is known).
    pub path: String,
    /// What is wrong and what to do.
    pub message: String,
}

impl Finding {
    /// A finding of `check` at `path`.
    pub fn new(check: &'static str, path: impl Into<String>, message: impl Into<String>) -> Self {
        Finding {
            check,
            path: path.into(),
            message: message.into(),
        }
    }
}
