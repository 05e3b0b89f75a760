//! The text format: what a student reads in a terminal.

use super::cap::cap;
use super::style::Style;
use crate::report::{CheckResult, Diagnosis, GradeReport, Verdict};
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
    // One line for what passed, and a reason for checks that did not run said once: the
    // report for one mistake fits on a screen (tests/course/fixtures.rs holds it to that). The
    // passed checks' messages stay in the JSON report and on the page.
    // A reason is the same when it differs only in the check's own scene ("Not checked: scene
    // walls did not render", "... scene still ..."): ex5's ten scenes, all refused by wgpu,
    // took 59 lines before, 41 now.
    let mut reasons: Vec<String> = Vec::new();
    let mut follow_ons: Vec<&str> = Vec::new();
    for check in &report.checks {
        let reason = match check.name.scene() {
            Some(scene) => check
                .message
                .replace(&format!("scene {scene} "), "scene \u{0} "),
            None => check.message.clone(),
        };
        let mut said = check.verdict == Verdict::Skipped && reasons.contains(&reason);
        if check.verdict == Verdict::Skipped && !said {
            reasons.push(reason);
        }
        // A failure that only points back at an earlier one ("wgpu refused it with the same
        // error as scene bounce (see above)") is said once; the later ones are their headings.
        if check.verdict == Verdict::Fail
            && check.hints.is_empty()
            && check.diagnostics.is_empty()
            && check.message.ends_with("(see above).")
        {
            said = follow_ons.contains(&check.message.as_str());
            follow_ons.push(&check.message);
        }
        // A bonus not attempted is its heading alone: its details would read as another
        // mistake in the exercise (they stay in the JSON report and on the page).
        let untried = check.bonus && !check.passed && bonus_status(check) == NOT_ATTEMPTED;
        write_check(&mut out, check, style, !(check.passed || said || untried));
    }
    // Full marks and yet not passed reads as a contradiction: when only checks without points
    // failed (a gate such as the interface check), say so.
    let only_gates = report
        .checks
        .iter()
        .filter(|c| !c.passed && !c.bonus)
        .all(|c| c.max_score == 0.0);
    let verdict = if report.passed {
        style.good("passed")
    } else if only_gates {
        style.bad("not passed: a check without points failed (✗ above)")
    } else {
        style.bad("not passed")
    };
    let adapter = report
        .adapter
        .as_ref()
        .map(|a| format!(" · rendered on {}, {}", a.name, a.driver_info))
        .unwrap_or_default();
    let _ = writeln!(out, "Score {} · {verdict}{adapter}", score_line(report));
    if let Some(sandbox) = &report.sandbox {
        let _ = writeln!(
            out,
            "{}",
            style.dim(&format!("sandbox: {}", sandbox.line()))
        );
    }
    // Where the course came from, when it was not the folder the student is in: a harness run
    // from elsewhere grades another checkout's exercises, and should say so.
    if let Some(ws) = &report.workspace {
        if ws.found_by != crate::report::FoundBy::CurrentDirectory {
            let _ = writeln!(
                out,
                "{}",
                style.dim(&format!("course: {} ({})", ws.root, ws.found_by.words()))
            );
        }
    }
    out
}

/// "10/10", or with bonus checks "10/10 + 4 bonus" (bonus points add to the score beyond the
/// maximum: "14/10" would read as a bug).
pub fn score_line(report: &GradeReport) -> String {
    let bonus: f64 = report
        .checks
        .iter()
        .filter(|c| c.bonus)
        .map(|c| c.score)
        .sum();
    let base = format!(
        "{}/{}",
        fmt_points(report.score - bonus),
        fmt_points(report.max_score)
    );
    if bonus > 0.0 {
        format!("{base} + {} bonus", fmt_points(bonus))
    } else {
        base
    }
}

/// The mark of a bonus the submission did not try.
const NOT_ATTEMPTED: &str = "bonus, not attempted";

/// How an unpassed bonus check is marked: not a failure of the exercise. "not attempted" when
/// the submission does not do what the bonus asks at all (the effect is missing, or the
/// variant changed nothing: `compare/variant.rs`), else "not passed".
fn bonus_status(check: &CheckResult) -> &'static str {
    match check.diagnosis {
        Some(Diagnosis::EffectMissing | Diagnosis::Todo | Diagnosis::VariantIgnored) => {
            NOT_ATTEMPTED
        }
        _ if check.verdict == Verdict::Skipped => "bonus, not run",
        _ => "bonus, not passed",
    }
}

fn write_check(out: &mut String, check: &CheckResult, style: &Style, with_body: bool) {
    let mark = match check.verdict {
        Verdict::Pass => style.good("✓"),
        // A bonus never fails the exercise: it is not drawn as a failure.
        _ if check.bonus => style.dim("○"),
        Verdict::Fail => style.bad("✗"),
        Verdict::Skipped => style.dim("-"),
    };
    let points = points(check);
    let status = if check.bonus && !check.passed {
        format!(" {}", style.dim(&format!("({})", bonus_status(check))))
    } else {
        String::new()
    };
    let _ = writeln!(out, "  {mark} {}{points}{status}", check.title);
    if !with_body {
        return;
    }
    // The body is written unindented, capped as every format caps a check's output, then
    // indented: the cap counts what the student wrote and the tools said, not our indentation.
    let body = check_body(check, style);
    for line in cap(body.trim_end_matches('\n')).lines() {
        let _ = writeln!(out, "      {line}");
    }
}

/// Everything under a check's heading, one line per line, without the indentation.
pub fn check_body(check: &CheckResult, style: &Style) -> String {
    let mut body = String::new();
    let message = if check.verdict == Verdict::Skipped {
        style.dim(&check.message)
    } else {
        check.message.clone()
    };
    for line in message.lines() {
        let _ = writeln!(body, "{line}");
    }
    if check.passed {
        return body;
    }
    for diagnostic in &check.diagnostics {
        if !diagnostic.rendered.is_empty() {
            for line in diagnostic.rendered.trim_end().lines() {
                let _ = writeln!(body, "{line}");
            }
        } else {
            let at = diagnostic
                .position()
                .map(|p| format!("{p}: "))
                .unwrap_or_default();
            // A cause the check's message already states is not said twice: only where it
            // is and the tool's own words follow.
            if !check
                .message
                .contains(diagnostic.message.trim_end_matches('.'))
                || !at.is_empty()
            {
                let _ = writeln!(body, "{at}{}", diagnostic.message);
            }
            if let Some(original) = &diagnostic.original {
                if original != &diagnostic.message {
                    for line in original.trim_end().lines() {
                        let _ = writeln!(body, "  {}", style.dim(line));
                    }
                }
            }
        }
        for hint in &diagnostic.hints {
            let _ = writeln!(body, "hint: {hint}");
        }
    }
    for hint in &check.hints {
        let _ = writeln!(body, "hint: {hint}");
    }
    // A check that points at an earlier one for its cause shows its figures only: its images
    // stay in the JSON report and on the page, and the report for one mistake fits a screen.
    let repeated = check.hints.is_empty() && check.message.contains(crate::report::SAME_MISTAKE);
    for artifact in check.artifacts.iter().filter(|_| !repeated) {
        let _ = writeln!(
            body,
            "{:<11} {}",
            format!("{}:", artifact.kind),
            style.dim(&artifact.path)
        );
    }
    body
}

/// A check's points as its heading shows them, " [3/10]"; nothing for a 0-point gate.
pub fn points(check: &CheckResult) -> String {
    if check.max_score > 0.0 {
        format!(
            " [{}/{}]",
            fmt_points(check.score),
            fmt_points(check.max_score)
        )
    } else {
        String::new()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::cap::MAX_CHECK_OUTPUT_CHARS;

    #[test]
    fn bonus_checks_are_marked_as_bonus_and_counted_apart() {
        let mut passed_bonus = CheckResult::new("particles:gravity", "bonus: gravity", 4.0)
            .pass("Matches the CPU reference.");
        passed_bonus.bonus = true;
        let mut missing = CheckResult::new("particles:drag", "bonus: drag", 1.0)
            .fail("After step 50 ...")
            .diagnose(Diagnosis::EffectMissing);
        missing.bonus = true;
        let mut wrong = CheckResult::new("particles:attractor", "bonus: attractor", 1.0)
            .fail("After step 50 ...");
        wrong.bonus = true;
        let report = GradeReport::new(
            "ex5",
            "Particles",
            "exercises/ex5".to_string(),
            None,
            vec![
                CheckResult::new("particles:bounce", "bounce", 10.0).pass("ok"),
                passed_bonus,
                missing,
                wrong,
            ],
            Default::default(),
        );
        let text = super::report(&report, &Style::plain());
        assert!(text.contains("  ✓ bonus: gravity [4/4]\n"), "{text}");
        assert!(
            text.contains("  ○ bonus: drag [0/1] (bonus, not attempted)\n  ○ bonus: attractor"),
            "a bonus not attempted is its heading alone: {text}"
        );
        assert!(
            text.contains("  ○ bonus: attractor [0/1] (bonus, not passed)\n"),
            "{text}"
        );
        assert!(!text.contains('✗'), "{text}");
        assert!(text.contains("Score 10/10 + 4 bonus · passed"), "{text}");
    }

    #[test]
    fn follow_on_failures_and_reasons_that_differ_only_in_their_scene_are_said_once() {
        let first = CheckResult::new("scene:bounce", "scene bounce", 1.0)
            .fail("wgpu refused to build or draw this scene: the cause.")
            .hint("Fix the cause.");
        let mut checks = vec![first];
        for scene in ["bounce", "walls", "still"] {
            if scene != "bounce" {
                checks.push(
                    CheckResult::new(
                        format!("scene:{scene}").as_str(),
                        format!("scene {scene}"),
                        1.0,
                    )
                    .fail("wgpu refused it with the same error as scene bounce (see above)."),
                );
            }
            let mut particles = CheckResult::new(
                format!("particles:{scene}").as_str(),
                format!("particles of scene {scene}"),
                1.0,
            );
            particles.verdict = Verdict::Skipped;
            particles.message = format!("Not checked: scene {scene} did not render (see above).");
            checks.push(particles);
        }
        let report = GradeReport::new(
            "ex5",
            "Particles",
            "exercises/ex5".to_string(),
            None,
            checks,
            Default::default(),
        );
        let text = super::report(&report, &Style::plain());
        assert_eq!(
            text.matches("did not render (see above)").count(),
            1,
            "{text}"
        );
        assert_eq!(
            text.matches("the same error as scene bounce").count(),
            1,
            "{text}"
        );
        assert!(
            text.contains("  ✗ scene still [0/1]\n  - particles of scene still [0/1]\n"),
            "the later ones are their headings: {text}"
        );
        assert!(text.contains("hint: Fix the cause."), "{text}");
    }

    #[test]
    fn a_long_check_body_is_capped_and_says_so() {
        let check = CheckResult::new("scene:t1", "scene t1 (256x256)", 10.0)
            .fail("x".repeat(MAX_CHECK_OUTPUT_CHARS + 5))
            .hint("cut away");
        let report = GradeReport::new(
            "ex3",
            "Animate",
            "exercises/ex3".to_string(),
            None,
            vec![check],
            Default::default(),
        );
        let text = super::report(&report, &Style::plain());
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[1], "  ✗ scene t1 (256x256) [0/10]");
        assert_eq!(lines[2].trim_start().len(), MAX_CHECK_OUTPUT_CHARS);
        // 5 x, the newline and "hint: cut away".
        assert_eq!(lines[3], "      … output truncated (20 more characters)");
        assert!(lines[4].starts_with("Score 0/10"), "{text}");
    }
}
