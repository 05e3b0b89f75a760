//! The end of a child's output, as feedback shows it. Below the runner, the staged build and
//! the sandbox, which all quote a failed child's stderr with it.

/// The last `n` non-blank lines of a process's output, for feedback.
pub fn last_lines(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}
