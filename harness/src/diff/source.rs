//! The line diff of a submission's source file against the solution's, for the report: hunks
//! with three lines of context, as `diff -u` shows them. `kata:solution` markers are removed
//! from both sides first ([`crate::markers::strip`]): they are not part of the code, and the
//! solution compared with itself must show no difference.

use similar::{ChangeTag, TextDiff};

/// What kind of line a diff line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// In both.
    Context,
    /// Only in the solution.
    Solution,
    /// Only in the submission.
    Submission,
    /// A hunk header (`@@ solution 12-18, submission 12-20 @@`).
    Hunk,
}

/// One line of the diff.
#[derive(Debug, Clone, PartialEq)]
pub struct DiffLine {
    /// Which side it is from.
    pub kind: LineKind,
    /// 1-based line in the solution, when it has one.
    pub solution_line: Option<usize>,
    /// 1-based line in the submission, when it has one.
    pub submission_line: Option<usize>,
    /// The text, without its line ending.
    pub text: String,
}

/// One file compared.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceDiff {
    /// Path inside the exercise folder (`shader.wgsl`, `src/main.rs`).
    pub file: String,
    /// Lines only the submission has.
    pub added: usize,
    /// Lines only the solution has.
    pub removed: usize,
    /// The hunks, flattened; empty when the files are equal.
    pub lines: Vec<DiffLine>,
    /// Why there is no diff (a file missing on one side), if there is none.
    pub problem: Option<String>,
}

/// Diffs `submission` against `solution` (markers stripped from both).
pub fn diff(file: &str, solution: &str, submission: &str) -> SourceDiff {
    let solution = crate::markers::strip(solution);
    let submission = crate::markers::strip(submission);
    let text = TextDiff::from_lines(solution.as_str(), submission.as_str());
    let mut lines = Vec::new();
    let (mut added, mut removed) = (0, 0);
    for group in text.grouped_ops(3) {
        let (first, last) = (&group[0], &group[group.len() - 1]);
        let old = first.old_range().start..last.old_range().end;
        let new = first.new_range().start..last.new_range().end;
        lines.push(DiffLine {
            kind: LineKind::Hunk,
            solution_line: None,
            submission_line: None,
            text: format!(
                "@@ solution lines {}-{}, submission lines {}-{} @@",
                old.start + 1,
                old.end,
                new.start + 1,
                new.end
            ),
        });
        for op in &group {
            for change in text.iter_changes(op) {
                let kind = match change.tag() {
                    ChangeTag::Equal => LineKind::Context,
                    ChangeTag::Delete => {
                        removed += 1;
                        LineKind::Solution
                    }
                    ChangeTag::Insert => {
                        added += 1;
                        LineKind::Submission
                    }
                };
                lines.push(DiffLine {
                    kind,
                    solution_line: change.old_index().map(|i| i + 1),
                    submission_line: change.new_index().map(|i| i + 1),
                    text: change.value().trim_end_matches(['\n', '\r']).to_string(),
                });
            }
        }
    }
    SourceDiff {
        file: file.to_string(),
        added,
        removed,
        lines,
        problem: None,
    }
}

/// A file that could not be compared, and why.
pub fn unavailable(file: &str, problem: impl Into<String>) -> SourceDiff {
    SourceDiff {
        file: file.to_string(),
        added: 0,
        removed: 0,
        lines: Vec::new(),
        problem: Some(problem.into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hunks_number_both_sides_and_ignore_markers() {
        let solution = "a\n// kata:solution begin\nb\n// kata:solution end\nc\n";
        let d = diff("shader.wgsl", solution, "a\nB\nc\n");
        assert_eq!((d.added, d.removed), (1, 1));
        assert_eq!(
            d.lines[0].text,
            "@@ solution lines 1-3, submission lines 1-3 @@"
        );
        let changed: Vec<_> = d
            .lines
            .iter()
            .filter(|l| l.kind != LineKind::Context && l.kind != LineKind::Hunk)
            .map(|l| (l.kind, l.solution_line, l.submission_line, l.text.as_str()))
            .collect();
        assert_eq!(
            changed,
            [
                (LineKind::Solution, Some(2), None, "b"),
                (LineKind::Submission, None, Some(2), "B")
            ]
        );
        assert!(diff("f", solution, "a\nb\nc\n").lines.is_empty());
    }
}
