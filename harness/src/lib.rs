//! shader-kata's grader as a library: the binary in `main.rs` is a thin CLI over these modules.
//!
//! The flow of a check lives in [`grade`]; ARCHITECTURE.md at the workspace root walks through
//! it and names the module for each step.

pub mod cargo_build;
pub mod commands;
pub mod contain;
pub mod diff;
pub mod engine;
pub mod fixture;
pub mod gpu_errors;
pub mod grade;
pub mod hidden;
pub mod images;
pub mod integrity;
pub mod interface;
pub mod kata_state;
pub mod markers;
/// The image metric lives in its own crate (crates/metric); this keeps `crate::metric::...`.
pub use kata_metric as metric;
pub mod page;
pub mod plan;
pub mod progress;
pub mod reference;
pub mod runner;
pub mod sandbox;
pub mod shader_report;
pub mod simulation;

// Crates of their own (crates/), re-exported under their old module names so that
// `crate::wgsl::...`, `crate::report::...` and `harness::diagnostic::...` paths keep working.
pub use kata_compare as compare;
pub use kata_course::{course, submission, workspace};
pub use kata_diagnostic as diagnostic;
pub use kata_particles as particles;
pub use kata_report::{check_id, render, report, summary};
pub use kata_wgsl as wgsl;

/// The wgpu version every exercise builds against (the course's API). Recorded in the
/// reference manifest.
pub const WGPU_VERSION: &str = "24.0.5";
