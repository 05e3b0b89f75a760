//! `publish gradescope OUT.zip`: a Gradescope autograder, laid out as Gradescope's autograder
//! specification asks (<https://gradescope-autograders.readthedocs.io/en/latest/specs/>): at the
//! zip's root `setup.sh` (run once, as root, when Gradescope builds the autograder image) and
//! `run_autograder` (run for every submission, which Gradescope puts in
//! `/autograder/submission`; it must write `/autograder/results/results.json`). Gradescope
//! unzips the archive into `/autograder/source`, so the course (with its solutions) is
//! `/autograder/source/course` and the autograder's own settings are
//! `/autograder/source/kata-autograder.toml`.

use super::rules::Edition;
use super::zip::ZipWriter;
use anyhow::Context;
use std::path::Path;

/// The autograder's settings file, at the zip's root.
pub const CONFIG: &str = "kata-autograder.toml";

/// The folder of the zip that holds the course.
pub const COURSE: &str = "course";

/// Run once by Gradescope when it builds the autograder image.
pub const SETUP_SH: &str = r#"#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder (Ubuntu base image).
# It installs lavapipe (Mesa's CPU Vulkan driver) and Rust, then builds the grader and wgpu once,
# so that grading a submission compiles only the submission's own crate.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends mesa-vulkan-drivers ca-certificates curl build-essential pkg-config
if ! command -v cargo >/dev/null && [ ! -x "$HOME/.cargo/bin/cargo" ]; then
  curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal
fi
. "$HOME/.cargo/env"
cd /autograder/source/course
cargo build --locked -p harness
# Grading every solution builds the framework and wgpu for submissions, once, and proves the
# autograder sound on this image: every solution must pass.
./target/debug/harness check --all --solution -q
"#;

/// Run by Gradescope for every submission.
pub const RUN_AUTOGRADER: &str = r#"#!/usr/bin/env bash
# Gradescope runs this for every submission: it grades the exercises found in the submission
# (exercises/EX or EX at its root), with the hidden variants of kata-autograder.toml, and writes
# results.json in Gradescope's format.
#
# Environment (for testing the autograder elsewhere; Gradescope sets none of these):
#   KATA_AUTOGRADER_ROOT   the folder laid out like /autograder (default /autograder)
#   KATA_AUTOGRADER_FLAGS  extra flags for the grader (default --require-sandbox: submissions
#                          must not read the solutions beside them)
#   KATA_HARNESS           the harness binary (default: the one setup.sh built)
set -uo pipefail
root=${KATA_AUTOGRADER_ROOT:-/autograder}
course="$root/source/course"
harness=${KATA_HARNESS:-$course/target/debug/harness}
flags=${KATA_AUTOGRADER_FLAGS---require-sandbox}
if [ -f "$HOME/.cargo/env" ]; then . "$HOME/.cargo/env"; fi
mkdir -p "$root/results"
# shellcheck disable=SC2086 # flags is a list of words
KATA_WORKSPACE="$course" "$harness" autograde "$root/submission" \
  --config "$root/source/kata-autograder.toml" --format gradescope -q $flags \
  > "$root/results/results.json"
status=$?
# 0 passed and 1 not passed are grades; 2 means the grader failed, and results.json then holds
# its message for the student (score 0).
[ "$status" -le 1 ] || exit "$status"
"#;

/// A seed nobody chose: the standard library's per-process random hasher keys.
pub fn random_seed() -> u64 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
    );
    h.finish()
}

/// The autograder's settings, as written into the zip.
pub fn config_text(seed: u64, exercises: &[String]) -> String {
    let mut text = format!(
        "# The Gradescope autograder's settings (harness autograde --config). Keep this zip\n\
         # private: the seed decides the hidden variants, and the course folder holds the\n\
         # solutions.\nhidden_seed = {seed}\n"
    );
    if !exercises.is_empty() {
        let list: Vec<String> = exercises.iter().map(|e| format!("{e:?}")).collect();
        text.push_str(&format!(
            "# The exercises this assignment grades (a missing one scores 0).\nexercises = [{}]\n",
            list.join(", ")
        ));
    }
    text
}

/// Writes the autograder zip for the workspace at `root` into `out`; returns the file count.
pub fn write(root: &Path, out: &Path, seed: u64, exercises: &[String]) -> anyhow::Result<usize> {
    let course = crate::course::Course::load()?;
    for id in exercises {
        course.exercise(id)?;
    }
    let files = super::files(root, Edition::Gradescope)?;
    let mut zip = ZipWriter::default();
    zip.add("setup.sh", SETUP_SH.as_bytes(), 0o755)?;
    zip.add("run_autograder", RUN_AUTOGRADER.as_bytes(), 0o755)?;
    zip.add(CONFIG, config_text(seed, exercises).as_bytes(), 0o600)?;
    for file in &files {
        zip.add(&format!("{COURSE}/{}", file.path), &file.bytes, file.mode)?;
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(out, zip.finish()).with_context(|| format!("writing {}", out.display()))?;
    Ok(files.len() + 3)
}
