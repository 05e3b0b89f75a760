//! Output formats. Every format renders the one [`GradeReport`](crate::report::GradeReport).

pub mod cap;
pub mod classroom;
pub mod gradescope;
pub mod junit;
pub mod style;
pub mod text;

#[cfg(test)]
mod test_reports;

use crate::report::GradeReport;
use clap::ValueEnum;

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Feedback for people, coloured on a terminal unless NO_COLOR is set.
    Text,
    /// The report as JSON (schema in ARCHITECTURE.md), one object per exercise.
    Json,
    /// Gradescope's autograder results.json (write it to /autograder/results/results.json).
    Gradescope,
    /// The result object GitHub Classroom's autograding reporter reads (base64 it into the step
    /// output `result`).
    Classroom,
    /// JUnit XML, for CI test reports.
    Junit,
}

impl Format {
    /// Whether stdout is meant for a program rather than a person: every format but text. A
    /// harness failure in such a format prints a JSON error object on stdout (see
    /// `commands::harness_failure`) so the reader gets something parseable.
    pub fn is_machine_readable(self) -> bool {
        self != Format::Text
    }
}

/// Renders reports in a format. Several reports (check --all) become a JSON array (json), one
/// results.json or result object with every check (gradescope, classroom) or a `<testsuites>`
/// (junit).
pub fn reports(format: Format, reports: &[GradeReport], style: &style::Style) -> String {
    match format {
        Format::Text => reports
            .iter()
            .map(|r| text::report(r, style))
            .collect::<Vec<_>>()
            .join("\n"),
        Format::Json => {
            let json = if reports.len() == 1 {
                serde_json::to_string_pretty(&reports[0])
            } else {
                serde_json::to_string_pretty(reports)
            };
            json.expect("reports serialise") + "\n"
        }
        Format::Gradescope => gradescope::render(reports),
        Format::Classroom => classroom::render(reports),
        Format::Junit => junit::render(reports),
    }
}

/// What a format prints on stdout when the harness itself could not grade (exit 2), so that a
/// CI reader of that format still finds a well-formed document: `None` for text (the message
/// goes to stderr only).
pub fn harness_failure(format: Format, message: &str) -> Option<String> {
    match format {
        Format::Text => None,
        Format::Json => Some(
            serde_json::to_string_pretty(&serde_json::json!({
                "schema_version": crate::report::REPORT_SCHEMA_VERSION,
                "error": message,
            }))
            .expect("json")
                + "\n",
        ),
        Format::Classroom => Some(classroom::harness_error(message)),
        Format::Gradescope => Some(
            serde_json::to_string_pretty(&serde_json::json!({
                "score": 0.0,
                "output": format!("The grader could not grade this submission: {message}"),
                "tests": [],
            }))
            .expect("json")
                + "\n",
        ),
        Format::Junit => Some(format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\"harness\" \
             tests=\"1\" failures=\"0\" errors=\"1\" skipped=\"0\">\n    <testcase classname=\"harness\" \
             name=\"grade\">\n      <error message=\"{}\"/>\n    </testcase>\n  </testsuite>\n</testsuites>\n",
            junit::escape_attribute(message)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_cli_names() {
        let names: Vec<String> = Format::value_variants()
            .iter()
            .map(|f| f.to_possible_value().expect("named").get_name().to_string())
            .collect();
        assert_eq!(names, ["text", "json", "gradescope", "classroom", "junit"]);
        assert_eq!(Format::from_str("junit", false), Ok(Format::Junit));
        assert!(!Format::Text.is_machine_readable());
        assert!(Format::Classroom.is_machine_readable());
    }

    #[test]
    fn reports_dispatches_every_ci_format() {
        let reports = [test_reports::passing()];
        let style = style::Style::plain();
        let render = |format| super::reports(format, &reports, &style);
        assert!(render(Format::Gradescope).contains("\"stdout_visibility\""));
        assert!(render(Format::Classroom).contains("\"version\": 1"));
        assert!(render(Format::Junit).starts_with("<?xml"));
    }
}
