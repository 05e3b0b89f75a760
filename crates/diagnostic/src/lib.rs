//! Diagnostics about a student's files: what is wrong, where, and what to try next.
//!
//! One type for every source of feedback (naga, wgpu validation, rustc, interface checks), so
//! that every output format renders them the same way.

use serde::{Deserialize, Serialize};

/// How serious a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// The submission cannot pass while this stands.
    Error,
    /// Worth fixing, but does not cost points by itself.
    Warning,
}

/// A place in a student's file. Lines and columns count from 1, as editors show them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Location {
    /// The file as the student knows it (the path they passed or the exercise-relative path).
    pub file: String,
    /// 1-based line, when the tool that found the problem knew it.
    pub line: Option<u32>,
    /// 1-based column, when known.
    pub column: Option<u32>,
}

/// One finding about a submission, in course language.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Where the problem is, when it is in a file.
    pub location: Option<Location>,
    /// One sentence saying what is wrong, in the course's words.
    pub message: String,
    /// Actions the student can take ("try ..."), most useful first.
    pub hints: Vec<String>,
    /// The diagnostic drawn codespan-style (file:line:column, the source line, a caret), without
    /// colour. Empty when there is no source to show.
    pub rendered: String,
    /// The tool's own message (naga, wgpu or rustc), kept for whoever wants the raw detail.
    pub original: Option<String>,
}

impl Diagnostic {
    /// An error with a message and no location yet.
    pub fn error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            location: None,
            message: message.into(),
            hints: Vec::new(),
            rendered: String::new(),
            original: None,
        }
    }

    /// Adds a hint (an action to try).
    pub fn with_hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    /// Sets where the problem is.
    pub fn at(mut self, file: impl Into<String>, line: Option<u32>, column: Option<u32>) -> Self {
        self.location = Some(Location {
            file: file.into(),
            line,
            column,
        });
        self
    }

    /// `file:line:column` (or as much of it as is known), for one-line summaries.
    pub fn position(&self) -> Option<String> {
        let loc = self.location.as_ref()?;
        Some(match (loc.line, loc.column) {
            (Some(l), Some(c)) => format!("{}:{}:{}", loc.file, l, c),
            (Some(l), None) => format!("{}:{}", loc.file, l),
            _ => loc.file.clone(),
        })
    }
}
