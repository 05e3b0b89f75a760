//! The text format: what a student reads in a terminal.

use super::style::Style;
use crate::report::{CheckResult, GradeReport, Verdict};
use std::fmt::Write;

/// Renders a report for people.
pub fn report(report: &GradeReport, style: &Style) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} {}  {}",
        style.bold(&report.exercise),
        style.bold(&report.title),
        style.dim(&report.submission)
    );
    for check in &report.checks {
        write_check(&mut out, check, style);
    }
    let verdict = if report.passed {
        style.good("passed")
    } else {
        style.bad("not passed")
    };
    let adapter = report
        .adapter
        .as_ref()
        .map(|a| format!(" · rendered on {}, {}", a.name, a.driver_info))
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "Score {}/{} · {verdict}{adapter}",
        fmt_points(report.score),
        fmt_points(report.max_score)
    );
    out
}

fn write_check(out: &mut String, check: &CheckResult, style: &Style) {
    let mark = match check.verdict {
        Verdict::Pass => style.good("✓"),
        Verdict::Fail => style.bad("✗"),
        Verdict::Skipped => style.dim("-"),
    };
    let points = if check.max_score > 0.0 {
        format!(
            " [{}/{}]",
            fmt_points(check.score),
            fmt_points(check.max_score)
        )
    } else {
        String::new()
    };
    let _ = writeln!(out, "  {mark} {}{points}", check.title);
    let body = if check.verdict == Verdict::Skipped {
        style.dim(&check.message)
    } else {
        check.message.clone()
    };
    for line in body.lines() {
        let _ = writeln!(out, "      {line}");
    }
    if check.passed {
        return;
    }
    for diagnostic in &check.diagnostics {
        if !diagnostic.rendered.is_empty() {
            for line in diagnostic.rendered.trim_end().lines() {
                let _ = writeln!(out, "      {line}");
            }
        } else {
            let at = diagnostic
                .position()
                .map(|p| format!("{p}: "))
                .unwrap_or_default();
            let _ = writeln!(out, "      {at}{}", diagnostic.message);
            if let Some(original) = &diagnostic.original {
                if original != &diagnostic.message {
                    for line in original.trim_end().lines() {
                        let _ = writeln!(out, "        {}", style.dim(line));
                    }
                }
            }
        }
        for hint in &diagnostic.hints {
            let _ = writeln!(out, "      hint: {hint}");
        }
    }
    for hint in &check.hints {
        let _ = writeln!(out, "      hint: {hint}");
    }
    for artifact in &check.artifacts {
        let _ = writeln!(
            out,
            "      {:<11} {}",
            format!("{}:", artifact.kind),
            style.dim(&artifact.path)
        );
    }
}

/// Points without a needless ".0".
pub fn fmt_points(points: f64) -> String {
    if points.fract() == 0.0 {
        format!("{points:.0}")
    } else {
        format!("{points:.2}")
    }
}
