//! `--format classroom`: the result object GitHub Classroom's autograding reporter reads.
//!
//! GitHub Classroom grades with one workflow: grader actions (`autograding-command-grader`,
//! `autograding-python-grader`, …) each set a step output `result`, the base64 of a JSON object,
//! and `autograding-grading-reporter` decodes every runner's `<ID>_RESULTS` environment variable,
//! prints the tests to the log and sends the points to Classroom. The shape is not specified in
//! prose; it is what those actions write and read (`github-education-resources/`
//! `autograding-command-grader` `src/main.js` and `__tests__/main.test.js`;
//! `autograding-grading-reporter` `src/main.js`, `src/console-results.js`,
//! `src/notify-classroom.js`, `src/helpers/test-helpers.js`; the python grader's `runner/`):
//!
//! ```json
//! { "version": 1, "status": "pass" | "fail" | "error", "max_score": 10,
//!   "tests": [ { "name": "…", "status": "pass" | "fail" | "error", "message": "…",
//!                "score": 0, "filename": "shader.wgsl", "line_no": 3 } ] }
//! ```
//!
//! - `status`: `pass` when every report passed. The reporter fails the workflow step on `fail`.
//! - `max_score`: the points available, summed over reports. The reporter sends Classroom the sum
//!   of `tests[].score` out of it (and sends nothing when it is 0).
//! - `tests[]`: the checks that carry points, and the gates that did not pass; a passed 0-point
//!   gate (`files`, `build`, …) is left out. The reporter's log table scores a runner as
//!   (tests passed / tests) × `max_score`, so every passed gate would count there as points the
//!   student does not have (4 passed gates and a failed 10-point scene would show 8/10; Classroom
//!   gets 0/10). A failed or skipped gate stays: it says why nothing else ran. Names are the check
//!   titles; with several reports `EX: title`.
//! - `tests[].score`: the check's points, always present (the reporter adds them up; a missing one
//!   would make the total NaN).
//! - `tests[].message`: the check's message, diagnostics and hints as plain text
//!   ([`cap::check_body`]), capped at [`cap::MAX_CHECK_OUTPUT_CHARS`]: the reporter receives the
//!   whole object, base64-encoded, in one environment variable, and Linux holds at most 128 KiB in
//!   one.
//! - `tests[].filename`, `.line_no`: where the check's first located diagnostic points, else `""`
//!   and 0. Always present: the reporter prints ` - line N` for any `line_no` other than 0,
//!   `undefined` included.
//! - Not emitted: `test_code` (there is no test source to show; the reporter would print it under
//!   every test) and `execution_time`/`duration` (the report times phases, not checks; the
//!   reporter reads neither).
//!
//! Classroom has no hidden tests: hidden-variant checks appear like the others. The reporter prints
//! only the names of failed tests (messages only for `error`), so a workflow that wants students to
//! read the feedback in the log also runs the text format.
//!
//! The harness prints the object itself, not its base64; a workflow step encodes it:
//!
//! ```yaml
//! - id: kata
//!   run: |
//!     code=0
//!     cargo run -q -p harness -- check ex2 --format classroom -q > kata.json || code=$?
//!     echo "result=$(base64 -w0 kata.json)" >> "$GITHUB_OUTPUT"
//!     test "$code" -le 1   # 0 passed, 1 not passed (the reporter grades), 2 the grader broke
//! - uses: classroom-resources/autograding-grading-reporter@v1
//!   env:
//!     KATA_RESULTS: "${{ steps.kata.outputs.result }}"
//!   with:
//!     runners: kata
//! ```

use super::cap;
use crate::report::{CheckResult, GradeReport};
use serde::Serialize;

/// The result format version the reporter expects.
const VERSION: u32 = 1;

/// One runner's result object.
#[derive(Debug, Serialize)]
struct ClassroomResult {
    version: u32,
    status: &'static str,
    max_score: f64,
    tests: Vec<Test>,
}

/// One test of a runner.
#[derive(Debug, Serialize)]
struct Test {
    name: String,
    status: &'static str,
    message: String,
    score: f64,
    filename: String,
    line_no: u32,
}

/// Renders one result object for all reports.
pub fn render(reports: &[GradeReport]) -> String {
    let several = reports.len() > 1;
    let tests = reports
        .iter()
        .flat_map(|report| {
            report
                .checks
                .iter()
                .filter(|check| !(check.passed && check.max_score == 0.0))
                .map(move |check| test(report, check, several))
        })
        .collect();
    let result = ClassroomResult {
        version: VERSION,
        status: if reports.iter().all(|r| r.passed) {
            "pass"
        } else {
            "fail"
        },
        max_score: reports.iter().map(|r| r.max_score).sum(),
        tests,
    };
    serde_json::to_string_pretty(&result).expect("result serialises") + "\n"
}

fn test(report: &GradeReport, check: &CheckResult, several: bool) -> Test {
    let location = check.diagnostics.iter().find_map(|d| d.location.as_ref());
    Test {
        name: if several {
            format!("{}: {}", report.exercise, check.title)
        } else {
            check.title.clone()
        },
        status: if check.passed { "pass" } else { "fail" },
        message: cap::capped_check_body(check),
        score: check.score,
        filename: location.map(|l| l.file.clone()).unwrap_or_default(),
        line_no: location.and_then(|l| l.line).unwrap_or(0),
    }
}

/// The result object for a run the harness could not grade (exit status 2): status `error`, one
/// `error` test carrying the message, which the reporter prints, and no points, so Classroom
/// records nothing rather than a zero. For `commands::harness_failure` to print in this format.
pub fn harness_error(message: &str) -> String {
    let result = ClassroomResult {
        version: VERSION,
        status: "error",
        max_score: 0.0,
        tests: vec![Test {
            name: "shader-kata could not grade this submission".to_string(),
            status: "error",
            message: cap::cap(message),
            score: 0.0,
            filename: String::new(),
            line_no: 0,
        }],
    };
    serde_json::to_string_pretty(&result).expect("result serialises") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::test_reports::{self, failing, long_message, passing, with_hidden};
    use serde::Deserialize;

    /// The object as the reporter reads it. `deny_unknown_fields` and required fields make a
    /// renamed, missing or extra field fail.
    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct CrResult {
        version: u32,
        status: String,
        max_score: f64,
        tests: Vec<CrTest>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct CrTest {
        name: String,
        status: String,
        message: String,
        score: f64,
        filename: String,
        line_no: u32,
    }

    fn parse(json: &str) -> CrResult {
        let result: CrResult = serde_json::from_str(json).unwrap_or_else(|e| panic!("{e}\n{json}"));
        assert_eq!(result.version, 1);
        for test in &result.tests {
            assert!(["pass", "fail", "error"].contains(&test.status.as_str()));
        }
        result
    }

    #[test]
    fn classroom_passing_report_lists_only_scored_checks() {
        let result = parse(&render(&[passing()]));
        assert_eq!(result.status, "pass");
        assert_eq!(result.max_score, 10.0);
        assert_eq!(result.tests.len(), 1, "{:?}", result.tests);
        let scene = &result.tests[0];
        assert_eq!(scene.name, "scene triangle (256x256)");
        assert_eq!((scene.status.as_str(), scene.score), ("pass", 10.0));
        assert_eq!((scene.filename.as_str(), scene.line_no), ("", 0));
    }

    #[test]
    fn classroom_failing_report_keeps_failed_gates_with_their_location() {
        let result = parse(&render(&[failing()]));
        assert_eq!(result.status, "fail");
        assert_eq!(result.max_score, 10.0);
        let names: Vec<_> = result.tests.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "shader.wgsl is valid WGSL",
                "scene t0 (256x256), t = 0 s",
                "scene t1 (256x256), t = 1 s"
            ]
        );
        let wgsl = &result.tests[0];
        assert_eq!(wgsl.status, "fail");
        assert_eq!((wgsl.filename.as_str(), wgsl.line_no), ("shader.wgsl", 3));
        assert!(wgsl.message.contains("hint: Did you mean `vec4`?"));
        assert!(wgsl.message.contains("7 │ }"), "{}", wgsl.message);
        assert_eq!(
            result.tests[2].message,
            "Not run: shader.wgsl is not valid WGSL."
        );
        // The reporter's total: the sum of the test scores.
        assert_eq!(result.tests.iter().map(|t| t.score).sum::<f64>(), 0.0);
    }

    #[test]
    fn classroom_hidden_checks_are_plain_tests() {
        let result = parse(&render(&[with_hidden()]));
        assert_eq!(result.status, "fail");
        assert_eq!(result.max_score, 15.0);
        assert_eq!(result.tests.len(), 2);
        assert_eq!(result.tests[1].status, "fail");
    }

    #[test]
    fn classroom_message_is_capped() {
        let result = parse(&render(&[long_message()]));
        let message = &result.tests[0].message;
        assert!(message.ends_with("more characters)"), "{message}");
        assert!(!message.contains("A hint past the cap."));
    }

    #[test]
    fn classroom_keeps_special_characters_intact() {
        let result = parse(&render(&[test_reports::special_characters()]));
        let test = &result.tests[0];
        assert!(test.name.contains(test_reports::SPECIAL));
        assert!(
            test.message.contains("NUL \u{0} ESC \u{1b}[31m"),
            "{:?}",
            test.message
        );
        assert_eq!((test.filename.as_str(), test.line_no), ("src/<main>.rs", 1));
    }

    #[test]
    fn classroom_merges_several_reports_into_one_object() {
        let result = parse(&render(&[passing(), failing()]));
        assert_eq!(result.status, "fail");
        assert_eq!(result.max_score, 20.0);
        assert_eq!(result.tests.len(), 1 + 3);
        assert_eq!(result.tests[0].name, "ex2: scene triangle (256x256)");
        assert_eq!(result.tests[1].name, "ex3: shader.wgsl is valid WGSL");
        assert_eq!(result.tests.iter().map(|t| t.score).sum::<f64>(), 10.0);
        let all_passed = parse(&render(&[passing(), passing()]));
        assert_eq!(all_passed.status, "pass");
    }

    #[test]
    fn classroom_harness_error_is_an_error_result() {
        let result = parse(&harness_error("no Vulkan adapter"));
        assert_eq!(result.status, "error");
        assert_eq!(result.max_score, 0.0);
        assert_eq!(result.tests[0].status, "error");
        assert_eq!(result.tests[0].message, "no Vulkan adapter");
    }

    #[test]
    fn classroom_snapshot() {
        insta::assert_snapshot!("classroom_failing", render(&[failing()]));
    }
}
