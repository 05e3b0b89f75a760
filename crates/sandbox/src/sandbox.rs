//! The sandbox: what a submission's build and run may touch, enforced by Linux Landlock.
//!
//! A submission is a stranger's code, and the grader runs it twice: rustc compiles it (and
//! `include_str!`/`include_bytes!` read any file rustc can), then its program renders the
//! scenes. Without a sandbox both run with the grader's rights, so a submission could embed the
//! course's solution, read a reference or a hidden variant's render, or write into another
//! student's folder during a batch. Here every such process starts through `harness __contain`
//! ([`crate::contain`]), which, after its resource limits, restricts itself with a Landlock
//! ruleset built from [`Rules`] and only then `exec`s the program: the rules hold from the
//! program's first instruction, for everything it starts, and cannot be lifted.
//!
//! - **Build** ([`build_rules`]): cargo and rustc may read and execute the system and the
//!   toolchain (`RUSTUP_HOME`, `CARGO_HOME`), read the framework (`headless/`,
//!   `crates/protocol/`, `shaders/`, the workspace `Cargo.toml` and `Cargo.lock`), and write
//!   only their own stage (sources and a private target directory). Not readable:
//!   `solutions/`, `reference/`, `harness/`, the grader's other crates, `tests/`,
//!   the workspace's `target/` (other builds, the executable cache, run folders), other stages.
//!   A private target directory is what makes that possible: a Landlock rule on a folder grants
//!   everything beneath it, and the shared `target/debug` holds every other build. The
//!   framework's compiled dependencies are kept once in `target/kata/framework/` (seeded by
//!   hard links from the workspace's own build, so wgpu is not compiled again) and hard-linked
//!   into each stage's target ([`prepare_target`]).
//! - **Run** ([`run_rules`]): the program may read the system (libraries, `/etc`, `/proc`,
//!   `/sys`, the Vulkan loader's and drivers' files, `VK_DRIVER_FILES`/`VK_ICD_FILENAMES`),
//!   execute its own binary, use device files, and read and write only its run folder, where
//!   the runner puts copies of its shaders ([`shader_copies`]).
//! - **Network and signals**: no TCP bind or connect (Landlock ABI 4+); no signals to, and no
//!   abstract unix sockets of, processes outside the sandbox (ABI 6+). Best effort: a kernel
//!   with an older ABI enforces what it has, and the report says what that was ([`in_force`]).
//!
//! A denied access surfaces as "Permission denied"; [`explain_compile_error`] and
//! [`explain_panic`] turn it into the course's words.

use crate::contain::{Limits, CONTAIN_ARG};
use crate::workspace::Workspace;
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

// The rules and the Landlock call that enforces them live below both this module and
// `contain` (which applies them in the child): `sandbox::Rules` and `sandbox::apply` are what
// they were.
pub use crate::rules::{apply, Rules, SandboxInfo};

/// The sandbox this machine gives every child, measured once per process by restricting a
/// short-lived thread of the harness (Landlock restricts the calling thread only) with the same
/// kinds of rights the children get.
pub fn in_force() -> SandboxInfo {
    static PROBED: OnceLock<SandboxInfo> = OnceLock::new();
    PROBED
        .get_or_init(|| {
            std::thread::spawn(|| apply(&Rules::default()).unwrap_or_else(|_| SandboxInfo::none()))
                .join()
                .unwrap_or_else(|_| SandboxInfo::none())
        })
        .clone()
}

static REQUIRED: AtomicBool = AtomicBool::new(false);

/// The environment variable that makes a missing sandbox the harness's failure (exit 2), as
/// `--require-sandbox` does.
pub const REQUIRE_ENV: &str = "KATA_REQUIRE_SANDBOX";

/// `--require-sandbox`: refuse to run a submission without the sandbox.
pub fn require(yes: bool) {
    if yes {
        REQUIRED.store(true, Ordering::Relaxed);
    }
}

/// Whether a missing sandbox is an error (`--require-sandbox` or `KATA_REQUIRE_SANDBOX=1`).
pub fn required() -> bool {
    REQUIRED.load(Ordering::Relaxed)
        || std::env::var(REQUIRE_ENV).is_ok_and(|v| !matches!(v.as_str(), "" | "0" | "false"))
}

/// Called before anything of a submission runs: an error (exit 2) when the sandbox is
/// required and this kernel cannot give it, a warning on stderr (once) when it is not.
pub fn ensure() -> anyhow::Result<()> {
    let info = in_force();
    if info.enforced() {
        return Ok(());
    }
    if required() {
        anyhow::bail!(
            "this kernel has no Landlock, and --require-sandbox (or {REQUIRE_ENV}=1) asks the \
             grader not to run submissions without it: grade on Linux 5.13 or later with \
             Landlock enabled (`lsm=landlock` on the kernel command line)"
        );
    }
    static WARNED: AtomicBool = AtomicBool::new(false);
    if !WARNED.swap(true, Ordering::Relaxed) {
        eprintln!(
            "warning: this kernel has no Landlock, so submissions run with the grader's rights \
             (they could read the solutions); pass --require-sandbox to refuse instead"
        );
    }
    Ok(())
}

/// A command that runs `program` through `launcher __contain` under `limits` and `rules`.
pub fn command(
    launcher: &Path,
    program: &std::ffi::OsStr,
    limits: Limits,
    rules: &Rules,
) -> Command {
    let mut command = Command::new(launcher);
    command
        .arg(CONTAIN_ARG)
        .arg("--memory")
        .arg(limits.memory.to_string())
        .arg("--file-size")
        .arg(limits.file_size.to_string());
    if in_force().enforced() {
        command.args(rules.to_args());
    }
    command.arg("--").arg(program);
    command
}

/// Folders every sandboxed process reads and executes from: the system's programs and
/// libraries (the dynamic loader among them).
fn system_exec() -> Vec<PathBuf> {
    [
        "/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32",
    ]
    .into_iter()
    .map(PathBuf::from)
    .collect()
}

/// What every sandboxed process reads: the kernel's views of processes and devices, the
/// libraries `LD_LIBRARY_PATH` names, and of `/etc` only what the dynamic loader, the Vulkan
/// loader, Mesa and the toolchain look at (not all of it: a grader running as root could
/// otherwise hand `/etc/shadow` to a submission that prints it in its feedback).
fn system_read() -> Vec<PathBuf> {
    let etc = [
        "ld.so.cache",
        "ld.so.conf",
        "ld.so.conf.d",
        "ld.so.preload",
        "alternatives",
        "vulkan",
        "drirc",
        "drirc.d",
        "glvnd",
        "localtime",
        "passwd",
        "group",
        "nsswitch.conf",
        "host.conf",
        "os-release",
        "gai.conf",
        "mtab",
    ];
    let mut read: Vec<PathBuf> = ["/proc", "/sys"].into_iter().map(PathBuf::from).collect();
    read.extend(etc.iter().map(|name| Path::new("/etc").join(name)));
    read.extend(env_paths("LD_LIBRARY_PATH"));
    read
}

/// The paths in a colon-separated variable.
fn env_paths(name: &str) -> Vec<PathBuf> {
    std::env::var_os(name)
        .map(|v| {
            std::env::split_paths(&v)
                .filter(|p| p.is_absolute())
                .collect()
        })
        .unwrap_or_default()
}

/// What a submission's program may touch: the system, the Vulkan loader and driver files
/// (with those `VK_DRIVER_FILES`/`VK_ICD_FILENAMES` name, and the folders they are in), its
/// own executable, device files, and its run folder (outputs, request, shader copies).
pub fn run_rules(binary: &Path, run_dir: &Path) -> Rules {
    let mut read = system_read();
    for name in ["VK_DRIVER_FILES", "VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES"] {
        for path in env_paths(name) {
            read.extend(path.parent().map(Path::to_path_buf));
            read.push(path);
        }
    }
    let mut exec = system_exec();
    exec.push(binary.to_path_buf());
    Rules {
        read,
        exec,
        write: vec![run_dir.to_path_buf()],
        devices: vec!["/dev".into()],
    }
}

/// `RUSTUP_HOME`, else `~/.rustup`.
fn rustup_home() -> Option<PathBuf> {
    std::env::var_os("RUSTUP_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".rustup")))
}

/// `CARGO_HOME`, else `~/.cargo`.
fn cargo_home() -> Option<PathBuf> {
    std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| Path::new(&h).join(".cargo")))
}

/// What cargo and rustc may touch while building the crate staged in `stage`: the system, the
/// toolchain, the registry, the framework (`headless/`, `crates/protocol/`, `shaders/`, the
/// workspace manifest and lock, and the configuration files cargo and rustup look for there),
/// and, writable, the stage itself (its sources, lock and private target directory `target`,
/// which may lie elsewhere).
pub fn build_rules(workspace: &Workspace, stage: &Path, target: &Path) -> Rules {
    let root = &workspace.root;
    let mut read = system_read();
    read.extend([
        workspace.headless(),
        workspace.protocol(),
        root.join("shaders"),
        root.join("Cargo.toml"),
        root.join("Cargo.lock"),
        root.join(".cargo"),
        root.join("rust-toolchain"),
        root.join("rust-toolchain.toml"),
    ]);
    let mut exec = system_exec();
    exec.extend(rustup_home());
    let mut write = vec![stage.to_path_buf(), target.to_path_buf()];
    if let Some(home) = cargo_home() {
        exec.push(home.join("bin"));
        // The registry and its sources and cargo's configuration: not `credentials.toml`.
        for name in ["registry", "git", "config.toml", "config", "env"] {
            read.push(home.join(name));
        }
        // cargo's locks and its record of the registry files in use.
        for name in [".package-cache", ".package-cache-mutate", ".global-cache"] {
            write.push(home.join(name));
        }
    }
    Rules {
        read,
        exec,
        write,
        devices: vec!["/dev".into()],
    }
}

/// Copies of the shader files of a submission (the `.wgsl` files at its top level, never
/// through a link), for its run folder: the program reads them there, and nothing else of the
/// submission folder.
pub fn shader_copies(submission_dir: &Path) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let mut copies = Vec::new();
    let Ok(entries) = std::fs::read_dir(submission_dir) else {
        return Ok(copies);
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let plain = entry.file_type().is_ok_and(|t| t.is_file());
        if plain && name.ends_with(".wgsl") {
            let bytes = std::fs::read(entry.path())
                .with_context(|| format!("reading {}", entry.path().display()))?;
            copies.push((name, bytes));
        }
    }
    copies.sort();
    Ok(copies)
}

// ---------------------------------------------------------------------------------------------
// The build's private target directory.

/// Where the framework's dependencies are compiled once for every staged build.
fn framework_target(workspace: &Workspace) -> PathBuf {
    workspace.kata().join("framework")
}

/// A stage's private target directory.
pub fn stage_target(stage: &Path) -> PathBuf {
    stage.join("target")
}

const STAMP: &str = ".kata-framework-stamp";
const FRAMEWORK_PACKAGE: &str = "kata-framework";

/// Makes `stage`'s private target directory hold the framework's compiled dependencies, and
/// returns it. The first call in a workspace compiles them once into `target/kata/framework/`
/// (seeded by hard links from the workspace's own `target/debug`, whose third-party crates are
/// mostly the same units); every stage then gets hard links to those files (no copies), again
/// only when the framework changed. Runs under a file lock, so concurrent graders agree.
pub fn prepare_target(
    workspace: &Workspace,
    stage: &Path,
    framework_manifest: &str,
) -> anyhow::Result<PathBuf> {
    let framework = framework_target(workspace);
    std::fs::create_dir_all(&framework)
        .with_context(|| format!("creating {}", framework.display()))?;
    let key = framework_key(workspace, framework_manifest)?;
    let lock = std::fs::File::create(framework.join(".kata-lock"))?;
    lock.lock()
        .context("locking the framework's target directory")?;
    if read_stamp(&framework) != key {
        build_framework(workspace, &framework, framework_manifest)?;
        std::fs::write(framework.join(STAMP), &key)?;
    }
    let target = stage_target(stage);
    if read_stamp(&target) != key {
        link_tree(&framework.join("debug"), &target.join("debug"), &|name| {
            !name.contains("kata_framework") && !name.contains(FRAMEWORK_PACKAGE)
        })?;
        std::fs::write(target.join(STAMP), &key)?;
    }
    drop(lock);
    Ok(target)
}

fn read_stamp(dir: &Path) -> String {
    std::fs::read_to_string(dir.join(STAMP)).unwrap_or_default()
}

/// A hash of what the framework's compiled units depend on: its sources, the shared shaders,
/// the lock file and the generated manifest's dependencies.
fn framework_key(workspace: &Workspace, manifest: &str) -> anyhow::Result<String> {
    use sha2::{Digest, Sha256};
    let mut hash = Sha256::new();
    hash.update(env!("CARGO_PKG_VERSION"));
    hash.update(manifest);
    let mut files = vec![
        workspace.root.join("Cargo.lock"),
        workspace.root.join("Cargo.toml"),
    ];
    files.extend(crate::paths::files_under(vec![
        workspace.headless(),
        workspace.protocol(),
        workspace.root.join("shaders"),
    ])?);
    files.sort();
    for path in files {
        // Relative paths: the same course reached through links has the same key.
        let relative = path.strip_prefix(&workspace.root).unwrap_or(&path);
        hash.update(relative.as_os_str().as_encoded_bytes());
        hash.update(std::fs::read(&path).unwrap_or_default());
    }
    Ok(hash
        .finalize()
        .iter()
        .take(12)
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Compiles the framework's dependencies into `framework` by building an empty program with
/// the submissions' manifest, sandboxed like any staged build.
fn build_framework(workspace: &Workspace, framework: &Path, manifest: &str) -> anyhow::Result<()> {
    // Seed from the workspace's own build: its third-party crates (and only those: the
    // workspace's own crates, solutions among them, stay out) are mostly the same units.
    if !framework.join("debug").exists() {
        let registry = registry_crates(workspace);
        let source = crate::paths::target_dir(workspace).join("debug");
        link_tree(&source, &framework.join("debug"), &|name| {
            crate_of(name).is_some_and(|c| registry.contains(&c))
        })?;
    }
    let stage = workspace.kata().join("stage").join(FRAMEWORK_PACKAGE);
    std::fs::create_dir_all(stage.join("src"))?;
    std::fs::write(stage.join("src").join("main.rs"), "fn main() {}\n")?;
    std::fs::write(stage.join("Cargo.toml"), manifest)?;
    std::fs::copy(workspace.root.join("Cargo.lock"), stage.join("Cargo.lock"))?;
    let mut command = build_command(workspace, &stage, framework)?;
    let output = command
        .stdin(std::process::Stdio::null())
        .output()
        .context("starting cargo for the framework's dependencies")?;
    if !output.status.success() {
        anyhow::bail!(
            "compiling the framework for staged builds failed:\n{}",
            crate::tail::last_lines(&String::from_utf8_lossy(&output.stderr), 20)
        );
    }
    Ok(())
}

/// Limits for cargo and rustc: far above what compiling a submission needs.
pub const BUILD_LIMITS: Limits = Limits {
    memory: 16 << 30,
    file_size: 8 << 30,
};

/// `cargo build` of the crate staged in `stage` into `target`, sandboxed by [`build_rules`].
pub fn build_command(
    workspace: &Workspace,
    stage: &Path,
    target: &Path,
) -> anyhow::Result<Command> {
    ensure()?;
    let launcher =
        crate::contain::launcher().context("finding the harness binary to start cargo")?;
    let cargo = cargo_program().context(
        "cannot start cargo: the grader builds each submission with cargo, so it must be on \
         PATH (install Rust with rustup, or set CARGO to cargo's path)",
    )?;
    let tmp = target.join("tmp");
    std::fs::create_dir_all(&tmp)?;
    let rules = build_rules(workspace, stage, target);
    let mut command = self::command(&launcher, cargo.as_os_str(), BUILD_LIMITS, &rules);
    command
        .arg("build")
        .arg("--offline")
        .arg("--manifest-path")
        .arg(stage.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target)
        // rustc and the linker write temporary files: here, not in the shared /tmp.
        .env("TMPDIR", &tmp)
        .current_dir(stage);
    Ok(command)
}

/// cargo's path: `CARGO`, else the first `cargo` on `PATH` (the sandboxed launcher is told
/// the full path, so a missing cargo is found before anything starts).
fn cargo_program() -> Option<PathBuf> {
    if let Some(cargo) = std::env::var_os("CARGO") {
        return Some(PathBuf::from(cargo));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("cargo"))
        .find(|candidate| candidate.is_file())
}

/// A launch of cargo through `__contain` that failed before cargo ran (exit 125 with the
/// launcher's line): the harness's failure, with the launcher's words.
pub fn launch_failure(status: std::process::ExitStatus, stderr: &str) -> anyhow::Result<()> {
    if status.code() == Some(i32::from(crate::contain::LAUNCH_FAILED)) {
        if let Some(line) = stderr.lines().find(|l| l.contains(CONTAIN_ARG)) {
            anyhow::bail!("could not start cargo: {line}");
        }
    }
    Ok(())
}

/// The crate a file or folder of a target directory belongs to: `libwgpu_core-0123abcd.rlib`,
/// `wgpu_core-0123abcd.d` and `wgpu-core-0123abcd` all give `wgpu_core`.
fn crate_of(name: &str) -> Option<String> {
    let stem = name.split('.').next()?;
    let (name, hash) = stem.rsplit_once('-')?;
    if hash.len() != 16 || !hash.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    Some(name.replace('-', "_"))
}

/// The third-party crates of the workspace's lock (`source` a registry or git), names with
/// `_`, each also without a leading `lib` (file names prefix it).
fn registry_crates(workspace: &Workspace) -> std::collections::HashSet<String> {
    let lock: toml::Table = std::fs::read_to_string(workspace.root.join("Cargo.lock"))
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or_default();
    let mut names = std::collections::HashSet::new();
    for package in lock
        .get("package")
        .and_then(|p| p.as_array())
        .into_iter()
        .flatten()
    {
        if package.get("source").is_none() {
            continue;
        }
        if let Some(name) = package.get("name").and_then(|n| n.as_str()) {
            let name = name.replace('-', "_");
            names.insert(format!("lib{name}"));
            names.insert(name);
        }
    }
    names
}

/// Hard-links every file under `from`'s `deps/`, `build/` and `.fingerprint/` whose top-level
/// name `keep` accepts into the same place under `to`, replacing what is there when it is not
/// already the same file (cargo writes new files rather than changing old ones, so the links
/// stay shared). Falls back to copying across file systems.
fn link_tree(from: &Path, to: &Path, keep: &dyn Fn(&str) -> bool) -> anyhow::Result<usize> {
    use std::os::unix::fs::MetadataExt;
    let mut linked = 0;
    for part in ["deps", "build", ".fingerprint"] {
        let Ok(entries) = std::fs::read_dir(from.join(part)) else {
            continue;
        };
        std::fs::create_dir_all(to.join(part))?;
        let mut pending: Vec<(PathBuf, PathBuf)> = entries
            .flatten()
            .filter(|e| keep(&e.file_name().to_string_lossy()))
            .map(|e| (e.path(), to.join(part).join(e.file_name())))
            .collect();
        while let Some((source, dest)) = pending.pop() {
            let Ok(meta) = std::fs::symlink_metadata(&source) else {
                continue;
            };
            if meta.is_dir() {
                std::fs::create_dir_all(&dest)?;
                for entry in std::fs::read_dir(&source)?.flatten() {
                    pending.push((entry.path(), dest.join(entry.file_name())));
                }
            } else if meta.is_file() {
                if let Ok(existing) = std::fs::symlink_metadata(&dest) {
                    if existing.ino() == meta.ino() && existing.dev() == meta.dev() {
                        continue;
                    }
                    std::fs::remove_file(&dest)?;
                }
                if std::fs::hard_link(&source, &dest).is_err() {
                    std::fs::copy(&source, &dest)?;
                }
                linked += 1;
            }
        }
    }
    Ok(linked)
}

// ---------------------------------------------------------------------------------------------
// Denied accesses, in the course's words.

/// What the sandbox's refusal means, for the student.
const ONLY_OWN_FILES: &str = "the grader only lets a submission read its own files";

/// rustc's "couldn't read `PATH`: Permission denied" (an `include_str!` or `include_bytes!` of
/// a file outside the submission), in the course's words; `None` for any other message.
/// `root` shortens paths inside the workspace.
pub fn explain_compile_error(message: &str, root: Option<&Path>) -> Option<String> {
    if !is_denied(message) {
        return None;
    }
    let path = quoted_path(message).or_else(|| bare_path(message))?;
    Some(outside(&path, "read", root))
}

/// A panic or I/O error of the student's program that the sandbox caused, in the course's
/// words; `None` when the message shows no denied access.
pub fn explain_panic(message: &str, root: Option<&Path>) -> Option<String> {
    if !is_denied(message) {
        return None;
    }
    let lower = message.to_lowercase();
    if let Some(path) = quoted_path(message).or_else(|| bare_path(message)) {
        let verb = if ["writ", "creat", "open for", "append", "remov", "delet"]
            .iter()
            .any(|w| lower.contains(w))
        {
            "write"
        } else {
            "read"
        };
        return Some(outside(&path, verb, root));
    }
    if ["connect", "tcp", "socket", "network", "bind"]
        .iter()
        .any(|w| lower.contains(w))
    {
        return Some(
            "your code tried to open a network connection: the grader allows a submission no \
             network"
                .to_string(),
        );
    }
    Some(format!(
        "your code was refused a file or a connection outside your submission (Permission \
         denied): {ONLY_OWN_FILES}, and no network"
    ))
}

fn outside(path: &str, verb: &str, root: Option<&Path>) -> String {
    let path = lexically_normal(Path::new(path));
    let shown = root
        .and_then(|r| path.strip_prefix(r).ok())
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| path.display().to_string());
    if verb == "write" {
        format!(
            "your code tried to write `{shown}`, outside your submission: the grader only lets \
             a submission write its own outputs"
        )
    } else {
        format!("your code tried to read `{shown}`, outside your submission: {ONLY_OWN_FILES}")
    }
}

/// `path` with `.` and `..` taken out without asking the file system (rustc names an
/// `include_str!` path as written, `stage/../../x`).
fn lexically_normal(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    out
}

fn is_denied(message: &str) -> bool {
    message.contains("Permission denied")
        || message.contains("PermissionDenied")
        || message.contains("os error 13")
}

/// The first `` `…` ``- or `"…"`-quoted text that looks like a path.
fn quoted_path(message: &str) -> Option<String> {
    ['`', '"', '\''].into_iter().find_map(|quote| {
        message
            .split(quote)
            .skip(1)
            .step_by(2)
            .find(|inside| inside.starts_with('/') && inside.len() > 1 && !inside.contains('\n'))
            .map(str::to_string)
    })
}

/// The first word that is an absolute path (a message that prints one unquoted).
fn bare_path(message: &str) -> Option<String> {
    message
        .split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .map(|w| w.trim_end_matches([':', ';', '.']))
        .find(|w| {
            w.starts_with('/') && w.len() > 1 && w[1..].contains(|c: char| c.is_alphanumeric())
        })
        .map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explains_rustcs_denied_include() {
        let message =
            "couldn't read `/work/c/target/kata/stage/kata-ex2-1/../../../../solutions/ex2/\
                       shader.wgsl`: Permission denied (os error 13)";
        assert_eq!(
            explain_compile_error(message, Some(Path::new("/work/c"))).as_deref(),
            Some(
                "your code tried to read `solutions/ex2/shader.wgsl`, outside your submission: \
                 the grader only lets a submission read its own files"
            )
        );
        assert_eq!(
            explain_compile_error("couldn't read `src/x.wgsl`: No such file", None),
            None
        );
        assert_eq!(explain_compile_error("mismatched types", None), None);
    }

    #[test]
    fn explains_a_denied_read_or_write_at_run_time() {
        let read = "reading /work/c/reference/ex2/triangle.png: Permission denied (os error 13)";
        assert_eq!(
            explain_panic(read, Some(Path::new("/work/c"))).as_deref(),
            Some(
                "your code tried to read `reference/ex2/triangle.png`, outside your submission: \
                 the grader only lets a submission read its own files"
            )
        );
        let write =
            "called `Result::unwrap()` on an `Err` value: writing \"/home/b/ex2/shader.wgsl\": \
                     Os { code: 13, kind: PermissionDenied, message: \"Permission denied\" }";
        let said = explain_panic(write, None).unwrap();
        assert!(
            said.starts_with("your code tried to write `/home/b/ex2/shader.wgsl`"),
            "{said}"
        );
        let bare = "called `Result::unwrap()` on an `Err` value: Os { code: 13, kind: \
                    PermissionDenied, message: \"Permission denied\" }";
        assert!(explain_panic(bare, None).unwrap().contains(ONLY_OWN_FILES));
        let net =
            "connect: Os { code: 13, kind: PermissionDenied, message: \"Permission denied\" }";
        assert!(explain_panic(net, None).unwrap().contains("network"));
        assert_eq!(explain_panic("index out of bounds", None), None);
    }

    #[test]
    fn names_the_crate_of_target_files() {
        assert_eq!(
            crate_of("libwgpu_core-0123456789abcdef.rlib").as_deref(),
            Some("libwgpu_core")
        );
        assert_eq!(
            crate_of("wgpu-core-0123456789abcdef").as_deref(),
            Some("wgpu_core")
        );
        assert_eq!(crate_of("kata-ex2-12432f5270").as_deref(), None);
        assert_eq!(crate_of("harness").as_deref(), None);
    }

    #[test]
    fn reports_what_it_enforces() {
        let info = SandboxInfo {
            kind: "landlock".into(),
            abi: Some(7),
            restricts: vec!["files".into(), "network".into(), "signals".into()],
        };
        assert_eq!(info.line(), "Landlock ABI 7 (files, network, signals)");
        assert!(SandboxInfo::none().line().starts_with("none"));
    }

    /// A real restriction, in a thread of its own: what it may not read, it cannot.
    #[test]
    fn a_restricted_thread_reads_only_what_it_is_allowed() {
        let dir = std::env::temp_dir().join(format!("kata-sandbox-{}", std::process::id()));
        let allowed = dir.join("allowed");
        let denied = dir.join("denied");
        std::fs::create_dir_all(&allowed).unwrap();
        std::fs::create_dir_all(&denied).unwrap();
        std::fs::write(allowed.join("a"), "a").unwrap();
        std::fs::write(denied.join("b"), "b").unwrap();
        let rules = Rules {
            read: vec![allowed.clone()],
            ..Rules::default()
        };
        let (info, a, b) = std::thread::spawn(move || {
            let info = apply(&rules).unwrap();
            (
                info,
                std::fs::read_to_string(allowed.join("a")).map_err(|e| e.kind()),
                std::fs::read_to_string(denied.join("b")).map_err(|e| e.kind()),
            )
        })
        .join()
        .unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(info.enforced(), "this kernel has no Landlock: {info:?}");
        assert_eq!(a, Ok("a".to_string()));
        assert_eq!(b, Err(std::io::ErrorKind::PermissionDenied));
    }
}
