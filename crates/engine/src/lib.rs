//! shader-kata's grading engine, a crate of its own (the harness, the CLI, re-exports its
//! modules under their old names: `harness::grade`, `harness::engine`, ...): what a check does
//! from a submission's folder to its report: the stages and how they stop ([`engine`],
//! [`gates`], [`run`], [`grade`]), the references and their manifest ([`reference`],
//! [`integrity`]), hidden variants ([`hidden`]), the particle check ([`simulation`]), wgpu
//! errors in course language ([`gpu_errors`]) and fixtures ([`fixture`]). The plan itself and
//! the source-only checks (shader and interface checks, solution markers, the WGSL step's
//! report) are kata-plan's, the staged cargo build, the runner and its containment
//! kata-sandbox's (both re-exported below). ARCHITECTURE.md, "The flow of a check", walks
//! through it.

pub mod engine;
pub mod fixture;
pub mod gates;
pub mod gpu_errors;
pub mod grade;
pub mod hidden;
pub mod images;
pub mod integrity;
pub mod reference;
pub mod run;
pub mod simulation;

/// The wgpu version every exercise builds against (the course's API). Recorded in the
/// reference manifest.
pub const WGPU_VERSION: &str = "24.0.5";

// The staged cargo build, the runner and its containment: a crate of their own
// (crates/sandbox), re-exported here so `crate::sandbox::...` and `kata_engine::runner::...`
// paths are what they were.
pub use kata_sandbox::{cargo_build, contain, runner, sandbox};

// The plan and the checks made from the source alone (WGSL, entry points, interface), with the
// WGSL step's report: a crate of their own (crates/plan), which the fuzz target links without
// this one; re-exported so `crate::plan::...` and `kata_engine::interface::...` are what they were.
pub use kata_plan::{interface, markers, plan, shader_checks, shader_report};

// The other crates under their module names, so that `crate::course::...` and
// `crate::report::...` paths read as they do in the harness.
use kata_compare as compare;
use kata_course::{course, submission, workspace};
use kata_diagnostic as diagnostic;
use kata_metric as metric;
use kata_particles as particles;
use kata_report::{check_id, report};
