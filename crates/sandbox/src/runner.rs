//! The parent side of the runner protocol: run a built submission in a child process with a
//! timeout, resource limits ([`crate::contain`]), a scrubbed environment, a private working
//! directory and capped output, in its own process group so that nothing it starts outlives it.

use crate::contain::{self, Limits};
use anyhow::Context;
use kata_protocol::{Request, Response, SceneOutcome, REQUEST_ENV, RESPONSE_FILE};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Bytes of stdout and of stderr kept from a child; the rest is counted, not stored.
// The tail of a child's output (`tail.rs`, shared with the build and the sandbox); re-exported
// so `runner::last_lines` is what it was.
pub use crate::tail::last_lines;

const OUTPUT_CAP: usize = 64 * 1024;

/// How long the parent waits for a child's pipes to close once the child is gone. A process
/// that left the group (`setsid`) could hold them open for ever; the parent then keeps what it
/// has read.
const PIPE_GRACE: Duration = Duration::from_secs(2);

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
    /// The resource limit the child ran into, in words ("the memory limit: ..."), if any.
    pub limit_hit: Option<String>,
    /// The most heap (`VmData`, what `RLIMIT_DATA` limits) the child was seen using, in bytes.
    pub peak_memory: u64,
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
/// `timeout`, under `limits`.
pub fn run(
    binary: &Path,
    request: &Request,
    inputs: &[(String, Vec<u8>)],
    work_dir: &Path,
    timeout: Duration,
    limits: Limits,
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

    let launcher = contain::launcher().context("finding the harness binary to start the child")?;
    // The Landlock sandbox: its own binary, the system, its run folder (sandbox.rs).
    crate::sandbox::ensure()?;
    let rules = crate::sandbox::run_rules(binary, work_dir);
    let mut command = crate::sandbox::command(&launcher, binary.as_os_str(), limits, &rules);
    use std::os::unix::process::CommandExt;
    command
        // Its own process group: a timeout kills everything the submission started.
        .process_group(0)
        .current_dir(work_dir)
        .env_clear()
        .env(REQUEST_ENV, &request_path)
        // Mesa's device-select layer prints two harmless warnings without XDG_RUNTIME_DIR.
        .env("NODEVICE_SELECT", "1")
        // Mesa's shader cache in the run folder: the sandbox keeps the child out of
        // ~/.cache, and without a cache lavapipe compiles every scene's pipelines with LLVM
        // again (ex5: ten scenes of the same two shaders and the framework's copy). Per run,
        // never shared, so no submission can leave code for another to run.
        .env("MESA_SHADER_CACHE_DIR", work_dir.join("shader-cache"))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    for name in PASSED_ENV {
        if let Some(value) = std::env::var_os(name) {
            command.env(name, value);
        }
    }
    let started = Instant::now();
    // A spawn can fail for a moment when another grader on the same workspace is replacing a
    // file it needs (seen once in CI as "No such file"): try again briefly before giving up.
    let mut tries = 0;
    let mut child = loop {
        match command.spawn() {
            Ok(child) => break child,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && tries < 3 => {
                tries += 1;
                std::thread::sleep(Duration::from_millis(200 * tries));
            }
            Err(e) => {
                return Err(e).with_context(|| {
                    format!(
                        "starting {} (through {} in {})",
                        binary.display(),
                        launcher.display(),
                        work_dir.display()
                    )
                })
            }
        }
    };
    let stdout = capture(child.stdout.take());
    let stderr = capture(child.stderr.take());

    let group = rustix::process::Pid::from_child(&child);
    let kill_group = || {
        let _ = rustix::process::kill_process_group(group, rustix::process::Signal::KILL);
    };
    let mut timed_out = false;
    let mut peak_memory = 0u64;
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break Some(status);
        }
        peak_memory = peak_memory.max(contain::data_bytes(child.id()).unwrap_or(0));
        if started.elapsed() > timeout {
            // kill() then wait() reaps the child, so no zombie outlives the check.
            kill_group();
            let _ = child.kill();
            let _ = child.wait();
            timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let duration = started.elapsed();
    // Whatever the child started and left running (a background process holding the pipes)
    // goes with it. The group keeps its id while any member lives, so this cannot reach
    // another process group (Linux hands out ids in sequence: the reaped child's id is not
    // reused this soon).
    kill_group();
    let stdout = stdout.finish();
    let stderr = stderr.finish();
    if status.is_some_and(|s| s.code() == Some(i32::from(contain::LAUNCH_FAILED))) {
        if let Some(line) = stderr.lines().find(|l| l.contains(contain::CONTAIN_ARG)) {
            anyhow::bail!("could not start the submission's program: {line}");
        }
    }
    let (response, response_error) = read_response(&request.output_dir.join(RESPONSE_FILE));
    let limit_hit = if timed_out {
        None
    } else {
        // An allocation that failed inside wgpu is reported as a GPU error, not on stderr.
        let mut said = stderr.clone();
        for scene in response.iter().flat_map(|r| &r.scenes) {
            let (SceneOutcome::Rendered { gpu_errors, .. }
            | SceneOutcome::Panicked { gpu_errors, .. }) = &scene.outcome;
            said.extend(gpu_errors.iter().map(|e| format!("\n{e}")));
        }
        contain::limit_hit(status, &said, peak_memory, limits)
    };

    Ok(RunOutcome {
        response,
        response_error,
        status,
        timed_out,
        limit_hit,
        peak_memory,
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

/// One of the child's pipes, read to its end on a thread.
struct Capture {
    /// The first [`OUTPUT_CAP`] bytes, the count of bytes dropped, and whether the pipe closed.
    state: Arc<Mutex<(Vec<u8>, usize, bool)>>,
}

impl Capture {
    /// What was read: waits up to [`PIPE_GRACE`] for the pipe to close, then takes what is
    /// there (the reading thread ends when the pipe closes, or with the process).
    fn finish(self) -> String {
        let deadline = Instant::now() + PIPE_GRACE;
        loop {
            let closed = self.state.lock().map(|s| s.2).unwrap_or(true);
            if closed || Instant::now() > deadline {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let Ok(state) = self.state.lock() else {
            return String::new();
        };
        let (kept, dropped) = (&state.0, state.1);
        let mut text = String::from_utf8_lossy(kept).into_owned();
        if dropped > 0 {
            text.push_str(&format!(
                "\n[output truncated at the {} KiB cap: {dropped} more bytes]",
                OUTPUT_CAP / 1024
            ));
        }
        text
    }
}

/// Reads a pipe to its end on a thread, keeping the first [`OUTPUT_CAP`] bytes.
fn capture(pipe: Option<impl Read + Send + 'static>) -> Capture {
    let state = Arc::new(Mutex::new((Vec::new(), 0usize, pipe.is_none())));
    let shared = Arc::clone(&state);
    if let Some(mut pipe) = pipe {
        std::thread::spawn(move || {
            let mut buf = [0u8; 8192];
            loop {
                let n = match pipe.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => n,
                };
                let Ok(mut s) = shared.lock() else { break };
                let room = OUTPUT_CAP.saturating_sub(s.0.len());
                s.0.extend_from_slice(&buf[..n.min(room)]);
                s.1 += n.saturating_sub(room);
            }
            if let Ok(mut s) = shared.lock() {
                s.2 = true;
            }
        });
    }
    Capture { state }
}
