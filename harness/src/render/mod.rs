//! Output formats. Every format renders the one [`GradeReport`](crate::report::GradeReport).

pub mod style;
pub mod text;

use crate::report::GradeReport;
use clap::ValueEnum;

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Feedback for people, coloured on a terminal unless NO_COLOR is set.
    Text,
    /// The report as JSON (schema in ARCHITECTURE.md), one object per exercise.
    Json,
}

/// Renders reports in a format. Several reports (check --all) become a JSON array.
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
    }
}
