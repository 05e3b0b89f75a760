//! `grade EX DIR...`: batch grading of many submission folders, with bounded workers, progress,
//! a CSV and JSON summary, and deterministic shards for a CI matrix. `merge` combines the
//! summaries of the shards.

use super::{harness_failure, HARNESS_FAILED, NOT_PASSED, PASSED};
use crate::course::Course;
use crate::grade::{self, CheckOptions};
use crate::reference::References;
use crate::render::Format;
use crate::submission::Submission;
use crate::summary::{SubmissionRow, Summary, SUMMARY_VERSION};
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use std::collections::VecDeque;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::Instant;

/// `--shard i/n`: the i-th of n deterministic parts of a batch (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which part, from 1.
    pub index: usize,
    /// How many parts.
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard takes i/n with 1 <= i <= n, e.g. 2/4; got '{s}'");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What `grade` was asked to do.
pub struct Batch {
    /// The exercise every folder is a submission of.
    pub exercise: String,
    /// The submission folders.
    pub dirs: Vec<PathBuf>,
    /// Submissions graded at once.
    pub jobs: usize,
    /// Only this part of the batch.
    pub shard: Option<Shard>,
    /// Where summary.json, summary.csv and reports/ go.
    pub summary_dir: PathBuf,
    /// How each check runs.
    pub check: CheckOptions,
}

/// The folders of a shard: sorted by path, then every n-th from the i-th, so that every job of
/// a CI matrix computes the same split from the same list.
pub fn shard_of(mut dirs: Vec<PathBuf>, shard: Option<Shard>) -> Vec<PathBuf> {
    dirs.sort();
    dirs.dedup();
    match shard {
        None => dirs,
        Some(s) => dirs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % s.count == s.index - 1)
            .map(|(_, d)| d)
            .collect(),
    }
}

/// Runs a batch and prints its table; the exit code is 2 if any submission could not be
/// graded, else 1 if any did not pass, else 0.
pub fn run(batch: Batch) -> ExitCode {
    match grade_batch(&batch) {
        Ok(summary) => {
            if summary.submissions.iter().any(|s| s.error.is_some()) {
                ExitCode::from(HARNESS_FAILED)
            } else if summary.submissions.iter().all(|s| s.passed) {
                ExitCode::from(PASSED)
            } else {
                ExitCode::from(NOT_PASSED)
            }
        }
        Err(e) => harness_failure(&e, Format::Text),
    }
}

struct Progress {
    done: usize,
    not_passed: usize,
    errors: usize,
    total: usize,
    started: Instant,
    terminal: bool,
}

impl Progress {
    fn report(&mut self, row: &SubmissionRow) {
        self.done += 1;
        self.not_passed += (!row.passed && row.error.is_none()) as usize;
        self.errors += row.error.is_some() as usize;
        let eta = self.started.elapsed().as_secs_f64() / self.done as f64
            * (self.total - self.done) as f64;
        let mut err = std::io::stderr().lock();
        if self.terminal {
            let _ = write!(
                err,
                "\r\x1b[2K[{}/{}] {} not passed, {} errors · about {:.0} s left · {}",
                self.done, self.total, self.not_passed, self.errors, eta, row.submission
            );
            if self.done == self.total {
                let _ = writeln!(err);
            }
        } else {
            let outcome = match &row.error {
                Some(e) => format!("error: {e}"),
                None if row.passed => format!("passed {}/{}", row.score, row.max_score),
                None => format!("not passed {}/{}", row.score, row.max_score),
            };
            let _ = writeln!(
                err,
                "graded {}/{} {}: {outcome} ({:.1} s)",
                self.done, self.total, row.submission, row.seconds
            );
        }
    }
}

fn grade_batch(batch: &Batch) -> anyhow::Result<Summary> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let exercise = course.exercise(&batch.exercise)?;
    let references = References::open(&workspace.reference())?;
    let dirs = shard_of(batch.dirs.clone(), batch.shard);
    if dirs.is_empty() {
        bail!("no submission folders in this shard: pass the folders to grade");
    }
    let reports_dir = batch.summary_dir.join("reports");
    std::fs::create_dir_all(&reports_dir)
        .with_context(|| format!("creating {}", reports_dir.display()))?;

    let started = Instant::now();
    let queue = Mutex::new(dirs.iter().cloned().enumerate().collect::<VecDeque<_>>());
    let rows = Mutex::new(vec![None; dirs.len()]);
    let progress = Mutex::new(Progress {
        done: 0,
        not_passed: 0,
        errors: 0,
        total: dirs.len(),
        started,
        terminal: std::io::stderr().is_terminal(),
    });
    let options = CheckOptions {
        quiet: true,
        ..batch.check.clone()
    };
    let jobs = batch.jobs.clamp(1, dirs.len());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let Some((i, dir)) = queue.lock().expect("queue").pop_front() else {
                    break;
                };
                let row = grade_one(
                    &workspace,
                    exercise,
                    &references,
                    &dir,
                    &options,
                    &reports_dir,
                    i,
                );
                progress.lock().expect("progress").report(&row);
                rows.lock().expect("rows")[i] = Some(row);
            });
        }
    });
    let submissions: Vec<SubmissionRow> = rows
        .into_inner()
        .expect("rows")
        .into_iter()
        .map(|r| r.expect("every folder graded"))
        .collect();
    let summary = Summary {
        schema_version: SUMMARY_VERSION,
        exercise: exercise.id.clone(),
        shards: vec![batch
            .shard
            .map(|s| s.to_string())
            .unwrap_or_else(|| "1/1".into())],
        submissions,
    };
    summary.write(&batch.summary_dir)?;
    print_table(&summary);
    let seconds = started.elapsed().as_secs_f64();
    println!(
        "graded {} submissions of {} in {seconds:.1} s ({:.1} per minute, {jobs} at a time); \
         summary in {}",
        summary.submissions.len(),
        exercise.id,
        summary.submissions.len() as f64 / seconds * 60.0,
        workspace.display(&batch.summary_dir)
    );
    Ok(summary)
}

fn grade_one(
    workspace: &Workspace,
    exercise: &crate::course::ExerciseSpec,
    references: &References,
    dir: &Path,
    options: &CheckOptions,
    reports_dir: &Path,
    index: usize,
) -> SubmissionRow {
    let started = Instant::now();
    let submission = Submission::at(workspace, dir);
    // A panic while grading one submission (a harness bug) must not lose the batch.
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        grade::check(workspace, exercise, &submission, references, options)
    }));
    let seconds = started.elapsed().as_secs_f64();
    match outcome {
        Ok(Ok(report)) => {
            let name = dir
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let path = reports_dir.join(format!("{:04}-{name}.json", index + 1));
            let _ = std::fs::write(
                &path,
                serde_json::to_vec_pretty(&report).expect("report serialises"),
            );
            SubmissionRow::graded(&report, seconds)
        }
        Ok(Err(e)) => SubmissionRow::failed(submission.display, format!("{e:#}"), seconds),
        Err(_) => SubmissionRow::failed(
            submission.display,
            "the harness crashed on this submission (a grader bug)".into(),
            seconds,
        ),
    }
}

fn print_table(summary: &Summary) {
    for s in &summary.submissions {
        let status = match &s.error {
            Some(_) => "error".to_string(),
            None if s.passed => "passed".to_string(),
            None => {
                let failed: Vec<&str> = s
                    .checks
                    .iter()
                    .filter(|c| c.verdict == crate::report::Verdict::Fail)
                    .map(|c| c.diagnosis.as_ref().map_or(c.name.as_str(), |d| d.as_str()))
                    .collect();
                format!("not passed: {}", failed.join(", "))
            }
        };
        println!(
            "{:>6}/{:<6} {:<40} {status}",
            s.score, s.max_score, s.submission
        );
    }
}

/// `merge SUMMARY.json... --summary DIR`.
pub fn merge(parts: &[PathBuf], out: &Path) -> ExitCode {
    let merged = parts
        .iter()
        .map(|p| Summary::read(p))
        .collect::<anyhow::Result<Vec<_>>>()
        .and_then(Summary::merge)
        .and_then(|m| m.write(out).map(|()| m));
    match merged {
        Ok(m) => {
            println!(
                "merged {} shards ({}): {} submissions of {}, {} passed; wrote {}",
                m.shards.len(),
                m.shards.join(", "),
                m.submissions.len(),
                m.exercise,
                m.submissions.iter().filter(|s| s.passed).count(),
                out.join("summary.json").display()
            );
            ExitCode::from(PASSED)
        }
        Err(e) => harness_failure(&e, Format::Text),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_sorted_list() {
        let dirs: Vec<PathBuf> = ["e", "a", "d", "b", "c", "a"]
            .iter()
            .map(PathBuf::from)
            .collect();
        let all = shard_of(dirs.clone(), None);
        assert_eq!(all.len(), 5);
        let mut joined: Vec<PathBuf> = (1..=3)
            .flat_map(|i| shard_of(dirs.clone(), Some(Shard { index: i, count: 3 })))
            .collect();
        joined.sort();
        assert_eq!(joined, all);
        assert_eq!(
            shard_of(dirs, Some("1/3".parse().unwrap())),
            [PathBuf::from("a"), PathBuf::from("d")]
        );
        assert!("0/3".parse::<Shard>().is_err());
        assert!("4/3".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }
}
