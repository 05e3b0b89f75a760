//! `publish`: the course in editions. `publish student OUT` writes a student's repository (no
//! solutions, no fixtures, no instructor-only tests); `publish gradescope OUT.zip` writes a
//! Gradescope autograder that holds the solutions and grades hidden variants. What each edition
//! holds is decided in one place, [`rules`].

pub mod autograde;
pub mod edition_check;
pub mod gradescope;
pub mod rules;
pub mod student;
pub mod zip;

use rules::Edition;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::SystemTime;

/// `harness publish …`.
#[derive(clap::Subcommand, Debug)]
pub enum PublishCommand {
    /// Write the student edition: a repository for students, without solutions/ or fixtures.
    Student {
        /// The folder to write (must not exist, or be empty).
        out: PathBuf,
    },
    /// Write a Gradescope autograder zip (setup.sh, run_autograder, the course with its
    /// solutions, and the hidden seed in kata-autograder.toml).
    Gradescope {
        /// The zip file to write.
        out: PathBuf,
        /// The seed of the hidden variants the autograder grades (default: a new random one).
        #[arg(long, env = crate::hidden::SEED_ENV, value_name = "S")]
        hidden_seed: Option<u64>,
        /// Grade only these exercises (default: every exercise found in the submission).
        #[arg(long, value_delimiter = ',', value_name = "EX")]
        exercises: Vec<String>,
    },
}

/// Runs `publish`.
pub fn run(command: &PublishCommand) -> ExitCode {
    let workspace = crate::workspace::Workspace::locate();
    let result = match command {
        PublishCommand::Student { out } => student::write(&workspace.root, out).map(|n| {
            println!(
                "wrote the student edition ({n} files) to {}: push it as the template of the \
                 Classroom assignment",
                out.display()
            );
        }),
        PublishCommand::Gradescope {
            out,
            hidden_seed,
            exercises,
        } => {
            let seed = hidden_seed.unwrap_or_else(gradescope::random_seed);
            gradescope::write(&workspace.root, out, seed, exercises).map(|n| {
                println!(
                    "wrote the Gradescope autograder ({n} files) to {}{}: upload it as the \
                     assignment's autograder (Ubuntu base image)",
                    out.display(),
                    if hidden_seed.is_none() {
                        "; a new hidden seed was drawn into its kata-autograder.toml"
                    } else {
                        ""
                    }
                );
            })
        }
    };
    match result {
        Ok(()) => ExitCode::from(super::PASSED),
        Err(e) => super::harness_failure(&e, crate::render::Format::Text),
    }
}

/// One file of an edition.
#[derive(Debug)]
pub struct EditionFile {
    /// `/`-separated path inside the edition.
    pub path: String,
    pub bytes: Vec<u8>,
    /// Unix permission bits.
    pub mode: u32,
    /// The workspace file's modification time (kept, so that cargo finds a build of an
    /// unchanged file fresh), `None` for generated files.
    pub modified: Option<SystemTime>,
}

/// Every file of `edition`, derived from the workspace at `root` by [`rules`], sorted by path.
pub fn files(root: &Path, edition: Edition) -> anyhow::Result<Vec<EditionFile>> {
    let ignored = rules::root_ignores(root);
    let test_only = rules::test_only_paths(root);
    let mut names: Vec<_> = std::fs::read_dir(root)?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut out = Vec::new();
    for name in names {
        if rules::top_level(&name, &ignored, edition)? {
            walk(root, &name, edition, &test_only, &mut out)?;
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

fn walk(
    root: &Path,
    relative: &str,
    edition: Edition,
    test_only: &[String],
    out: &mut Vec<EditionFile>,
) -> anyhow::Result<()> {
    use anyhow::Context;
    use std::os::unix::fs::PermissionsExt;
    if rules::excluded(relative, edition, test_only) {
        return Ok(());
    }
    let path = root.join(relative);
    let meta = std::fs::symlink_metadata(&path)?;
    if meta.file_type().is_symlink() {
        anyhow::bail!("{relative} is a symbolic link: editions hold plain files only");
    }
    if meta.is_dir() {
        let mut names: Vec<_> = std::fs::read_dir(&path)?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !rules::is_build_output(n))
            .collect();
        names.sort();
        for name in names {
            walk(root, &format!("{relative}/{name}"), edition, test_only, out)?;
        }
        return Ok(());
    }
    let bytes = std::fs::read(&path).with_context(|| format!("reading {relative}"))?;
    let (bytes, modified) = match rules::rewrite(root, relative, &bytes, edition)? {
        Some(new) => (new, None),
        None => (bytes, meta.modified().ok()),
    };
    out.push(EditionFile {
        path: relative.to_string(),
        bytes,
        mode: meta.permissions().mode() & 0o777,
        modified,
    });
    Ok(())
}
