//! The CLI's subcommands, one module each. Each returns the process exit code it wants:
//! 0 passed, 1 not passed, 2 the harness itself failed.

pub mod batch;
pub mod bless;
pub mod check;
pub mod compare;
pub mod list;

use std::process::ExitCode;

/// Everything passed.
pub const PASSED: u8 = 0;
/// The submission did not pass (its fault).
pub const NOT_PASSED: u8 = 1;
/// The harness could not grade (its fault, or the machine's).
pub const HARNESS_FAILED: u8 = 2;

/// Prints a harness failure in the requested format and returns exit code 2.
pub fn harness_failure(error: &anyhow::Error, json: bool) -> ExitCode {
    let message = format!("{error:#}");
    if json {
        let value = serde_json::json!({ "schema_version": crate::report::REPORT_SCHEMA_VERSION, "error": message });
        println!("{}", serde_json::to_string_pretty(&value).expect("json"));
    }
    eprintln!("error: {message}");
    ExitCode::from(HARNESS_FAILED)
}
