//! The grade report: the one model every output format (text, JSON) renders.

use crate::check_id::CheckId;
pub use kata_diagnosis::Diagnosis;
use kata_diagnostic::Diagnostic;
use kata_protocol::AdapterReport;
use serde::{Deserialize, Serialize};

/// How a check whose cause an earlier one explains says so (the text report then leaves out its
/// image paths: the first check's show the mistake).
pub const SAME_MISTAKE: &str = "The same mistake as scene";

/// Bumped when the JSON shape changes incompatibly; documented in ARCHITECTURE.md.
pub const REPORT_SCHEMA_VERSION: u32 = 1;

/// What became of one check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The check ran and the submission met it.
    Pass,
    /// The check ran and the submission did not meet it.
    Fail,
    /// The check could not run because an earlier one failed (the message says which).
    Skipped,
}

/// An image the grader wrote for the student to look at.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Artifact {
    /// `actual`, `expected` or `difference`.
    pub kind: String,
    /// Path relative to the workspace root when inside it, else absolute.
    pub path: String,
}

/// One graded check: a gate (files, WGSL, build) worth no points, or a scene worth points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckResult {
    /// Stable identifier, e.g. `files`, `wgsl:shader.wgsl`, `scene:NAME` (see [`CheckId`]);
    /// JSON holds its text form.
    pub name: CheckId,
    /// What the check is about, in a few words.
    pub title: String,
    /// `verdict == Pass`, for readers that want a bool.
    pub passed: bool,
    /// Pass, fail or skipped.
    pub verdict: Verdict,
    /// Points earned.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
    /// One paragraph of feedback: what was measured and, on failure, what is wrong.
    pub message: String,
    /// A machine-readable name for the mistake found, e.g. `channels_swapped`, when one was.
    pub diagnosis: Option<Diagnosis>,
    /// What to try next.
    pub hints: Vec<String>,
    /// Findings in the student's files, with locations.
    pub diagnostics: Vec<Diagnostic>,
    /// Measured values, e.g. `ssim` and `ssim_threshold`.
    pub metrics: Vec<Metric>,
    /// Images written for this check.
    pub artifacts: Vec<Artifact>,
    /// A hidden-variant check (`--hidden-seed`): the student never saw its scene. Formats that
    /// know visibility show it only after the deadline.
    #[serde(default)]
    pub hidden: bool,
    /// A bonus check: its points add to the score but not to `max_score`, and failing it does
    /// not fail the exercise.
    #[serde(default)]
    pub bonus: bool,
}

/// A named measurement attached to a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    /// e.g. `ssim`, `ssim_threshold`, `ssim_red`.
    pub name: String,
    /// The value.
    pub value: f64,
}

impl CheckResult {
    /// A check worth `max_score` points, not yet decided (a failure with no message).
    pub fn new(name: impl Into<CheckId>, title: impl Into<String>, max_score: f64) -> Self {
        CheckResult {
            name: name.into(),
            title: title.into(),
            passed: false,
            verdict: Verdict::Fail,
            score: 0.0,
            max_score,
            message: String::new(),
            diagnosis: None,
            hints: Vec::new(),
            diagnostics: Vec::new(),
            metrics: Vec::new(),
            artifacts: Vec::new(),
            hidden: false,
            bonus: false,
        }
    }

    /// Marks the check passed with full points.
    pub fn pass(mut self, message: impl Into<String>) -> Self {
        self.verdict = Verdict::Pass;
        self.passed = true;
        self.score = self.max_score;
        self.message = message.into();
        self
    }

    /// Marks the check failed with no points.
    pub fn fail(mut self, message: impl Into<String>) -> Self {
        self.verdict = Verdict::Fail;
        self.passed = false;
        self.score = 0.0;
        self.message = message.into();
        self
    }

    /// Marks the check as not run because of `reason`.
    pub fn skip(mut self, reason: impl Into<String>) -> Self {
        self.verdict = Verdict::Skipped;
        self.passed = false;
        self.score = 0.0;
        self.message = reason.into();
        self
    }

    /// Names the mistake found. A code the registry does not list for this check's kind is a
    /// bug in the grader (a debug build panics; the fixtures and unit tests run debug builds).
    pub fn diagnose(mut self, code: Diagnosis) -> Self {
        self.set_diagnosis(code);
        self
    }

    /// [`CheckResult::diagnose`] for a check held by reference.
    pub fn set_diagnosis(&mut self, code: Diagnosis) {
        debug_assert!(
            code.may_come_from(self.name.kind()),
            "check {} cannot carry diagnosis `{code}`: the registry (crates/diagnosis) lists it for {:?}",
            self.name,
            code.kinds()
        );
        self.diagnosis = Some(code);
    }

    /// Adds a hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hints.push(hint.into());
        self
    }

    /// Adds a metric.
    pub fn metric(mut self, name: &str, value: f64) -> Self {
        self.metrics.push(Metric {
            name: name.to_string(),
            value,
        });
        self
    }
}

/// Time spent in each phase, in milliseconds (redacted in snapshots: it varies run to run).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Building the submission's Rust with cargo.
    pub build_ms: u64,
    /// Running the submission's process (all scenes).
    pub run_ms: u64,
    /// The whole check, start to report.
    pub total_ms: u64,
}

/// The grade of one submission of one exercise.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GradeReport {
    /// [`REPORT_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Exercise id, e.g. `ex2`.
    pub exercise: String,
    /// Exercise title.
    pub title: String,
    /// The folder graded, as given (relative to the workspace when inside it).
    pub submission: String,
    /// Every check passed.
    pub passed: bool,
    /// Points earned, the sum over checks.
    pub score: f64,
    /// Points available.
    pub max_score: f64,
    /// The adapter the scenes were rendered on; `None` when nothing ran.
    pub adapter: Option<AdapterReport>,
    /// The checks, in the order they ran.
    pub checks: Vec<CheckResult>,
    /// Phase timings.
    pub timings: Timings,
    /// The sandbox the submission's build and run were confined by (`sandbox.rs`); absent in
    /// reports from before it, and in reports of nothing that ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sandbox: Option<SandboxInfo>,
    /// The course workspace graded against, and how the harness found it; `None` in reports
    /// made before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workspace: Option<WorkspaceReport>,
}

/// Which course workspace a report was graded against (its exercises, references and course).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorkspaceReport {
    /// The workspace's root folder.
    pub root: String,
    /// `environment` (KATA_WORKSPACE), `current-directory`, or `compiled-in`.
    pub found_by: FoundBy,
}

/// How the harness found its workspace (the harness's `Workspace::locate`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FoundBy {
    /// `KATA_WORKSPACE` named it.
    Environment,
    /// The current directory is in it (found upward, as cargo finds its workspace).
    CurrentDirectory,
    /// Neither: the folder this harness was compiled in. A `target/` restored from another
    /// checkout (a CI cache, a copied folder) would then grade that checkout, so the report says
    /// so.
    CompiledIn,
}

impl FoundBy {
    /// In words, for the text report.
    pub fn words(self) -> &'static str {
        match self {
            FoundBy::Environment => "from KATA_WORKSPACE",
            FoundBy::CurrentDirectory => "from the current directory",
            FoundBy::CompiledIn => {
                "where this harness was compiled (run it from inside the course, or set KATA_WORKSPACE)"
            }
        }
    }
}

/// What a Landlock restriction achieved.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SandboxInfo {
    /// `landlock`, or `none` when the kernel has no Landlock.
    pub kind: String,
    /// The Landlock ABI in force.
    #[serde(default)]
    pub abi: Option<u32>,
    /// What is restricted: `files`, `network` (TCP), `signals` (and abstract unix sockets).
    #[serde(default)]
    pub restricts: Vec<String>,
}

impl SandboxInfo {
    /// Files are restricted: the part that keeps solutions, references and other submissions
    /// out of reach.
    pub fn enforced(&self) -> bool {
        self.restricts.iter().any(|r| r == "files")
    }

    /// One line for reports: `Landlock ABI 7 (files, network, signals)`.
    pub fn line(&self) -> String {
        match self.abi {
            Some(abi) if self.enforced() => {
                format!("Landlock ABI {abi} ({})", self.restricts.join(", "))
            }
            _ => "none (this kernel has no Landlock: the submission ran with the grader's rights)"
                .to_string(),
        }
    }

    /// No restriction: the kernel has no Landlock.
    pub fn none() -> SandboxInfo {
        SandboxInfo {
            kind: "none".into(),
            abi: None,
            restricts: Vec::new(),
        }
    }
}

impl GradeReport {
    /// Builds the report from its checks, deriving `passed`, `score` and `max_score` (bonus
    /// checks add to the score only, and never fail the exercise).
    pub fn new(
        exercise: &str,
        title: &str,
        submission: String,
        adapter: Option<AdapterReport>,
        checks: Vec<CheckResult>,
        timings: Timings,
    ) -> Self {
        let score = checks.iter().map(|c| c.score).sum();
        let max_score = checks
            .iter()
            .filter(|c| !c.bonus)
            .map(|c| c.max_score)
            .sum();
        GradeReport {
            schema_version: REPORT_SCHEMA_VERSION,
            exercise: exercise.to_string(),
            title: title.to_string(),
            submission,
            passed: checks.iter().all(|c| c.passed || c.bonus),
            score,
            max_score,
            adapter,
            checks,
            timings,
            workspace: None,
            sandbox: None,
        }
    }

    /// Records the workspace graded against: its root folder and how it was found.
    pub fn in_workspace(mut self, root: &std::path::Path, found_by: FoundBy) -> Self {
        self.workspace = Some(WorkspaceReport {
            root: root.display().to_string(),
            found_by,
        });
        self
    }

    /// The first check that did not pass, for one-line summaries.
    pub fn first_failure(&self) -> Option<&CheckResult> {
        self.checks.iter().find(|c| !c.passed)
    }
}
