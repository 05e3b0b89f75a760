//! Turning a translated finding into a `Diagnostic`: location and codespan-style text.
//!
//! We draw our own message (not naga's) over the student's source, so the rendered text says
//! the same thing as `message`; naga's own drawing is kept in `original`.

use std::ops::Range;

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor::NoColor};

use super::source::{floor_char_boundary, line_col};
use kata_diagnostic::{Diagnostic, Severity};

/// One problem in course language, before it is placed in a file.
#[derive(Debug, Clone, Default)]
pub(crate) struct Finding {
    pub message: String,
    pub hints: Vec<String>,
    /// Source ranges with a short label; the first is where the problem is.
    pub labels: Vec<(Range<usize>, String)>,
    /// The tool's own text.
    pub original: Option<String>,
    /// A warning rather than an error.
    pub warning: bool,
}

impl Finding {
    pub fn new(message: impl Into<String>) -> Self {
        Finding {
            message: message.into(),
            ..Finding::default()
        }
    }

    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    pub fn label(mut self, range: Range<usize>, text: impl Into<String>) -> Self {
        self.labels.push((range, text.into()));
        self
    }

    pub fn original(mut self, original: impl Into<String>) -> Self {
        self.original = Some(original.into());
        self
    }
}

/// Places a finding in `path`: line and column of its first label, and the drawing.
pub(crate) fn to_diagnostic(path: &str, src: &str, mut finding: Finding) -> Diagnostic {
    finding.message = articles(&finding.message);
    finding.hints = finding.hints.iter().map(|h| articles(h)).collect();
    let labels: Vec<(Range<usize>, String)> = finding
        .labels
        .into_iter()
        .map(|(r, text)| (clamp(src, r), articles(&text)))
        .collect();
    let (line, column) = match labels.first() {
        Some((r, _)) => {
            let (l, c) = line_col(src, r.start);
            (Some(l), Some(c))
        }
        None => (None, None),
    };
    let rendered = if labels.is_empty() {
        String::new()
    } else {
        draw(path, src, &finding.message, &labels, finding.warning)
    };
    let mut d = Diagnostic::error(finding.message).at(path, line, column);
    if finding.warning {
        d.severity = Severity::Warning;
    }
    d.hints = finding.hints;
    d.rendered = rendered;
    d.original = finding.original;
    d
}

/// "a `f32`" reads "an `f32`": translations write "a `{type}`" and the article is fixed here,
/// once, for the type names that start with a vowel sound.
fn articles(text: &str) -> String {
    let mut out = text.to_string();
    for ty in [
        "f16", "f32", "f64", "i32", "i64", "array", "atomic", "integer", "unusual",
    ] {
        out = out.replace(&format!(" a `{ty}"), &format!(" an `{ty}"));
        out = out.replace(&format!(" a {ty}"), &format!(" an {ty}"));
        if let Some(rest) = out.strip_prefix(&format!("a `{ty}")) {
            out = format!("an `{ty}{rest}");
        }
    }
    out
}

/// Keeps a range inside the source and on character boundaries (codespan requires both).
fn clamp(src: &str, r: Range<usize>) -> Range<usize> {
    let start = floor_char_boundary(src, r.start);
    // An empty range stays empty: codespan draws it as one caret after the previous character,
    // which is where a missing `;` goes.
    let end = floor_char_boundary(src, r.end.max(start));
    start..end
}

/// Draws codespan-style text without colour; empty if codespan cannot draw it.
fn draw(
    path: &str,
    src: &str,
    message: &str,
    labels: &[(Range<usize>, String)],
    warn: bool,
) -> String {
    let file = SimpleFile::new(path, src);
    let labels = labels
        .iter()
        .enumerate()
        .map(|(i, (r, text))| {
            let label = if i == 0 {
                Label::primary((), r.clone())
            } else {
                Label::secondary((), r.clone())
            };
            label.with_message(text.clone())
        })
        .collect();
    let d = if warn {
        CsDiagnostic::warning()
    } else {
        CsDiagnostic::error()
    };
    let d = d.with_message(message).with_labels(labels);
    let mut out = NoColor::new(Vec::new());
    match term::emit(&mut out, &term::Config::default(), &file, &d) {
        Ok(()) => String::from_utf8_lossy(&out.into_inner()).into_owned(),
        Err(_) => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_and_draws_the_first_label() {
        let src = "fn f() {\n  let x = 1\n}\n";
        let at = src.find("1\n").unwrap() + 1;
        let f = Finding::new("missing `;`").label(at..at, "add `;` here");
        let d = to_diagnostic("ex/shader.wgsl", src, f);
        assert_eq!(d.position().unwrap(), "ex/shader.wgsl:2:12");
        assert!(
            d.rendered.starts_with("error: missing `;`\n"),
            "{}",
            d.rendered
        );
        assert!(
            d.rendered.contains("┌─ ex/shader.wgsl:2:12"),
            "{}",
            d.rendered
        );
        assert!(d.rendered.contains("add `;` here"), "{}", d.rendered);
    }

    #[test]
    fn no_labels_means_file_only_and_no_drawing() {
        let d = to_diagnostic("a.wgsl", "x", Finding::new("m"));
        assert_eq!(d.position().unwrap(), "a.wgsl");
        assert!(d.rendered.is_empty());
    }

    #[test]
    fn articles_follow_the_sound() {
        assert_eq!(articles("a `f32` and a `u32`"), "an `f32` and a `u32`");
        assert_eq!(articles("is a `i32`, a vec2"), "is an `i32`, a vec2");
    }

    #[test]
    fn out_of_range_labels_are_clamped() {
        let d = to_diagnostic("a.wgsl", "é", Finding::new("m").label(1..99, "x"));
        assert_eq!(d.position().unwrap(), "a.wgsl:1:1");
    }
}
