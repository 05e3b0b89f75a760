//! Solution regions: the `// kata:solution begin` / `// kata:solution end` lines that mark, in a
//! solution's Rust and WGSL, the parts a stub replaces with its TODOs (as nbgrader's
//! `### BEGIN SOLUTION` does). Outside them a stub must equal its solution line for line, so
//! the two cannot drift apart; `harness dev check` enforces it and `harness dev mark` inserts
//! the markers where a solution and its stub differ now.
//!
//! Both languages use `//` comments, so one syntax serves both. The markers are plain comments:
//! they change nothing a solution does, and they are removed ([`strip`]) wherever solution text
//! is shown (the diff report).

/// The line that opens a solution region (surrounding whitespace ignored).
pub const BEGIN: &str = "// kata:solution begin";
/// The line that closes it.
pub const END: &str = "// kata:solution end";

/// A solution's text cut at its markers: the common parts around the regions.
#[derive(Debug, Clone, PartialEq)]
pub struct Marked<'a> {
    /// The lines outside the regions, one segment before, between and after them (so one more
    /// segment than regions), each with the 1-based solution line number of its first line.
    pub segments: Vec<Segment<'a>>,
}

/// Consecutive solution lines outside any region.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment<'a> {
    /// 1-based line number (in the solution) of the first line.
    pub first_line: usize,
    /// The lines, without line endings.
    pub lines: Vec<&'a str>,
}

impl Marked<'_> {
    /// How many solution regions the text has.
    pub fn regions(&self) -> usize {
        self.segments.len() - 1
    }
}

/// A marker out of place: a line number (1-based) and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerError {
    /// Where.
    pub line: usize,
    /// What.
    pub message: String,
}

fn is_marker(line: &str, marker: &str) -> bool {
    line.trim() == marker
}

/// Whether a line is a solution marker of either kind.
pub fn is_marker_line(line: &str) -> bool {
    is_marker(line, BEGIN) || is_marker(line, END)
}

/// Cuts a solution at its markers; regions may not nest and every one must close.
pub fn parse(text: &str) -> Result<Marked<'_>, MarkerError> {
    let mut segments = vec![Segment {
        first_line: 1,
        lines: Vec::new(),
    }];
    let mut open: Option<usize> = None;
    for (i, line) in text.lines().enumerate() {
        let number = i + 1;
        if is_marker(line, BEGIN) {
            if let Some(at) = open {
                return Err(MarkerError {
                    line: number,
                    message: format!(
                        "`{BEGIN}` inside the region opened at line {at}; regions do not nest"
                    ),
                });
            }
            open = Some(number);
        } else if is_marker(line, END) {
            if open.take().is_none() {
                return Err(MarkerError {
                    line: number,
                    message: format!("`{END}` without a `{BEGIN}` before it"),
                });
            }
            segments.push(Segment {
                first_line: number + 1,
                lines: Vec::new(),
            });
        } else if open.is_none() {
            segments.last_mut().expect("never empty").lines.push(line);
        }
    }
    match open {
        Some(at) => Err(MarkerError {
            line: at,
            message: format!("the region opened here has no `{END}`"),
        }),
        None => Ok(Marked { segments }),
    }
}

/// The text without its marker lines: what a reader of the solution should see.
pub fn strip(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        if !is_marker_line(line) {
            out.push_str(line);
        }
    }
    out
}

/// Where a stub departs from its solution outside the solution's regions.
#[derive(Debug, Clone, PartialEq)]
pub struct Drift {
    /// 1-based line in the solution.
    pub solution_line: usize,
    /// 1-based line in the stub, where known.
    pub stub_line: Option<usize>,
    /// What differs, quoting both sides.
    pub message: String,
}

/// Lines equal up to trailing whitespace (editors disagree about it; nothing else may differ).
fn same(a: &str, b: &str) -> bool {
    a.trim_end() == b.trim_end()
}

/// Checks that `stub` equals the solution outside its regions: the first segment starts the
/// stub, the last ends it, and the others appear in order between them (each region of the
/// solution may become any text in the stub, including none).
///
/// Taking each middle segment at its earliest occurrence is enough: if any placement exists,
/// the earliest one leaves the most room for the segments after it.
pub fn conform(marked: &Marked<'_>, stub: &str) -> Result<(), Drift> {
    let stub_lines: Vec<&str> = stub.lines().collect();
    let segments = &marked.segments;
    let first = &segments[0];
    let quote = |s: &str| format!("`{}`", s.trim());
    if segments.len() == 1 {
        // No region: the files must be identical.
        let common = first.lines.len().min(stub_lines.len());
        if let Some(i) = (0..common).find(|&i| !same(first.lines[i], stub_lines[i])) {
            return Err(Drift {
                solution_line: i + 1,
                stub_line: Some(i + 1),
                message: format!(
                    "the solution has {} where the stub has {}, and the solution marks no region here",
                    quote(first.lines[i]),
                    quote(stub_lines[i])
                ),
            });
        }
        if first.lines.len() != stub_lines.len() {
            return Err(Drift {
                solution_line: common + 1,
                stub_line: Some(common + 1),
                message: format!(
                    "the solution has {} lines and the stub {}, and the solution marks no region",
                    first.lines.len(),
                    stub_lines.len()
                ),
            });
        }
        return Ok(());
    }
    // The first segment is the stub's start.
    for (i, line) in first.lines.iter().enumerate() {
        match stub_lines.get(i) {
            Some(s) if same(s, line) => {}
            other => {
                return Err(Drift {
                    solution_line: first.first_line + i,
                    stub_line: Some(i + 1),
                    message: format!(
                    "before the first solution region, the solution has {} where the stub has {}",
                    quote(line),
                    other.map_or("nothing".to_string(), |s| quote(s))
                ),
                })
            }
        }
    }
    // The last segment is the stub's end.
    let last = segments.last().expect("two or more");
    let tail_start = stub_lines.len().checked_sub(last.lines.len());
    let Some(tail_start) = tail_start.filter(|&t| t >= first.lines.len()) else {
        return Err(Drift {
            solution_line: last.first_line,
            stub_line: None,
            message: format!(
                "the stub is too short to end with the {} line(s) after the last solution region",
                last.lines.len()
            ),
        });
    };
    for (i, line) in last.lines.iter().enumerate() {
        let s = stub_lines[tail_start + i];
        if !same(s, line) {
            return Err(Drift {
                solution_line: last.first_line + i,
                stub_line: Some(tail_start + i + 1),
                message: format!(
                    "after the last solution region, the solution has {} where the stub has {}",
                    quote(line),
                    quote(s)
                ),
            });
        }
    }
    // The middle segments, in order, between the two.
    let mut at = first.lines.len();
    for segment in &segments[1..segments.len() - 1] {
        let n = segment.lines.len();
        let found = (at..=tail_start.saturating_sub(n).max(at))
            .filter(|&start| start + n <= tail_start)
            .find(|&start| {
                segment
                    .lines
                    .iter()
                    .zip(&stub_lines[start..start + n])
                    .all(|(a, b)| same(a, b))
            });
        match found {
            Some(start) => at = start + n,
            None => {
                return Err(Drift {
                    solution_line: segment.first_line,
                    stub_line: Some(at + 1),
                    message: format!(
                        "the {n} line(s) outside any solution region from solution line {} (starting {}) \
                         are not in the stub after its line {at}",
                        segment.first_line,
                        segment.lines.first().map_or("an empty line".into(), |l| quote(l))
                    ),
                })
            }
        }
    }
    Ok(())
}

/// The solution with markers inserted around every run of lines where it differs from the stub
/// (a line-based diff). Used once per exercise by `harness dev mark`; an instructor then reviews
/// and may widen the regions. A solution that already has markers is returned unchanged.
pub fn mark(solution: &str, stub: &str) -> String {
    if solution.lines().any(is_marker_line) {
        return solution.to_string();
    }
    let diff = similar::TextDiff::from_lines(solution, stub);
    let old: Vec<&str> = solution.split_inclusive('\n').collect();
    let mut out = String::with_capacity(solution.len() + 256);
    let mut pending: Option<std::ops::Range<usize>> = None;
    // A region's marker takes the indentation of the first line it holds, else of the line after.
    let indent_at = |i: usize| -> String {
        old.get(i)
            .or(old.last())
            .map(|l| l.chars().take_while(|c| *c == ' ' || *c == '\t').collect())
            .unwrap_or_default()
    };
    let flush = |range: std::ops::Range<usize>, out: &mut String| {
        let indent = indent_at(range.start);
        out.push_str(&format!("{indent}{BEGIN}\n"));
        for line in &old[range.clone()] {
            out.push_str(line);
        }
        if !out.ends_with('\n') {
            out.push('\n');
        }
        out.push_str(&format!("{indent}{END}\n"));
    };
    let new: Vec<&str> = stub.split_inclusive('\n').collect();
    for op in diff.ops() {
        let range = op.old_range();
        // Explanations only the stub has (comments with no TODO) are worth having in the
        // solution too: copying them there keeps the region list to the real differences.
        let explanation = op.tag() == similar::DiffTag::Insert
            && new[op.new_range()].iter().all(|l| {
                let t = l.trim();
                t.is_empty() || (t.starts_with("//") && !t.contains("TODO"))
            });
        if explanation {
            if let Some(p) = pending.take() {
                flush(p, &mut out);
            }
            for line in &new[op.new_range()] {
                out.push_str(line);
            }
            continue;
        }
        match op.tag() {
            similar::DiffTag::Equal => {
                if let Some(p) = pending.take() {
                    flush(p, &mut out);
                }
                for line in &old[range] {
                    out.push_str(line);
                }
            }
            _ => {
                pending = Some(match pending.take() {
                    Some(p) => p.start..range.end,
                    None => range,
                });
            }
        }
    }
    if let Some(p) = pending.take() {
        flush(p, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOLUTION: &str = "fn main() {\n    // kata:solution begin\n    let x = 1;\n    println!(\"{x}\");\n    // kata:solution end\n}\n";

    #[test]
    fn a_stub_may_replace_a_region_with_anything() {
        let marked = parse(SOLUTION).unwrap();
        assert_eq!(marked.regions(), 1);
        assert_eq!(conform(&marked, "fn main() {\n    todo!()\n}\n"), Ok(()));
        assert_eq!(conform(&marked, "fn main() {\n}\n"), Ok(()));
    }

    #[test]
    fn a_change_outside_a_region_is_drift_with_both_lines() {
        let marked = parse(SOLUTION).unwrap();
        let drift = conform(&marked, "fn main2() {\n    todo!()\n}\n").unwrap_err();
        assert_eq!(drift.solution_line, 1);
        assert!(
            drift.message.contains("`fn main2() {`"),
            "{}",
            drift.message
        );
        let drift = conform(&marked, "fn main() {\n    todo!()\n}\n// extra\n").unwrap_err();
        assert!(
            drift.message.contains("after the last"),
            "{}",
            drift.message
        );
    }

    #[test]
    fn middle_segments_must_appear_in_order() {
        let solution = "a\n// kata:solution begin\nx\n// kata:solution end\nb\nc\n// kata:solution begin\ny\n// kata:solution end\nd\n";
        let marked = parse(solution).unwrap();
        assert_eq!(marked.regions(), 2);
        assert_eq!(conform(&marked, "a\nTODO\nb\nc\nTODO\nd\n"), Ok(()));
        assert_eq!(conform(&marked, "a\nb\nc\nd\n"), Ok(()));
        let drift = conform(&marked, "a\nb\nX\nd\n").unwrap_err();
        assert_eq!(drift.solution_line, 5);
        // A segment may not overlap the stub's tail.
        let drift = conform(&marked, "a\nd\n").unwrap_err();
        assert_eq!(drift.solution_line, 5, "{drift:?}");
    }

    #[test]
    fn without_regions_the_files_must_be_equal() {
        let marked = parse("a\nb\n").unwrap();
        assert_eq!(conform(&marked, "a\nb  \n"), Ok(()));
        assert_eq!(conform(&marked, "a\nc\n").unwrap_err().solution_line, 2);
        assert!(conform(&marked, "a\nb\nc\n").is_err());
    }

    #[test]
    fn misplaced_markers_are_errors_with_lines() {
        let nested = "// kata:solution begin\n// kata:solution begin\n";
        assert_eq!(parse(nested).unwrap_err().line, 2);
        assert_eq!(parse("x\n// kata:solution end\n").unwrap_err().line, 2);
        assert_eq!(parse("// kata:solution begin\nx\n").unwrap_err().line, 1);
    }

    #[test]
    fn strip_removes_only_marker_lines() {
        assert_eq!(
            strip(SOLUTION),
            "fn main() {\n    let x = 1;\n    println!(\"{x}\");\n}\n"
        );
    }

    #[test]
    fn mark_makes_a_solution_its_stub_conforms_to() {
        let solution = "fn main() {\n    let x = 1;\n    println!(\"{x}\");\n}\n";
        let stub = "fn main() {\n    // TODO: print one\n    todo!()\n}\n";
        let marked_text = mark(solution, stub);
        assert_eq!(marked_text, SOLUTION);
        assert_eq!(strip(&marked_text), solution);
        assert_eq!(conform(&parse(&marked_text).unwrap(), stub), Ok(()));
        // Code or TODOs only the stub has become an empty region; plain comments are copied.
        let with_extra = mark("a\nb\n", "a\n// TODO(ex9): b\nb\n");
        assert_eq!(
            with_extra,
            "a\n// kata:solution begin\n// kata:solution end\nb\n"
        );
        assert_eq!(
            conform(&parse(&with_extra).unwrap(), "a\n// TODO(ex9): b\nb\n"),
            Ok(())
        );
        assert_eq!(mark("a\nb\n", "a\n// why b\nb\n"), "a\n// why b\nb\n");
    }
}
