//! The parent side of the runner protocol: run a built submission in a child process with a
//! timeout, a scrubbed environment, a private working directory and capped output.

use anyhow::Context;
use headless::protocol::{Request, Response, REQUEST_ENV, RESPONSE_FILE};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Bytes of stdout and of stderr kept from a child; the rest is counted, not stored.
const OUTPUT_CAP: usize = 64 * 1024;

/// Environment variables a child may see: what Vulkan, the loader and Mesa need, nothing else
/// (no tokens, no CI secrets).
const PASSED_ENV: [&str; 8] = [
    "PATH",
    "HOME",
    "XDG_RUNTIME_DIR",
    "LD_LIBRARY_PATH",
    "VK_DRIVER_FILES",
    "VK_ICD_FILENAMES",
    "VK_LOADER_DEBUG",
    "LP_NUM_THREADS",
];

/// What became of a child run.
#[derive(Debug)]
pub struct RunOutcome {
    /// The last response the child wrote, if any.
    pub response: Option<Response>,
    /// Why the response could not be read, when it exists but is malformed.
    pub response_error: Option<String>,
    /// The child's exit status; `None` when it was killed for running too long.
    pub status: Option<ExitStatus>,
    /// The child ran past the time limit and was killed.
    pub timed_out: bool,
    /// The first [`OUTPUT_CAP`] bytes of stdout.
    pub stdout: String,
    /// The first [`OUTPUT_CAP`] bytes of stderr.
    pub stderr: String,
    /// How long the child ran.
    pub duration: Duration,
    /// Where the child wrote its outputs.
    pub output_dir: PathBuf,
}

/// Runs `binary` on `request` inside `work_dir` (emptied first; the caller removes it after
/// reading the outputs), with `inputs` written into the output folder first, killing it after
/// `timeout`.
pub fn run(
    binary: &Path,
    request: &Request,
    inputs: &[(String, Vec<u8>)],
    work_dir: &Path,
    timeout: Duration,
) -> anyhow::Result<RunOutcome> {
    if work_dir.exists() {
        std::fs::remove_dir_all(work_dir)
            .with_context(|| format!("clearing {}", work_dir.display()))?;
    }
    std::fs::create_dir_all(&request.output_dir)
        .with_context(|| format!("creating {}", request.output_dir.display()))?;
    // Inputs the scenes read (Exercise 5's initial particles) go beside the outputs.
    for (name, bytes) in inputs {
        std::fs::write(request.output_dir.join(name), bytes)
            .with_context(|| format!("writing the input {name}"))?;
    }
    let request_path = work_dir.join("request.json");
    std::fs::write(&request_path, serde_json::to_vec_pretty(request)?)?;

    let mut command = Command::new(binary);
    command
        .current_dir(work_dir)
        .env_clear()
        .env(REQUEST_ENV, &request_path)
        // Mesa's device-select layer prints two harmless warnings without XDG_RUNTIME_DIR.
        .env("NODEVICE_SELECT", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for name in PASSED_ENV {
        if let Some(value) = std::env::var_os(name) {
            command.env(name, value);
        }
    }
    let started = Instant::now();
    let mut child = command
        .spawn()
        .with_context(|| format!("starting {}", binary.display()))?;
    let stdout = capture(child.stdout.take());
    let stderr = capture(child.stderr.take());

    let mut timed_out = false;
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break Some(status);
        }
        if started.elapsed() > timeout {
            // kill() then wait() reaps the child, so no zombie outlives the check.
            let _ = child.kill();
            let _ = child.wait();
            timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let duration = started.elapsed();
    let stdout = stdout.join().unwrap_or_default();
    let stderr = stderr.join().unwrap_or_default();

    let (response, response_error) = read_response(&request.output_dir.join(RESPONSE_FILE));
    Ok(RunOutcome {
        response,
        response_error,
        status,
        timed_out,
        stdout,
        stderr,
        duration,
        output_dir: request.output_dir.clone(),
    })
}

fn read_response(path: &Path) -> (Option<Response>, Option<String>) {
    match std::fs::read(path) {
        Err(_) => (None, None),
        Ok(bytes) => match serde_json::from_slice(&bytes) {
            Ok(response) => (Some(response), None),
            Err(e) => (None, Some(format!("{} is malformed: {e}", path.display()))),
        },
    }
}

/// Reads a pipe to its end on a thread, keeping the first [`OUTPUT_CAP`] bytes.
fn capture(pipe: Option<impl Read + Send + 'static>) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let Some(mut pipe) = pipe else {
            return String::new();
        };
        let mut kept = Vec::new();
        let mut dropped = 0usize;
        let mut buf = [0u8; 8192];
        while let Ok(n) = pipe.read(&mut buf) {
            if n == 0 {
                break;
            }
            let room = OUTPUT_CAP.saturating_sub(kept.len());
            kept.extend_from_slice(&buf[..n.min(room)]);
            dropped += n.saturating_sub(room);
        }
        let mut text = String::from_utf8_lossy(&kept).into_owned();
        if dropped > 0 {
            text.push_str(&format!("\n[output truncated: {dropped} more bytes]"));
        }
        text
    })
}

/// The last `n` non-blank lines of a process's output, for feedback.
pub fn last_lines(text: &str, n: usize) -> String {
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}
