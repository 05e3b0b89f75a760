//! What the CI formats say about one check, and the cap every format puts on it.
//!
//! A check's feedback can be long: rustc and naga diagnostics, a panic message with the student's
//! own output, a wgpu validation dump. CI systems store it (Gradescope shows it in a page, GitHub
//! passes it through a step output, JUnit consumers keep it in a database), so every format caps
//! the text of one check at [`MAX_CHECK_OUTPUT_CHARS`] and says how much it left out. The cap is
//! here, in one place, so that the text, Gradescope, Classroom and JUnit formats cut at the same
//! length and say so in the same words.

use crate::report::{CheckResult, Verdict};

/// The most characters (Unicode scalar values, not bytes) of one check's output any format
/// prints. 4,000 holds a few rustc errors with their source lines; more is rarely read, and it
/// keeps a 20-check Gradescope results.json well under a megabyte.
pub const MAX_CHECK_OUTPUT_CHARS: usize = 4_000;

/// [`cap_at`] with [`MAX_CHECK_OUTPUT_CHARS`].
pub fn cap(text: &str) -> String {
    cap_at(text, MAX_CHECK_OUTPUT_CHARS)
}

/// `text` unchanged when it has at most `limit` characters; otherwise its first `limit`
/// characters, then a line `… output truncated (N more characters)`.
///
/// Every character counts, control characters and escape sequences included: a count that
/// skipped escape sequences would let a student's output of nothing but escapes through uncapped.
/// The cut never falls inside an ANSI escape sequence (the text format's colours), and a cut
/// text that contains one ends with a reset, so a cut never leaves a terminal coloured.
pub fn cap_at(text: &str, limit: usize) -> String {
    let Some((cut, _)) = text.char_indices().nth(limit) else {
        return text.to_string();
    };
    let cut = escape_start_before(text, cut).unwrap_or(cut);
    let kept = &text[..cut];
    let more = text[cut..].chars().count();
    let mut out = String::with_capacity(kept.len() + 64);
    out.push_str(kept);
    if kept.contains('\x1b') {
        out.push_str("\x1b[0m");
    }
    if !kept.is_empty() && !kept.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(&truncation_line(more));
    out
}

/// The line that ends a capped text.
pub fn truncation_line(more: usize) -> String {
    let unit = if more == 1 { "character" } else { "characters" };
    format!("… output truncated ({more} more {unit})")
}

/// When byte `cut` falls inside an escape sequence `ESC [ params final`, where that sequence
/// starts. Only short sequences are recognised (the ones `Style` writes are 4-5 bytes), so a stray
/// `ESC [` followed by a long run of digits is cut like any other text.
fn escape_start_before(text: &str, cut: usize) -> Option<usize> {
    const LONGEST: usize = 16;
    let window_start = cut.saturating_sub(LONGEST);
    let start = text[..cut]
        .rfind('\x1b')
        .filter(|&start| start >= window_start)?;
    let sequence = &text.as_bytes()[start..];
    if sequence.get(1) != Some(&b'[') {
        return None;
    }
    // Parameter and intermediate bytes, then one final byte in 0x40..=0x7e.
    let body = sequence[2..]
        .iter()
        .take(LONGEST)
        .position(|b| !(0x20..=0x3f).contains(b))?;
    let end = start + 2 + body;
    let is_final = (0x40..=0x7e).contains(&text.as_bytes()[end]);
    (is_final && end >= cut).then_some(start)
}

/// The plain-text feedback of one check, as the CI formats show it (Gradescope `output`,
/// Classroom `message`, JUnit failure text), before the cap: the message; then, unless the check
/// passed, each diagnostic (drawn codespan-style when it has a source location, else
/// `file:line:column: message` with the tool's own text indented under it) with its hints, and the
/// check's hints. Artifact paths are left out: they name files on the grading machine, which a
/// Gradescope or Classroom reader cannot open (JUnit lists them as properties instead).
pub fn check_body(check: &CheckResult) -> String {
    let mut lines: Vec<String> = check.message.lines().map(str::to_string).collect();
    if check.verdict != Verdict::Pass {
        for diagnostic in &check.diagnostics {
            if !diagnostic.rendered.is_empty() {
                lines.extend(diagnostic.rendered.trim_end().lines().map(str::to_string));
            } else {
                let at = diagnostic
                    .position()
                    .map(|p| format!("{p}: "))
                    .unwrap_or_default();
                lines.push(format!("{at}{}", diagnostic.message));
                if let Some(original) = &diagnostic.original {
                    if original != &diagnostic.message {
                        lines.extend(original.trim_end().lines().map(|l| format!("  {l}")));
                    }
                }
            }
            lines.extend(diagnostic.hints.iter().map(|h| format!("hint: {h}")));
        }
        lines.extend(check.hints.iter().map(|h| format!("hint: {h}")));
    }
    lines.join("\n")
}

/// [`check_body`] under the cap: what the CI formats print for a check.
pub fn capped_check_body(check: &CheckResult) -> String {
    cap(&check_body(check))
}

/// The first line of `text`, at most `limit` characters (the last replaced by `…` when cut), for
/// one-line summaries such as JUnit's `message` attribute; the full text goes under the cap
/// elsewhere.
pub fn first_line(text: &str, limit: usize) -> String {
    let line = text.lines().next().unwrap_or("");
    if line.chars().count() <= limit {
        return line.to_string();
    }
    let mut short: String = line.chars().take(limit.saturating_sub(1)).collect();
    short.push('…');
    short
}

#[cfg(test)]
mod tests {
    use super::*;
    use kata_diagnostic::Diagnostic;

    #[test]
    fn short_text_is_unchanged() {
        assert_eq!(cap_at("abc", 3), "abc");
        assert_eq!(cap_at("", 0), "");
        assert_eq!(cap("a\nb\n"), "a\nb\n");
    }

    #[test]
    fn long_text_keeps_limit_characters_and_says_how_many_are_left() {
        let capped = cap_at("abcdefghij", 4);
        assert_eq!(capped, "abcd\n… output truncated (6 more characters)");
        assert_eq!(
            cap_at("abcde", 4),
            "abcd\n… output truncated (1 more character)"
        );
        // A cut at a line end adds no empty line.
        assert_eq!(
            cap_at("abc\ndef", 4),
            "abc\n… output truncated (3 more characters)"
        );
    }

    #[test]
    fn counts_characters_not_bytes() {
        let text = "é".repeat(10);
        let capped = cap_at(&text, 4);
        assert!(capped.starts_with("éééé\n"), "{capped}");
        assert!(capped.ends_with("(6 more characters)"), "{capped}");
    }

    #[test]
    fn default_cap_is_the_named_constant() {
        let text = "x".repeat(MAX_CHECK_OUTPUT_CHARS + 10);
        let capped = cap(&text);
        let kept = capped.lines().next().unwrap();
        assert_eq!(kept.chars().count(), MAX_CHECK_OUTPUT_CHARS);
        assert_eq!(
            capped.lines().last().unwrap(),
            "… output truncated (10 more characters)"
        );
        assert_eq!(
            cap(&"x".repeat(MAX_CHECK_OUTPUT_CHARS)).len(),
            MAX_CHECK_OUTPUT_CHARS
        );
    }

    #[test]
    fn never_cuts_inside_an_escape_sequence() {
        // "ab" then ESC [ 2 m (4 bytes) then "cd": a cut at 4 characters lands inside the escape.
        let text = "ab\x1b[2mcd\x1b[0m";
        let capped = cap_at(text, 4);
        assert_eq!(capped, "ab\n… output truncated (10 more characters)");
        // A cut after a complete escape keeps it and resets.
        let capped = cap_at(text, 7);
        assert!(capped.starts_with("ab\x1b[2mc\x1b[0m\n"), "{capped:?}");
    }

    #[test]
    fn a_stray_escape_is_counted_and_cut_like_text() {
        let text = format!("\x1b[{}", "1".repeat(100));
        let capped = cap_at(&text, 50);
        assert!(capped.ends_with("(52 more characters)"), "{capped:?}");
    }

    #[test]
    fn first_line_is_short() {
        assert_eq!(first_line("one\ntwo", 10), "one");
        assert_eq!(first_line("abcdef", 4), "abc…");
        assert_eq!(first_line("", 4), "");
    }

    #[test]
    fn body_of_a_failed_check_has_diagnostics_and_hints() {
        let mut check = CheckResult::new("wgsl:shader.wgsl", "shader.wgsl is valid WGSL", 0.0)
            .fail("naga found 2 problems.")
            .hint("Read the first error first.");
        check.diagnostics.push(
            Diagnostic::error("unknown type `vec5`")
                .at("shader.wgsl", Some(3), Some(9))
                .with_hint("Did you mean `vec4`?"),
        );
        let mut drawn = Diagnostic::error("expected `;`");
        drawn.rendered = "error: expected `;`\n  ┌─ shader.wgsl:7:2\n".to_string();
        drawn.original = Some("naga's text".to_string());
        check.diagnostics.push(drawn);
        let mut raw = Diagnostic::error("the tool said");
        raw.original = Some("line one\nline two\n".to_string());
        check.diagnostics.push(raw);
        assert_eq!(
            check_body(&check),
            "naga found 2 problems.\n\
             shader.wgsl:3:9: unknown type `vec5`\n\
             hint: Did you mean `vec4`?\n\
             error: expected `;`\n  ┌─ shader.wgsl:7:2\n\
             the tool said\n  line one\n  line two\n\
             hint: Read the first error first."
        );
    }

    #[test]
    fn body_of_a_passed_check_is_its_message() {
        let check = CheckResult::new("build", "Rust builds", 0.0)
            .pass("Built.")
            .hint("never shown");
        assert_eq!(check_body(&check), "Built.");
    }
}
