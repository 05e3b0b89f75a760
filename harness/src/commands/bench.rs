//! `harness bench`: the figures of crates/bench (`kata-bench`), with the CLI's exit codes.

pub use kata_bench::{BenchFormat, BenchOptions};
use std::process::ExitCode;

/// Runs every measurement and prints the figures; exit 2 if a measurement could not run (the
/// figures measured so far are still printed).
pub fn run(options: &BenchOptions) -> ExitCode {
    match kata_bench::run(options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => super::harness_failure(&e, crate::render::Format::Text),
    }
}
