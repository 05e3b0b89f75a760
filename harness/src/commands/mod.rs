//! The CLI's subcommands, one module each. Each returns the process exit code it wants:
//! 0 passed, 1 not passed, 2 the harness itself failed.

pub mod batch;
pub mod bench;
pub mod bless;
pub mod check;
pub mod compare;
pub mod dev;
pub mod diff;
pub mod finding;
pub mod hint;
pub mod list;
pub mod margin;
pub mod publish;
pub mod serve;
pub mod tradeoff;
pub mod watch;

use crate::render::Format;
use std::process::ExitCode;

/// Everything passed.
pub const PASSED: u8 = 0;
/// The submission did not pass (its fault).
pub const NOT_PASSED: u8 = 1;
/// The harness could not grade (its fault, or the machine's).
pub const HARNESS_FAILED: u8 = 2;

/// Prints a harness failure (on stderr, and on stdout as the format's own error document) and
/// returns exit code 2.
pub fn harness_failure(error: &anyhow::Error, format: Format) -> ExitCode {
    let message = format!("{error:#}");
    if let Some(document) = crate::render::harness_failure(format, &message) {
        print!("{document}");
    }
    eprintln!("error: {message}");
    ExitCode::from(HARNESS_FAILED)
}
