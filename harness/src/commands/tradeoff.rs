//! `harness tradeoff`: the trade-off report of crates/bench (`kata_bench::tradeoff`), with the
//! CLI's exit codes.

pub use kata_bench::tradeoff::TradeoffOptions;
use std::process::ExitCode;

/// Measures everything and writes the report; exit 2 if it could not.
pub fn run(options: &TradeoffOptions) -> ExitCode {
    match kata_bench::tradeoff::run(options) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => super::harness_failure(&e, crate::render::Format::Text),
    }
}
