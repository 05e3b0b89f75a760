//! shader-kata's plan of checks and the checks made from a submission's source alone, a crate
//! of its own below the grading engine (kata-engine and the harness re-export its modules under
//! their old names: `harness::plan`, `harness::interface`, ...): the plan ([`plan`]: every check
//! of an exercise once, with its points), each shader's checks ([`shader_checks`]: WGSL,
//! entry points, the length guard) and the interface between the shader and the Rust
//! ([`interface`], by reflection and syn), the solution markers the interface reads past
//! ([`markers`]), and the WGSL step's report in every format ([`shader_report`]).
//!
//! Nothing here builds, runs or compares: no cargo, no GPU, no comparators or image metric.
//! That is what the fuzz target (`fuzz/`) exercises, so it links this crate and the course
//! instead of the engine.

pub mod interface;
pub mod markers;
pub mod plan;
pub mod shader_checks;
pub mod shader_report;

// The other crates under their module names, so that `crate::course::...` and
// `crate::report::...` paths read as they do in the engine and the harness.
use kata_course::{course, submission};
use kata_diagnostic as diagnostic;
use kata_report::{check_id, render, report};
use kata_wgsl as wgsl;
