//! `--format gradescope`: the `results.json` a Gradescope autograder writes to
//! `/autograder/results/results.json`.
//!
//! The spec is Gradescope's "Autograder Specifications"
//! (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>, source
//! `gradescope/autograder_samples`, `docs/specs.md`). Every field it defines is optional; these
//! are the ones emitted, and why:
//!
//! | field | value |
//! |---|---|
//! | `score` | points earned, summed over every check of every report. Gradescope takes the submission's score from here (it overrides the sum of the tests) |
//! | `execution_time` | seconds, the reports' `timings.total_ms` summed and rounded |
//! | `output` | a few lines for the whole submission: per exercise, the points of the *visible* checks and how many hidden ones there are (the full score would give hidden results away before Gradescope shows them), the first visible failure and the adapter |
//! | `visibility` | `visible`: the assignment-level default. Tests override it one by one |
//! | `stdout_visibility` | `hidden` (Gradescope's default, said explicitly): what `run_autograder` prints is the harness's progress and cargo's lines about the grading machine, for instructors; everything a student needs is in `output` and the tests |
//! | `tests[]` | one per check, in report order |
//! | `tests[].name` | the check's title (`Rust builds`); with several reports `EX: title`, so that a course-wide run stays readable |
//! | `tests[].score`, `.max_score` | the check's points, so partial credit shows per test. Gates are worth 0 of 0 |
//! | `tests[].status` | `passed` or `failed` (skipped checks fail: they earn nothing). Without it Gradescope shows every 0-point test as passed, and a build that failed must not look green |
//! | `tests[].output` | the check's message, diagnostics and hints as plain text ([`cap::check_body`]), capped at [`cap::MAX_CHECK_OUTPUT_CHARS`] |
//! | `tests[].visibility` | `visible`, or `after_due_date` for a hidden-variant check. While such a test is hidden Gradescope also hides the total score |
//! | `tests[].extra_data` | `exercise`, `check` (the stable check name), `verdict`, `diagnosis`: stored for instructors' exports, not shown |
//!
//! Not emitted: top-level `max_score` (not in the spec: the assignment's points are set in
//! Gradescope), `number` (Gradescope numbers tests in order), `tags`, `leaderboard`, and the
//! `output_format` family (the defaults show test output as preformatted plain text, which is
//! what the diagnostics are drawn for).

use super::cap;
use crate::render::text::fmt_points;
use crate::report::{Diagnosis, GradeReport, Verdict};
use serde::Serialize;

/// The whole results.json.
#[derive(Debug, Serialize)]
struct Results {
    score: f64,
    execution_time: u64,
    output: String,
    visibility: &'static str,
    stdout_visibility: &'static str,
    tests: Vec<Test>,
}

/// One test case: one check.
#[derive(Debug, Serialize)]
struct Test {
    name: String,
    score: f64,
    max_score: f64,
    status: &'static str,
    output: String,
    visibility: &'static str,
    extra_data: TestData,
}

/// Machine-readable identity of a test, stored by Gradescope beside it.
#[derive(Debug, Serialize)]
struct TestData {
    exercise: String,
    check: String,
    verdict: Verdict,
    diagnosis: Option<Diagnosis>,
}

/// Renders one results.json for all reports: scores are summed, tests concatenated.
pub fn render(reports: &[GradeReport]) -> String {
    let several = reports.len() > 1;
    let tests = reports
        .iter()
        .flat_map(|report| {
            report.checks.iter().map(move |check| Test {
                name: if several {
                    format!("{}: {}", report.exercise, check.title)
                } else {
                    check.title.clone()
                },
                score: check.score,
                max_score: check.max_score,
                status: if check.passed { "passed" } else { "failed" },
                output: cap::capped_check_body(check),
                visibility: if check.hidden {
                    "after_due_date"
                } else {
                    "visible"
                },
                extra_data: TestData {
                    exercise: report.exercise.clone(),
                    check: check.name.to_string(),
                    verdict: check.verdict,
                    diagnosis: check.diagnosis.clone(),
                },
            })
        })
        .collect();
    let total_ms: u64 = reports.iter().map(|r| r.timings.total_ms).sum();
    let results = Results {
        score: reports.iter().map(|r| r.score).sum(),
        execution_time: total_ms.saturating_add(500) / 1000,
        output: summary(reports),
        visibility: "visible",
        stdout_visibility: "hidden",
        tests,
    };
    serde_json::to_string_pretty(&results).expect("results serialise") + "\n"
}

/// The submission-level `output`: one paragraph per report, counting only visible checks.
fn summary(reports: &[GradeReport]) -> String {
    let mut paragraphs = Vec::new();
    for report in reports {
        let visible: Vec<_> = report.checks.iter().filter(|c| !c.hidden).collect();
        let hidden = report.checks.len() - visible.len();
        let score: f64 = visible.iter().map(|c| c.score).sum();
        let max_score: f64 = visible.iter().map(|c| c.max_score).sum();
        let mut lines = vec![format!(
            "{} {}: {}/{} points{}.",
            report.exercise,
            report.title,
            fmt_points(score),
            fmt_points(max_score),
            match hidden {
                0 => String::new(),
                1 =>
                    " on the visible checks; 1 hidden check is shown after the due date".to_string(),
                n => format!(
                    " on the visible checks; {n} hidden checks are shown after the due date"
                ),
            }
        )];
        match visible.iter().find(|c| c.verdict == Verdict::Fail) {
            Some(failed) => lines.push(format!("First check that failed: {}.", failed.title)),
            None if visible.iter().all(|c| c.passed) => {
                lines.push("Every visible check passed.".to_string())
            }
            None => {}
        }
        if let Some(adapter) = &report.adapter {
            lines.push(format!(
                "Rendered on {}, {}.",
                adapter.name, adapter.driver_info
            ));
        }
        paragraphs.push(lines.join("\n"));
    }
    paragraphs.join("\n\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::test_reports::{self, failing, long_message, passing, with_hidden};
    use serde::Deserialize;

    /// The results.json shape as Gradescope's spec names it. `deny_unknown_fields` and required
    /// fields make a renamed, missing or extra field fail.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct GsResults {
        score: f64,
        execution_time: u64,
        output: String,
        visibility: String,
        stdout_visibility: String,
        tests: Vec<GsTest>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct GsTest {
        name: String,
        score: f64,
        max_score: f64,
        status: String,
        output: String,
        visibility: String,
        extra_data: GsExtra,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct GsExtra {
        exercise: String,
        check: String,
        verdict: String,
        diagnosis: Option<String>,
    }

    fn parse(reports: &[GradeReport]) -> GsResults {
        let json = render(reports);
        serde_json::from_str(&json).unwrap_or_else(|e| panic!("{e}\n{json}"))
    }

    const VISIBILITIES: [&str; 4] = ["hidden", "after_due_date", "after_published", "visible"];

    #[test]
    fn gradescope_passing_report_scores_full_marks() {
        let results = parse(&[passing()]);
        assert_eq!(results.score, 10.0);
        assert_eq!(results.execution_time, 2);
        assert_eq!(results.visibility, "visible");
        assert_eq!(results.stdout_visibility, "hidden");
        assert_eq!(results.tests.len(), 3);
        for test in &results.tests {
            assert_eq!(test.status, "passed");
            assert_eq!(test.score, test.max_score);
            assert_eq!(test.visibility, "visible");
        }
        assert_eq!(results.tests[0].name, "The exercise's files are there");
        assert!(results.output.contains("Every visible check passed."));
        assert!(results.output.contains("Rendered on llvmpipe"));
    }

    #[test]
    fn gradescope_failing_report_shows_diagnostics_and_fails_zero_point_gates() {
        let results = parse(&[failing()]);
        assert_eq!(results.score, 0.0);
        let wgsl = &results.tests[1];
        assert_eq!(wgsl.status, "failed");
        assert_eq!((wgsl.score, wgsl.max_score), (0.0, 0.0));
        assert!(wgsl.output.contains("shader.wgsl:3:9: unknown type `vec5`"));
        assert!(wgsl.output.contains("hint: Did you mean `vec4`?"));
        assert!(
            wgsl.output.contains("┌─ shader.wgsl:7:2"),
            "{}",
            wgsl.output
        );
        assert_eq!(wgsl.extra_data.exercise, "ex3");
        assert_eq!(wgsl.extra_data.check, "wgsl:shader.wgsl");
        assert_eq!(wgsl.extra_data.verdict, "fail");
        let scene = &results.tests[3];
        assert_eq!(scene.status, "failed");
        assert_eq!((scene.score, scene.max_score), (0.0, 5.0));
        assert_eq!(scene.extra_data.diagnosis.as_deref(), Some("ignores_time"));
        assert!(scene.output.contains("hint: Read the time uniform"));
        // Image paths are on the grading machine: not in Gradescope's output.
        assert!(!scene.output.contains("t0-actual.png"));
        let skipped = &results.tests[4];
        assert_eq!(skipped.status, "failed");
        assert_eq!(skipped.extra_data.verdict, "skipped");
        assert_eq!(skipped.output, "Not run: shader.wgsl is not valid WGSL.");
        assert!(results
            .output
            .contains("First check that failed: shader.wgsl is valid WGSL."));
        for test in &results.tests {
            assert!(VISIBILITIES.contains(&test.visibility.as_str()));
            assert!(["passed", "failed"].contains(&test.status.as_str()));
        }
    }

    #[test]
    fn gradescope_partial_credit_is_per_test() {
        let mut report = passing();
        report.checks[2].score = 2.5;
        report.checks[2].passed = false;
        report.checks[2].verdict = Verdict::Fail;
        report.score = 2.5;
        let results = parse(&[report]);
        assert_eq!(results.score, 2.5);
        assert_eq!(
            (results.tests[2].score, results.tests[2].max_score),
            (2.5, 10.0)
        );
        assert_eq!(results.tests[2].status, "failed");
    }

    #[test]
    fn gradescope_hidden_checks_wait_for_the_due_date_and_stay_out_of_the_summary() {
        let results = parse(&[with_hidden()]);
        let hidden: Vec<_> = results
            .tests
            .iter()
            .filter(|t| t.visibility == "after_due_date")
            .collect();
        assert_eq!(hidden.len(), 1);
        assert_eq!(hidden[0].extra_data.check, "scene:hidden-1");
        // The total counts the hidden check; the student-facing summary does not.
        assert_eq!(results.score, 10.0);
        assert!(
            results.output.contains(
                "10/10 points on the visible checks; 1 hidden check is shown after the due date."
            ),
            "{}",
            results.output
        );
        assert!(!results.output.contains("hidden-1"));
    }

    #[test]
    fn gradescope_output_is_capped() {
        let results = parse(&[long_message()]);
        let output = &results.tests[0].output;
        assert!(output.ends_with("more characters)"), "{output}");
        assert!(output.chars().count() < cap::MAX_CHECK_OUTPUT_CHARS + 60);
    }

    #[test]
    fn gradescope_keeps_special_characters_intact() {
        let results = parse(&[test_reports::special_characters()]);
        let output = &results.tests[0].output;
        assert!(output.contains(test_reports::SPECIAL), "{output:?}");
        assert!(output.contains('\u{1b}') && output.contains('\u{0}'));
    }

    #[test]
    fn gradescope_sums_several_reports_into_one_results_json() {
        let results = parse(&[passing(), failing()]);
        assert_eq!(results.score, 10.0);
        // 1.5 s + 0.7 s, rounded.
        assert_eq!(results.execution_time, 2);
        assert_eq!(results.tests.len(), 3 + 5);
        assert_eq!(results.tests[0].name, "ex2: The exercise's files are there");
        assert_eq!(results.tests[4].name, "ex3: shader.wgsl is valid WGSL");
        assert_eq!(results.output.split("\n\n").count(), 2);
    }

    #[test]
    fn gradescope_snapshot() {
        insta::assert_snapshot!("gradescope_failing", render(&[failing()]));
    }
}
