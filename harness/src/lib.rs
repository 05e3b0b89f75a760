//! shader-kata's grader as a library: the binary in `main.rs` is a thin CLI over these modules.
//!
//! The flow of a check lives in [`grade`] (crates/engine); ARCHITECTURE.md at the workspace
//! root walks through it and names the module for each step. This crate holds the commands,
//! the student's page, the diff reports, progress and the kata state.

pub mod commands;
pub mod diff;
pub mod kata_state;
pub mod page;
pub mod progress;

// Crates of their own (crates/), re-exported under their old module names so that
// `crate::grade::...`, `crate::report::...` and `harness::course::...` paths keep working.
pub use kata_compare as compare;
pub use kata_course::{course, submission, workspace};
pub use kata_diagnostic as diagnostic;
pub use kata_engine::{
    cargo_build, contain, engine, fixture, gpu_errors, grade, hidden, images, integrity, interface,
    markers, plan, reference, runner, sandbox, shader_report, simulation, WGPU_VERSION,
};
/// The image metric (crates/metric); this keeps `crate::metric::...`.
pub use kata_metric as metric;
pub use kata_particles as particles;
pub use kata_report::{check_id, render, report, summary};
pub use kata_wgsl as wgsl;
