//! The batch summary: one row per submission and check, as JSON and CSV, and the merge of the
//! summaries of several shards.

use crate::report::{GradeReport, Verdict};
use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the summary's shape.
pub const SUMMARY_VERSION: u32 = 1;

/// `summary.json`: the result of grading a batch (or, merged, a whole class).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// [`SUMMARY_VERSION`].
    pub schema_version: u32,
    /// The exercise graded.
    pub exercise: String,
    /// The shards this summary covers, e.g. `["1/4"]`, or every shard after a merge.
    pub shards: Vec<String>,
    /// One entry per submission, sorted by folder.
    pub submissions: Vec<SubmissionRow>,
}

/// One submission's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubmissionRow {
    /// The folder graded.
    pub submission: String,
    /// Every check passed.
    pub passed: bool,
    /// Points earned.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
    /// The harness could not grade this one (its message); the row then has no checks.
    pub error: Option<String>,
    /// Seconds spent on it.
    pub seconds: f64,
    /// The checks, in order.
    pub checks: Vec<CheckRow>,
}

/// One check of one submission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckRow {
    /// The check's name, e.g. `scene:triangle`.
    pub name: String,
    /// Pass, fail or skipped.
    pub verdict: Verdict,
    /// Points earned.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
    /// The mistake found, if any (a code another harness version wrote loads as it was).
    pub diagnosis: Option<crate::report::Diagnosis>,
    /// A hidden-variant check.
    pub hidden: bool,
}

impl SubmissionRow {
    /// The row for a graded submission.
    pub fn graded(report: &GradeReport, seconds: f64) -> SubmissionRow {
        SubmissionRow {
            submission: report.submission.clone(),
            passed: report.passed,
            score: report.score,
            max_score: report.max_score,
            error: None,
            seconds,
            checks: report
                .checks
                .iter()
                .map(|c| CheckRow {
                    name: c.name.to_string(),
                    verdict: c.verdict,
                    score: c.score,
                    max_score: c.max_score,
                    diagnosis: c.diagnosis.clone(),
                    hidden: c.hidden,
                })
                .collect(),
        }
    }

    /// The row for a submission the harness could not grade.
    pub fn failed(submission: String, error: String, seconds: f64) -> SubmissionRow {
        SubmissionRow {
            submission,
            passed: false,
            score: 0.0,
            max_score: 0.0,
            error: Some(error),
            seconds,
            checks: Vec::new(),
        }
    }
}

impl Summary {
    /// Writes `summary.json` and `summary.csv` into `dir`.
    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut json = serde_json::to_string_pretty(self)?;
        json.push('\n');
        std::fs::write(dir.join("summary.json"), json)?;
        std::fs::write(dir.join("summary.csv"), self.csv())?;
        Ok(())
    }

    /// The CSV: a header, then one row per submission and check (a submission the harness could
    /// not grade gets one row with check `error`).
    pub fn csv(&self) -> String {
        let mut out =
            String::from("submission,exercise,check,verdict,score,max_score,diagnosis,hidden\n");
        for s in &self.submissions {
            if let Some(error) = &s.error {
                out.push_str(&row(&[
                    &s.submission,
                    &self.exercise,
                    "error",
                    "error",
                    "0",
                    "0",
                    error,
                    "false",
                ]));
            }
            for c in &s.checks {
                let verdict = match c.verdict {
                    Verdict::Pass => "pass",
                    Verdict::Fail => "fail",
                    Verdict::Skipped => "skipped",
                };
                out.push_str(&row(&[
                    &s.submission,
                    &self.exercise,
                    &c.name,
                    verdict,
                    &c.score.to_string(),
                    &c.max_score.to_string(),
                    c.diagnosis.as_ref().map_or("", |d| d.as_str()),
                    &c.hidden.to_string(),
                ]));
            }
        }
        out
    }

    /// Reads a `summary.json`.
    pub fn read(path: &Path) -> anyhow::Result<Summary> {
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_slice(&bytes)
            .with_context(|| format!("{} is not a summary", path.display()))
    }

    /// Combines the summaries of several shards of one exercise. A submission in two of them
    /// means the shards overlap, which is refused.
    pub fn merge(parts: Vec<Summary>) -> anyhow::Result<Summary> {
        let Some(first) = parts.first() else {
            bail!("nothing to merge: pass the summary.json of each shard");
        };
        let exercise = first.exercise.clone();
        let mut shards = Vec::new();
        let mut submissions: Vec<SubmissionRow> = Vec::new();
        for part in parts {
            if part.exercise != exercise {
                bail!(
                    "cannot merge summaries of {} and {}: merge one exercise at a time",
                    exercise,
                    part.exercise
                );
            }
            shards.extend(part.shards);
            for s in part.submissions {
                if submissions.iter().any(|o| o.submission == s.submission) {
                    bail!("{} is in two summaries: the shards overlap", s.submission);
                }
                submissions.push(s);
            }
        }
        submissions.sort_by(|a, b| a.submission.cmp(&b.submission));
        shards.sort();
        Ok(Summary {
            schema_version: SUMMARY_VERSION,
            exercise,
            shards,
            submissions,
        })
    }
}

/// One CSV line, quoting fields that need it (RFC 4180).
fn row(fields: &[&str]) -> String {
    let quoted: Vec<String> = fields
        .iter()
        .map(|f| {
            if f.contains([',', '"', '\n', '\r']) {
                format!("\"{}\"", f.replace('"', "\"\""))
            } else {
                f.to_string()
            }
        })
        .collect();
    quoted.join(",") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_with_commas_and_quotes_are_quoted() {
        assert_eq!(
            row(&["a", "b,c", "say \"hi\""]),
            "a,\"b,c\",\"say \"\"hi\"\"\"\n"
        );
    }

    #[test]
    fn merging_refuses_overlapping_shards() {
        let part = |shard: &str, who: &str| Summary {
            schema_version: SUMMARY_VERSION,
            exercise: "ex2".into(),
            shards: vec![shard.into()],
            submissions: vec![SubmissionRow::failed(who.into(), "x".into(), 0.0)],
        };
        let merged = Summary::merge(vec![part("2/2", "b"), part("1/2", "a")]).unwrap();
        assert_eq!(merged.shards, ["1/2", "2/2"]);
        assert_eq!(merged.submissions[0].submission, "a");
        assert!(Summary::merge(vec![part("1/2", "a"), part("2/2", "a")]).is_err());
    }
}
