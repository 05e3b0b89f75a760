//! Building a submission's Rust: stage a copy against the workspace's framework, run cargo in
//! its own process, and turn rustc's JSON diagnostics into feedback.
//!
//! The submission folder is only read. Its `src/` is copied into `target/kata/stage/KEY/`, next
//! to a generated `Cargo.toml` that depends on this workspace's `headless` crate and on the
//! workspace's own pinned `wgpu` and `bytemuck`, with the workspace's `Cargo.lock` and profiles.
//! Staged crates share the workspace's target directory, so wgpu is compiled once for the
//! workspace and every submission after that only compiles its own crate (a few seconds).
//!
//! Built executables are also kept by content under `target/kata/bin/`, keyed by a hash of
//! everything that goes into them (the submission's Rust, the generated manifest, the lock file
//! and the framework's sources). A submission whose Rust is unchanged, or identical to one
//! built before (many students only edit the WGSL), runs without invoking cargo at all.

use crate::diagnostic::{Diagnostic, Severity};
use crate::submission::{SourceFile, Submission};
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use sha2::{Digest, Sha256};
use std::io::{BufRead, BufReader, IsTerminal, Read};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// The dependencies a submission may use, taken from the workspace's `[workspace.dependencies]`.
// Where the staged builds' files are, shared with the sandbox (`paths.rs`); re-exported so
// `cargo_build::target_dir` and `cargo_build::files_under` are what they were.
pub use crate::paths::{files_under, target_dir};

const SUBMISSION_DEPENDENCIES: [&str; 2] = ["wgpu", "bytemuck"];

/// Diagnostics shown per build: the first few errors say what to fix; the rest repeat them.
const MAX_DIAGNOSTICS: usize = 8;

/// What a build produced.
#[derive(Debug)]
pub struct BuildOutcome {
    /// The executable, when the build succeeded.
    pub binary: Option<PathBuf>,
    /// Compiler errors and warnings in the submission's files, errors first.
    pub diagnostics: Vec<Diagnostic>,
    /// cargo's own error output when it failed without a compiler diagnostic (a broken
    /// manifest, a missing registry), for the report.
    pub cargo_error: Option<String>,
    /// How long cargo took (zero when the executable came from the cache).
    pub duration: Duration,
    /// The executable was found in `target/kata/bin/` and cargo did not run.
    pub cached: bool,
}

/// Stages and builds `submission` for `exercise_id`.
pub fn build(
    workspace: &Workspace,
    exercise_id: &str,
    submission: &Submission,
    files: &[SourceFile],
    quiet: bool,
) -> anyhow::Result<BuildOutcome> {
    let key = stage_key(exercise_id, &submission.dir);
    let package = format!("kata-{exercise_id}-{key}");
    let stage = workspace.kata().join("stage").join(&package);
    let extra = match src_files(&submission.dir)? {
        Ok(extra) => extra,
        Err(too_big) => {
            return Ok(BuildOutcome {
                binary: None,
                diagnostics: vec![too_big],
                cargo_error: None,
                duration: Duration::ZERO,
                cached: false,
            })
        }
    };
    let sources = stage_sources(workspace, files, extra, &stage, &package)?;
    let cached = workspace.kata().join("bin").join(format!(
        "{exercise_id}-{}",
        content_key(workspace, exercise_id, &sources)?
    ));
    if cached.exists() {
        return Ok(BuildOutcome {
            binary: Some(cached.clone()),
            diagnostics: read_cached_diagnostics(&cached),
            cargo_error: None,
            duration: Duration::ZERO,
            cached: true,
        });
    }

    // A private target directory holding the framework's compiled units (sandbox.rs).
    let framework = staged_manifest(workspace, "kata-framework")?;
    let target_dir = crate::sandbox::prepare_target(workspace, &stage, &framework)?;
    let binary = target_dir.join("debug").join(&package);
    if !quiet {
        // The long wait is compiling the framework (wgpu and its tree), not the student's
        // crate: warn of it only when the seeded target holds no compiled wgpu yet.
        let framework_built = std::fs::read_dir(target_dir.join("debug").join("deps"))
            .map(|deps| {
                deps.flatten()
                    .any(|e| e.file_name().to_string_lossy().starts_with("libwgpu-"))
            })
            .unwrap_or(false);
        let first = if binary.exists() || framework_built {
            ""
        } else {
            " (its first build: up to a minute on a new machine)"
        };
        eprintln!("Building {}{first}…", submission.display);
    }

    let started = Instant::now();
    let show_progress = !quiet && std::io::stderr().is_terminal();
    // cargo build, sandboxed: it reads the toolchain, the framework and this stage only.
    let mut child = crate::sandbox::build_command(workspace, &stage, &target_dir)?
        .arg("--message-format=json")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(if show_progress {
            Stdio::inherit()
        } else {
            Stdio::piped()
        })
        .spawn()
        .with_context(|| {
            "cannot start cargo: the grader builds each submission with cargo, so it must be on \
             PATH (install Rust with rustup, or set CARGO to cargo's path)"
        })?;

    // Read stderr on a thread so that neither pipe can fill up and stall cargo.
    let stderr_reader = child.stderr.take().map(|mut err| {
        std::thread::spawn(move || {
            let mut text = String::new();
            let _ = err.read_to_string(&mut text);
            text
        })
    });
    let mut diagnostics = Vec::new();
    if let Some(out) = child.stdout.take() {
        for line in BufReader::new(out).lines().map_while(Result::ok) {
            if let Some(d) = compiler_message(&line, &package, submission) {
                diagnostics.push(d);
            }
        }
    }
    let status = child.wait().context("waiting for cargo")?;
    let stderr = stderr_reader
        .and_then(|h| h.join().ok())
        .unwrap_or_default();
    let duration = started.elapsed();

    diagnostics.sort_by_key(|d| d.severity != Severity::Error);
    diagnostics.truncate(MAX_DIAGNOSTICS);
    let succeeded = status.success() && binary.exists();
    let cargo_error = if !succeeded && !diagnostics.iter().any(|d| d.severity == Severity::Error) {
        crate::sandbox::launch_failure(status, &stderr)?;
        Some(crate::tail::last_lines(&stderr, 20))
    } else {
        None
    };
    let binary = if succeeded {
        keep(&binary, &cached, &diagnostics)?;
        Some(cached)
    } else {
        None
    };
    Ok(BuildOutcome {
        binary,
        diagnostics,
        cargo_error,
        duration,
        cached: false,
    })
}

/// Files that went into a staged crate, with their contents, for the content key.
type StagedSources = Vec<(String, Vec<u8>)>;

/// A hash of everything a built executable depends on.
fn content_key(
    workspace: &Workspace,
    exercise_id: &str,
    sources: &StagedSources,
) -> anyhow::Result<String> {
    let mut hash = Sha256::new();
    hash.update(env!("CARGO_PKG_VERSION").as_bytes());
    hash.update(exercise_id.as_bytes());
    // The framework's sources, and the shared shaders it compiles in with include_str!.
    let mut framework = vec![
        workspace.headless().join("Cargo.toml"),
        workspace.protocol().join("Cargo.toml"),
    ];
    framework.extend(files_under(vec![
        workspace.headless().join("src"),
        workspace.protocol().join("src"),
        workspace.root.join("shaders"),
    ])?);
    framework.sort();
    framework.push(workspace.root.join("Cargo.lock"));
    // Paths are hashed relative to the workspace, so that the same course checked out elsewhere
    // (another machine, a CI runner) finds the same keys.
    for path in framework {
        let relative = path.strip_prefix(&workspace.root).unwrap_or(&path);
        hash.update(relative.as_os_str().as_encoded_bytes());
        hash.update(std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?);
    }
    // The package name is derived from the folder; leave it out so identical code shares a key.
    for (name, bytes) in sources {
        hash.update(name.as_bytes());
        hash.update((bytes.len() as u64).to_le_bytes());
        hash.update(bytes);
    }
    Ok(hash
        .finalize()
        .iter()
        .take(12)
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Keeps a built executable under its content key, with its warnings beside it. A hard link
/// costs no space; cargo writes a new file on its next build rather than changing this one.
fn keep(binary: &Path, cached: &Path, diagnostics: &[Diagnostic]) -> anyhow::Result<()> {
    std::fs::create_dir_all(cached.parent().expect("has a parent"))?;
    let partial = cached.with_extension(format!("{}.partial", std::process::id()));
    let _ = std::fs::remove_file(&partial);
    if std::fs::hard_link(binary, &partial).is_err() {
        std::fs::copy(binary, &partial).with_context(|| format!("copying {}", binary.display()))?;
    }
    std::fs::write(
        cached.with_extension("json"),
        serde_json::to_vec(diagnostics)?,
    )?;
    std::fs::rename(&partial, cached)?;
    Ok(())
}

fn read_cached_diagnostics(cached: &Path) -> Vec<Diagnostic> {
    std::fs::read(cached.with_extension("json"))
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok())
        .unwrap_or_default()
}

/// A short stable name for a submission folder, so each folder keeps its own staged crate and
/// incremental build.
pub fn stage_key(exercise_id: &str, dir: &Path) -> String {
    let mut hash = Sha256::new();
    hash.update(exercise_id.as_bytes());
    hash.update(dir.as_os_str().as_encoded_bytes());
    hash.finalize()
        .iter()
        .take(5)
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Writes the staged crate. Files are rewritten only when their content changed, so that an
/// unchanged submission stays fresh for cargo and a WGSL-only edit costs no Rust rebuild.
fn stage_sources(
    workspace: &Workspace,
    files: &[SourceFile],
    extra: StagedSources,
    stage: &Path,
    package: &str,
) -> anyhow::Result<StagedSources> {
    let src = stage.join("src");
    std::fs::create_dir_all(&src).with_context(|| format!("creating {}", src.display()))?;
    let mut wanted: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for file in files.iter().filter(|f| f.relative.ends_with(".rs")) {
        wanted.push((stage.join(&file.relative), file.bytes.clone()));
    }
    // Everything else under src/ comes along too: modules beside main.rs, and files the code
    // embeds with include_bytes! or include_str!.
    for (relative, bytes) in extra {
        if !files.iter().any(|f| f.relative == relative) {
            wanted.push((stage.join(relative), bytes));
        }
    }
    remove_stale(&src, &wanted)?;
    for (path, bytes) in &wanted {
        write_if_changed(path, bytes)?;
    }
    let manifest = staged_manifest(workspace, package)?;
    write_if_changed(&stage.join("Cargo.toml"), manifest.as_bytes())?;
    let lock = std::fs::read(workspace.root.join("Cargo.lock"))
        .context("reading the workspace's Cargo.lock")?;
    // The workspace's lock pins every version, so the staged build resolves to the artifacts
    // the workspace already compiled (cargo then adds the staged package to it).
    write_if_changed(&stage.join("Cargo.lock"), &lock)?;
    let mut sources: StagedSources = wanted
        .into_iter()
        .map(|(path, bytes)| {
            let name = path
                .strip_prefix(stage)
                .unwrap_or(&path)
                .to_string_lossy()
                .into_owned();
            (name, bytes)
        })
        .collect();
    sources.sort();
    // The manifest without its package name (it differs per folder) and the framework's
    // absolute path (it differs per checkout; the framework's sources are hashed instead).
    let manifest: String = manifest
        .lines()
        .filter(|l| !l.starts_with("name = ") && !l.starts_with("path = "))
        .collect::<Vec<_>>()
        .join("\n");
    sources.push(("Cargo.toml".into(), manifest.into_bytes()));
    Ok(sources)
}

/// Largest total of the files under a submission's `src/` that the grader stages.
const MAX_SRC_BYTES: u64 = 16 * 1024 * 1024;

/// The files under `src/`, or a diagnostic when they are too many bytes to stage (the student's
/// problem, reported as a failed build rather than a harness error).
fn src_files(dir: &Path) -> anyhow::Result<Result<StagedSources, Diagnostic>> {
    let mut total = 0u64;
    let mut found = Vec::new();
    let mut pending = vec![dir.join("src")];
    while let Some(folder) = pending.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            // Only plain files and folders: a symlink could point anywhere on the machine.
            let Ok(kind) = entry.file_type() else {
                continue;
            };
            let path = entry.path();
            if kind.is_dir() {
                pending.push(path);
            } else if kind.is_file() {
                total += entry.metadata().map(|m| m.len()).unwrap_or(0);
                if total > MAX_SRC_BYTES {
                    return Ok(Err(Diagnostic::error(format!(
                        "src/ holds more than {MAX_SRC_BYTES} bytes; the grader builds at most that"
                    ))
                    .with_hint(
                        "remove large files from src/: exercises need only their .rs files",
                    )));
                }
                let relative = path
                    .strip_prefix(dir)
                    .expect("walked from dir")
                    .to_string_lossy()
                    .replace('\\', "/");
                found.push((relative, std::fs::read(&path)?));
            }
        }
    }
    Ok(Ok(found))
}

fn remove_stale(src: &Path, wanted: &[(PathBuf, Vec<u8>)]) -> anyhow::Result<()> {
    let mut pending = vec![src.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder)?.flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else if !wanted.iter().any(|(p, _)| p == &path) {
                std::fs::remove_file(&path)?;
            }
        }
    }
    Ok(())
}

fn write_if_changed(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if std::fs::read(path).ok().as_deref() == Some(bytes) {
        return Ok(());
    }
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// The staged crate's manifest: the workspace's pinned dependencies and the profiles of what it
/// links ([`submission_profiles`]), so that the staged build reuses the workspace's compiled
/// wgpu.
pub(crate) fn staged_manifest(workspace: &Workspace, package: &str) -> anyhow::Result<String> {
    let root_path = workspace.root.join("Cargo.toml");
    let root: toml::Table = std::fs::read_to_string(&root_path)
        .with_context(|| format!("reading {}", root_path.display()))?
        .parse()
        .with_context(|| format!("parsing {}", root_path.display()))?;
    let shared = root
        .get("workspace")
        .and_then(|w| w.get("dependencies"))
        .and_then(|d| d.as_table())
        .context("the workspace Cargo.toml has no [workspace.dependencies]")?;
    let mut dependencies = toml::Table::new();
    let mut headless = toml::Table::new();
    headless.insert(
        "path".into(),
        // The real folder, so that a workspace reached through links builds the same units.
        (workspace.headless().canonicalize())
            .unwrap_or_else(|_| workspace.headless())
            .to_string_lossy()
            .into_owned()
            .into(),
    );
    dependencies.insert("headless".into(), headless.into());
    for name in SUBMISSION_DEPENDENCIES {
        let Some(spec) = shared.get(name) else {
            bail!("the workspace Cargo.toml has no [workspace.dependencies] entry for {name}");
        };
        dependencies.insert(name.into(), spec.clone());
    }
    let mut manifest = toml::Table::new();
    let mut pkg = toml::Table::new();
    pkg.insert("name".into(), package.into());
    pkg.insert("version".into(), "0.0.0".into());
    pkg.insert("edition".into(), "2021".into());
    pkg.insert("publish".into(), false.into());
    manifest.insert("package".into(), pkg.into());
    manifest.insert("dependencies".into(), dependencies.into());
    // An empty [workspace] makes the stage its own workspace root, whatever folder it is in.
    manifest.insert("workspace".into(), toml::Table::new().into());
    if let Some(profile) = root.get("profile") {
        let lock = std::fs::read_to_string(workspace.root.join("Cargo.lock")).ok();
        let linked = lock.as_deref().map(linked_packages);
        manifest.insert(
            "profile".into(),
            submission_profiles(profile, linked.as_ref()),
        );
    }
    Ok(format!(
        "# Generated by the shader-kata harness from the workspace Cargo.toml; do not edit.\n{}",
        toml::to_string(&manifest)?
    ))
}

/// The packages a staged build links, by name: the framework and [`SUBMISSION_DEPENDENCIES`]
/// and everything they depend on, as the workspace's `Cargo.lock` records it.
fn linked_packages(lock: &str) -> std::collections::BTreeSet<String> {
    let mut dependencies = std::collections::BTreeMap::<String, Vec<String>>::new();
    let packages = lock
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("package").and_then(|p| p.as_array()).cloned())
        .unwrap_or_default();
    for package in &packages {
        let Some(name) = package.get("name").and_then(|n| n.as_str()) else {
            continue;
        };
        // A dependency is `name`, `name version` or `name version (source)`.
        let names = package
            .get("dependencies")
            .and_then(|d| d.as_array())
            .into_iter()
            .flatten()
            .filter_map(|d| d.as_str()?.split(' ').next().map(str::to_string));
        dependencies
            .entry(name.to_string())
            .or_default()
            .extend(names);
    }
    let mut linked = std::collections::BTreeSet::new();
    let mut pending: Vec<String> = std::iter::once("headless")
        .chain(SUBMISSION_DEPENDENCIES)
        .map(str::to_string)
        .collect();
    while let Some(name) = pending.pop() {
        if linked.insert(name.clone()) {
            pending.extend(dependencies.get(&name).into_iter().flatten().cloned());
        }
    }
    linked
}

/// The workspace's `[profile]` table as a staged build gets it: each profile's own settings
/// (`[profile.dev]`'s debug info), and of its per-package entries only `"*"` and those of
/// packages the staged build links (wgpu's crates). The grader's crates' entries (the harness,
/// the metric) stay out, so optimising a grader crate leaves the staged manifest, and with it
/// the framework key, as it was. Without a lock (`linked` is `None`) every entry is kept.
fn submission_profiles(
    profile: &toml::Value,
    linked: Option<&std::collections::BTreeSet<String>>,
) -> toml::Value {
    let (Some(linked), Some(profiles)) = (linked, profile.as_table()) else {
        return profile.clone();
    };
    let mut out = toml::Table::new();
    for (name, settings) in profiles {
        let mut settings = settings.clone();
        if let Some(packages) = settings
            .as_table_mut()
            .and_then(|t| t.get_mut("package"))
            .and_then(|p| p.as_table_mut())
        {
            packages.retain(|package, _| package == "*" || linked.contains(package));
        }
        out.insert(name.clone(), settings);
    }
    out.into()
}

/// One line of cargo's JSON output, as a diagnostic about the submission if it is one.
fn compiler_message(line: &str, package: &str, submission: &Submission) -> Option<Diagnostic> {
    let value: serde_json::Value = serde_json::from_str(line).ok()?;
    if value.get("reason")?.as_str()? != "compiler-message" {
        return None;
    }
    if !value.get("package_id")?.as_str()?.contains(package) {
        return None;
    }
    let message = value.get("message")?;
    let level = message.get("level")?.as_str()?;
    let severity = match level {
        "error" => Severity::Error,
        "warning" => Severity::Warning,
        _ => return None,
    };
    let text = message.get("message")?.as_str()?.to_string();
    let spans = message.get("spans")?.as_array()?;
    // rustc's summary lines ("aborting due to 2 previous errors") carry no span and say nothing
    // the diagnostics above them don't.
    if spans.is_empty()
        && (text.starts_with("aborting due to")
            || text.contains("warning emitted")
            || text.contains("warnings emitted"))
    {
        return None;
    }
    let rendered = message
        .get("rendered")
        .and_then(|r| r.as_str())
        .unwrap_or("")
        .replace(
            "--> src/",
            &format!("--> {}/src/", submission.display.trim_end_matches('/')),
        );
    let mut hints = Vec::new();
    // A file the sandbox refused: say so in the course's words (sandbox.rs).
    let root = crate::workspace::Workspace::locate().root;
    let text = crate::sandbox::explain_compile_error(&text, Some(&root)).unwrap_or(text);
    // `..Default::default()` in a struct that has no Default (the course prints one inside
    // RenderPassColorAttachment): say what to write instead of only rustc's words.
    if let Some(ty) = text
        .strip_prefix("the trait bound `")
        .and_then(|rest| rest.strip_suffix("` is not satisfied"))
        .and_then(|bound| {
            bound
                .strip_suffix(": std::default::Default")
                .or_else(|| bound.strip_suffix(": Default"))
        })
    {
        let also = if ty.contains("RenderPassColorAttachment") {
            " (for a RenderPassColorAttachment: view, resolve_target: None and ops)"
        } else {
            ""
        };
        hints.push(format!(
            "`{ty}` has no Default in this wgpu, so `..Default::default()` cannot fill its other \
             fields: write each field out{also}."
        ));
    }
    if text.contains("couldn't read") && text.contains(".wgsl") {
        hints.push(
            "the grader builds only src/: load shaders at run time with gpu.wgsl(\"shader.wgsl\") \
             instead of include_str!"
                .to_string(),
        );
    }
    let mut diagnostic = Diagnostic {
        severity,
        location: None,
        message: text.clone(),
        hints,
        rendered,
        original: Some(text),
    };
    if let Some(span) = spans
        .iter()
        .find(|s| s.get("is_primary").and_then(|p| p.as_bool()) == Some(true))
    {
        let file = span.get("file_name").and_then(|f| f.as_str()).unwrap_or("");
        let line = span.get("line_start").and_then(|l| l.as_u64());
        let column = span.get("column_start").and_then(|c| c.as_u64());
        diagnostic = diagnostic.at(
            submission.display_path(file),
            line.map(|l| l as u32),
            column.map(|c| c as u32),
        );
    }
    Some(diagnostic)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOCK: &str = r#"
[[package]]
name = "harness"
version = "0.1.0"
dependencies = ["headless", "kata-metric"]

[[package]]
name = "headless"
version = "0.1.0"
dependencies = ["kata-protocol", "wgpu"]

[[package]]
name = "kata-metric"
version = "0.1.0"

[[package]]
name = "kata-protocol"
version = "0.1.0"
dependencies = ["bytemuck"]

[[package]]
name = "wgpu"
version = "24.0.5"
dependencies = ["wgpu-core 24.0.5", "wgpu-hal 24.0.4 (registry+https://github.com/rust-lang/crates.io-index)"]

[[package]]
name = "wgpu-core"
version = "24.0.5"

[[package]]
name = "wgpu-hal"
version = "24.0.4"

[[package]]
name = "bytemuck"
version = "1.0.0"
"#;

    #[test]
    fn the_staged_profiles_keep_what_a_submission_links_and_drop_the_graders_crates() {
        let linked = linked_packages(LOCK);
        assert_eq!(
            linked.iter().map(String::as_str).collect::<Vec<_>>(),
            [
                "bytemuck",
                "headless",
                "kata-protocol",
                "wgpu",
                "wgpu-core",
                "wgpu-hal"
            ]
        );
        let profile: toml::Value = toml::from_str(
            r#"
[dev]
debug = "line-tables-only"
[dev.package."*"]
debug = false
[dev.package.harness]
opt-level = 2
[dev.package.kata-metric]
opt-level = 3
[dev.package.wgpu-core]
opt-level = 2
[dev.package.wgpu-hal]
opt-level = 2
[release]
lto = "thin"
"#,
        )
        .unwrap();
        let staged = submission_profiles(&profile, Some(&linked));
        let expected: toml::Value = toml::from_str(
            r#"
[dev]
debug = "line-tables-only"
[dev.package."*"]
debug = false
[dev.package.wgpu-core]
opt-level = 2
[dev.package.wgpu-hal]
opt-level = 2
[release]
lto = "thin"
"#,
        )
        .unwrap();
        assert_eq!(staged, expected);
        // Without a lock, as before: every entry.
        assert_eq!(submission_profiles(&profile, None), profile);
    }

    #[test]
    fn the_workspace_lock_links_wgpu_and_the_framework_but_no_grader_crate() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let lock = std::fs::read_to_string(root.join("Cargo.lock")).unwrap();
        let linked = linked_packages(&lock);
        for name in [
            "headless",
            "kata-protocol",
            "wgpu",
            "wgpu-core",
            "wgpu-hal",
            "bytemuck",
        ] {
            assert!(linked.contains(name), "{name}");
        }
        for name in [
            "harness",
            "kata-engine",
            "kata-compare",
            "kata-metric",
            "kata-particles",
        ] {
            assert!(!linked.contains(name), "{name}");
        }
    }
}
