//! Resource limits for a submission's process, set without unsafe code: the runner starts the
//! harness's own binary as `harness __contain --memory BYTES --file-size BYTES -- EXE`, which
//! lowers its limits with `setrlimit` and then replaces itself with `EXE` (`exec`), so the
//! submission starts under them and can never raise them (the hard limits are lowered too).
//!
//! Which limit, measured on lavapipe with the ex5 solution (when its `large` scene had
//! 1,000,003 particles, ten times today's; ARCHITECTURE.md, "Containment"): under `RLIMIT_DATA`
//! (heap and private writable mappings) it passes at 256 MiB and fails at 192 MiB; under
//! `RLIMIT_AS` (all address space, reservations included) it needs 1 GiB and fails at 512 MiB,
//! often as a bare SIGSEGV inside llvmpipe that nothing on the heap explains. `RLIMIT_DATA`
//! counts what an unbounded allocation grows and can be checked against `VmData`, so it is the
//! one used.

use crate::rules::Rules;
use std::ffi::OsString;
use std::path::Path;
use std::process::{Command, ExitCode, ExitStatus};

/// The hidden subcommand: not in `--help`, recognised before the command line is parsed.
pub const CONTAIN_ARG: &str = "__contain";

/// What a child may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// `RLIMIT_DATA`: heap and private writable memory, in bytes.
    pub memory: u64,
    /// `RLIMIT_FSIZE`: the largest file the child may write, in bytes; past it the kernel
    /// stops the child with `SIGXFSZ`.
    pub file_size: u64,
}

/// Eight times what the ex5 solution needs (above), so every solution passes with room to
/// spare, and a submission that allocates without bound stops at 2 GiB per process (a batch
/// runs one per core), long before a machine swaps.
pub const DEFAULT_MEMORY: u64 = 2 << 30;
/// Set when the largest output the course asked for was ex5's checkpoint of 1,000,003 particles
/// (16 MB); its `large` scene now has 100,003 (1.6 MB).
pub const DEFAULT_FILE_SIZE: u64 = 256 << 20;

impl Default for Limits {
    fn default() -> Self {
        Limits {
            memory: DEFAULT_MEMORY,
            file_size: DEFAULT_FILE_SIZE,
        }
    }
}

/// A command that runs `binary` under `limits`, through the harness binary `launcher`.
pub fn command(launcher: &Path, binary: &Path, limits: Limits) -> Command {
    let mut command = Command::new(launcher);
    command
        .arg(CONTAIN_ARG)
        .arg("--memory")
        .arg(limits.memory.to_string())
        .arg("--file-size")
        .arg(limits.file_size.to_string())
        .arg("--")
        .arg(binary);
    command
}

/// The launcher: the running harness binary. Everything that runs submissions runs inside it
/// (`check`, `grade`, `bless`, `bench`).
pub fn launcher() -> std::io::Result<std::path::PathBuf> {
    let exe = std::env::current_exe()?;
    if exe.exists() {
        return Ok(exe);
    }
    // The running binary was replaced on disk (a rebuild while grading): Linux then names it
    // "… (deleted)". The path it was started by still holds a harness.
    match std::env::args_os().next().map(std::path::PathBuf::from) {
        Some(started_as) if started_as.is_absolute() && started_as.exists() => Ok(started_as),
        _ => Ok(exe),
    }
}

/// Handles `harness __contain ...` when that is the command line; `None` otherwise. Called
/// first thing in `main`. Returns only when the limits or the exec failed: exit code 125 (the
/// convention of `env`/`timeout` for "the wrapper failed"), which the runner reports as the
/// harness's fault.
pub fn launch_from_args() -> Option<ExitCode> {
    let args: Vec<OsString> = std::env::args_os().skip(1).collect();
    if args.first().map(|a| a.as_os_str()) != Some(CONTAIN_ARG.as_ref()) {
        return None;
    }
    Some(match parse(&args[1..]) {
        Ok((limits, sandbox, program, rest)) => {
            let error = apply_and_exec(limits, sandbox.as_ref(), &program, &rest);
            eprintln!("harness {CONTAIN_ARG}: {error}");
            ExitCode::from(LAUNCH_FAILED)
        }
        Err(message) => {
            eprintln!("harness {CONTAIN_ARG}: {message}");
            ExitCode::from(LAUNCH_FAILED)
        }
    })
}

/// The launcher's own failure (bad limits, no such program), never the submission's.
pub const LAUNCH_FAILED: u8 = 125;

type Parsed = (Limits, Option<Rules>, OsString, Vec<OsString>);

fn parse(args: &[OsString]) -> Result<Parsed, String> {
    let mut limits = Limits::default();
    let mut sandbox = None;
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].to_string_lossy();
        if flag == "--" {
            let program = args
                .get(i + 1)
                .ok_or("no program after `--`")?
                .to_os_string();
            return Ok((limits, sandbox, program, args[i + 2..].to_vec()));
        }
        // The sandbox's rules (sandbox.rs): `--sandbox-read PATH` and the like.
        if let Some(value) = args.get(i + 1) {
            if Rules::take_flag(&mut sandbox, &flag, value) {
                i += 2;
                continue;
            }
        }
        let value = args
            .get(i + 1)
            .and_then(|v| v.to_str())
            .and_then(|v| v.parse::<u64>().ok())
            .ok_or_else(|| format!("{flag} needs a number of bytes"))?;
        match flag.as_ref() {
            "--memory" => limits.memory = value,
            "--file-size" => limits.file_size = value,
            other => return Err(format!("unknown option {other}")),
        }
        i += 2;
    }
    Err("usage: harness __contain [--memory BYTES] [--file-size BYTES] -- PROGRAM [ARGS]".into())
}

fn apply_and_exec(
    limits: Limits,
    sandbox: Option<&Rules>,
    program: &OsString,
    args: &[OsString],
) -> std::io::Error {
    use rustix::process::{setrlimit, Resource, Rlimit};
    let set = |resource, bytes| {
        setrlimit(
            resource,
            Rlimit {
                current: Some(bytes),
                maximum: Some(bytes),
            },
        )
    };
    let applied = set(Resource::Data, limits.memory)
        .and_then(|()| set(Resource::Fsize, limits.file_size))
        // A crashing submission must not leave core files in its working directory.
        .and_then(|()| set(Resource::Core, 0));
    if let Err(e) = applied {
        return std::io::Error::other(format!("setting the limits: {e}"));
    }
    // The Landlock sandbox, last before the exec (sandbox.rs).
    if let Some(Err(e)) = sandbox.map(crate::rules::apply) {
        return std::io::Error::other(format!("setting up the sandbox: {e}"));
    }
    use std::os::unix::process::CommandExt;
    // `exec` keeps the environment, working directory, pipes and process group the runner
    // gave this process, and returns only on failure.
    Command::new(program).args(args).exec()
}

/// The heap a process uses now (`VmData` in `/proc/PID/status`: what `RLIMIT_DATA` counts).
pub fn data_bytes(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmData:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A process seen this close to its memory limit has run into it: a failed allocation is
/// rarely reported as such (llvmpipe crashes with SIGSEGV, wgpu marks the buffer invalid), and
/// the runner samples the heap only every few milliseconds.
fn near(peak: u64, limit: u64) -> bool {
    peak.saturating_add((limit / 8).max(16 << 20)) >= limit
}

/// Which limit a child ran into, judged from how it ended, what it printed and the most heap
/// it was seen using, for the report. `None` when no limit explains it.
pub fn limit_hit(
    status: Option<ExitStatus>,
    stderr: &str,
    peak_memory: u64,
    limits: Limits,
) -> Option<String> {
    use std::os::unix::process::ExitStatusExt;
    let signal = status.and_then(|s| s.signal());
    if signal == Some(rustix::process::Signal::XFSZ.as_raw()) {
        return Some(format!(
            "the file-size limit: it wrote a file larger than {}",
            mib(limits.file_size)
        ));
    }
    // Rust's allocation-failure handler prints this line and aborts; lavapipe and wgpu report
    // a failed host allocation as out of memory.
    let lower = stderr.to_lowercase();
    let out_of_memory = (lower.contains("memory allocation of") && lower.contains("failed"))
        || near(peak_memory, limits.memory)
        || lower.contains("out of memory")
        || lower.contains("not enough memory")
        || lower.contains("outofmemory")
        || lower.contains("cannot allocate memory");
    if out_of_memory {
        return Some(format!(
            "the memory limit: it tried to use more than {}",
            mib(limits.memory)
        ));
    }
    None
}

fn mib(bytes: u64) -> String {
    format!("{} MiB", bytes >> 20)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn os(args: &[&str]) -> Vec<OsString> {
        args.iter().map(OsString::from).collect()
    }

    #[test]
    fn parses_limits_and_the_program() {
        let (limits, _, program, rest) = parse(&os(&[
            "--memory",
            "1024",
            "--file-size",
            "2048",
            "--",
            "/bin/echo",
            "a",
        ]))
        .unwrap();
        assert_eq!(
            limits,
            Limits {
                memory: 1024,
                file_size: 2048
            }
        );
        assert_eq!(program, "/bin/echo");
        assert_eq!(rest, os(&["a"]));
    }

    #[test]
    fn refuses_a_bad_command_line() {
        assert!(parse(&os(&["--memory", "lots", "--", "x"])).is_err());
        assert!(parse(&os(&["--memory", "1"])).is_err());
        assert!(parse(&os(&["--"])).is_err());
        assert!(parse(&os(&["--stack", "1", "--", "x"])).is_err());
    }

    #[test]
    fn names_the_limit_from_the_allocation_failure_message() {
        let limits = Limits::default();
        let hit = limit_hit(
            None,
            "memory allocation of 8589934592 bytes failed\n",
            0,
            limits,
        );
        assert_eq!(
            hit.as_deref(),
            Some("the memory limit: it tried to use more than 2048 MiB")
        );
        assert_eq!(limit_hit(None, "thread 'main' panicked", 0, limits), None);
    }

    #[test]
    fn names_the_limit_from_the_heap_seen_near_it() {
        let limits = Limits::default();
        assert!(limit_hit(None, "", limits.memory - (1 << 20), limits).is_some());
        assert!(limit_hit(None, "", limits.memory / 2, limits).is_none());
    }

    #[test]
    fn reads_this_process_heap() {
        let bytes = data_bytes(std::process::id()).expect("VmData of this process");
        assert!(bytes > 0);
    }
}
