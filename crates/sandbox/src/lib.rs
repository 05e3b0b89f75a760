//! shader-kata's containment of untrusted submissions, a crate of its own below the grading
//! engine (kata-engine and the harness re-export its modules under their old names:
//! `harness::sandbox`, `harness::runner`, ...): the staged cargo build ([`cargo_build`]), what a
//! child may touch and how that is enforced ([`sandbox`], [`rules`]), the resource limits and
//! the `harness __contain` launcher ([`contain`]), and the runner that starts a submission's
//! program and reads its response ([`runner`]). ARCHITECTURE.md, "Untrusted submissions",
//! describes the threat and the measurements.
//!
//! The modules are layered, lowest first: [`paths`] and [`tail`] (shared helpers), [`rules`],
//! [`contain`], [`sandbox`], then [`runner`] and [`cargo_build`]; none imports one above it
//! (the workspace's module-cycle test checks that).

pub mod cargo_build;
pub mod contain;
pub mod paths;
pub mod rules;
pub mod runner;
pub mod sandbox;
pub mod tail;

// The other crates under their module names, so that `crate::workspace::...` paths read as
// they do in the engine and the harness.
use kata_course::{submission, workspace};
use kata_diagnostic as diagnostic;
