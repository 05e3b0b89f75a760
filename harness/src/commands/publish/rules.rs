//! What each edition of the course holds: the one place that says it.
//!
//! An edition is derived from the workspace by three kinds of rule, applied in this order:
//!
//! 1. **Top-level entries** ([`TOP_LEVEL`]): every file and folder at the workspace root must be
//!    listed with the editions that take it. An entry the table does not list (a new crate, a
//!    new folder) makes `publish` refuse, naming it, so nothing reaches students by accident.
//!    Entries git ignores at the root (`/target`, `/.kata-state.json`, … in `.gitignore`) and
//!    `.git` are never taken.
//! 2. **Exclusions** ([`EXCLUDED`]): paths inside a taken folder that an edition leaves out
//!    (tests that read `solutions/`); in the student edition the grader's test-only modules
//!    and snapshots ([`test_only_paths`]); build output anywhere (`target/`, `*.snap.new`).
//! 3. **Rewrites** ([`rewrite`]): files whose edition differs from the workspace's copy (the
//!    workspace `Cargo.toml` without `solutions/*`, the lock without the solution packages,
//!    the harness manifest without the course-wide test target, the README for students).
//!    A rewrite that no longer finds what it edits is an error, never a silent copy.

use anyhow::{bail, Context};
use std::path::Path;

/// An edition of the course.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Edition {
    /// A student's repository: no solutions, no fixtures, no instructor-only tests.
    Student,
    /// The course inside a Gradescope autograder zip: with the solutions (hidden variants
    /// render them), without tests.
    Gradescope,
}

/// Which editions take a top-level entry.
#[derive(Debug, Clone, Copy)]
pub struct Takes {
    pub student: bool,
    pub gradescope: bool,
}

const BOTH: Takes = Takes {
    student: true,
    gradescope: true,
};
const STUDENT: Takes = Takes {
    student: true,
    gradescope: false,
};
const GRADESCOPE: Takes = Takes {
    student: false,
    gradescope: true,
};
const NEITHER: Takes = Takes {
    student: false,
    gradescope: false,
};

/// Every top-level entry of the workspace, with the editions that take it and why.
pub const TOP_LEVEL: &[(&str, Takes, &str)] = &[
    ("Cargo.toml", BOTH, "the workspace (rewritten for students)"),
    ("Cargo.lock", BOTH, "pins wgpu and every dependency"),
    ("README.md", BOTH, "rewritten for students"),
    (
        ".gitignore",
        BOTH,
        "keeps target/ and the kata state out of git",
    ),
    ("harness", BOTH, "the grader students run"),
    (
        "crates",
        BOTH,
        "the grader's crates by concern (the harness links them)",
    ),
    ("headless", BOTH, "the framework every exercise links"),
    ("shaders", BOTH, "the framework's WGSL"),
    ("exercises", BOTH, "the stubs"),
    ("reference", BOTH, "reference images and their manifest"),
    (
        ".github",
        STUDENT,
        "the Classroom workflow and its grading script",
    ),
    (
        "solutions",
        GRADESCOPE,
        "the instructor's solutions: hidden variants render them",
    ),
    (
        "ARCHITECTURE.md",
        GRADESCOPE,
        "how the grader works, solutions and hidden variants included",
    ),
    (
        "tests",
        NEITHER,
        "course-wide tests and fixtures: fixtures are edits of solutions",
    ),
    ("fuzz", NEITHER, "the grader's fuzz target"),
    (
        "docs",
        NEITHER,
        "instructor documents (batch grading, the trade-off report)",
    ),
    (".ci", NEITHER, "this repository's own CI"),
];

/// Paths (relative to the workspace, `/`-separated) an edition leaves out of a folder it takes:
/// a path equal to one of these or below it.
pub const EXCLUDED: &[(&str, Takes, &str)] = &[
    (
        "headless/tests/post_chain.rs",
        STUDENT,
        "renders with solutions/ex6",
    ),
    (
        "harness/tests/fuzz_regressions.rs",
        BOTH,
        "replays fuzz/, which no edition has",
    ),
    ("harness/tests", GRADESCOPE, "the grader's own tests"),
    ("crates/metric/tests", GRADESCOPE, "the metric's own tests"),
    ("headless/tests", GRADESCOPE, "the framework's own tests"),
];

/// The grader's sources whose unit tests the editions turn off (`[lib] test = false`, see
/// [`rewrite`]): the harness and its crates. Their test-only modules (`#[cfg(test)] mod
/// NAME;`) and insta `snapshots/` are left out of the student edition, as they embed solution
/// code (the WGSL tests hold the solutions' shaders) and nothing there compiles them.
pub const TESTS_OFF: &[&str] = &["harness/src", "crates"];

/// The files and folders of `#[cfg(test)] mod NAME;` modules and `snapshots/` folders under
/// [`TESTS_OFF`], as `/`-separated workspace paths.
pub fn test_only_paths(workspace_root: &Path) -> Vec<String> {
    fn visit(root: &Path, relative: &str, out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(root.join(relative)) else {
            return;
        };
        let mut entries: Vec<_> = entries.flatten().collect();
        entries.sort_by_key(|e| e.file_name());
        for entry in entries {
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = format!("{relative}/{name}");
            if entry.path().is_dir() {
                if name == "snapshots" {
                    out.push(path);
                } else {
                    visit(root, &path, out);
                }
            } else if let Some(stem) = name.strip_suffix(".rs") {
                let text = std::fs::read_to_string(entry.path()).unwrap_or_default();
                // Children of mod.rs, lib.rs, main.rs sit beside it; of foo.rs, in foo/.
                let dir = if matches!(stem, "mod" | "lib" | "main") {
                    relative.to_string()
                } else {
                    format!("{relative}/{stem}")
                };
                let mut lines = text.lines().map(str::trim);
                while let Some(line) = lines.next() {
                    if line == "#[cfg(test)]" {
                        if let Some(module) = lines
                            .next()
                            .and_then(|l| l.strip_prefix("mod "))
                            .and_then(|l| l.strip_suffix(';'))
                        {
                            out.push(format!("{dir}/{module}.rs"));
                            out.push(format!("{dir}/{module}"));
                        }
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for folder in TESTS_OFF {
        visit(workspace_root, folder, &mut out);
    }
    out
}

/// File names never taken anywhere: build output and local state.
pub fn is_build_output(name: &str) -> bool {
    name == "target" || name.ends_with(".snap.new") || name == ".kata-state.json"
}

impl Takes {
    pub fn by(&self, edition: Edition) -> bool {
        match edition {
            Edition::Student => self.student,
            Edition::Gradescope => self.gradescope,
        }
    }
}

/// Whether `edition` takes the top-level entry `name`: `Ok(None)` for an entry that is never
/// taken (git's own folder, git-ignored entries), an error for one the table does not list.
pub fn top_level(name: &str, ignored: &[String], edition: Edition) -> anyhow::Result<bool> {
    if name == ".git" || ignored.iter().any(|i| i == name) || is_build_output(name) {
        return Ok(false);
    }
    match TOP_LEVEL.iter().find(|(n, _, _)| *n == name) {
        Some((_, takes, _)) => Ok(takes.by(edition)),
        None => bail!(
            "`{name}` at the workspace root is in no edition's rules: add it to TOP_LEVEL in \
             harness/src/commands/publish/rules.rs, saying which editions take it"
        ),
    }
}

/// Whether `relative` is `path` or below it (both `/`-separated).
fn at_or_below(relative: &str, path: &str) -> bool {
    relative == path
        || relative
            .strip_prefix(path)
            .is_some_and(|rest| rest.starts_with('/'))
}

/// Whether `edition` leaves out `relative` (a `/`-separated workspace path); `test_only` is
/// [`test_only_paths`], which the student edition leaves out.
pub fn excluded(relative: &str, edition: Edition, test_only: &[String]) -> bool {
    EXCLUDED
        .iter()
        .any(|(path, takes, _)| takes.by(edition) && at_or_below(relative, path))
        || (edition == Edition::Student && test_only.iter().any(|p| at_or_below(relative, p)))
}

/// The top-level names `.gitignore` ignores at the root (`/name` or `/name/` lines).
pub fn root_ignores(workspace_root: &Path) -> Vec<String> {
    std::fs::read_to_string(workspace_root.join(".gitignore"))
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.trim().strip_prefix('/'))
        .map(|l| l.trim_end_matches('/').to_string())
        .filter(|l| !l.is_empty() && !l.contains('/') && !l.contains('*'))
        .collect()
}

/// The packages under `solutions/` (their `name`s), which the student lock leaves out.
fn solution_packages(workspace_root: &Path) -> anyhow::Result<Vec<String>> {
    let mut names = Vec::new();
    let Ok(entries) = std::fs::read_dir(workspace_root.join("solutions")) else {
        return Ok(names);
    };
    for entry in entries.flatten() {
        let manifest = entry.path().join("Cargo.toml");
        if let Ok(text) = std::fs::read_to_string(&manifest) {
            let value: toml::Value =
                toml::from_str(&text).with_context(|| format!("reading {}", manifest.display()))?;
            if let Some(name) = value
                .get("package")
                .and_then(|p| p.get("name"))
                .and_then(|n| n.as_str())
            {
                names.push(name.to_string());
            }
        }
    }
    Ok(names)
}

/// `text` with `find` replaced by `replace`, or an error naming the rule that no longer applies.
fn edit(text: &str, file: &str, find: &str, replace: &str) -> anyhow::Result<String> {
    if !text.contains(find) {
        bail!(
            "publish cannot rewrite {file}: it no longer contains {find:?}; update the rule in \
             harness/src/commands/publish/rules.rs"
        );
    }
    Ok(text.replacen(find, replace, 1))
}

/// The edition's content of `relative` when it differs from the workspace's (`None`: a copy).
pub fn rewrite(
    workspace_root: &Path,
    relative: &str,
    bytes: &[u8],
    edition: Edition,
) -> anyhow::Result<Option<Vec<u8>>> {
    let text = || String::from_utf8_lossy(bytes).into_owned();
    Ok(match (relative, edition) {
        ("Cargo.toml", Edition::Student) => Some(
            edit(
                &text(),
                relative,
                r#", "solutions/*"]"#,
                "]\n# The student edition of the course: the solutions stay with the instructor.",
            )?
            .into_bytes(),
        ),
        ("Cargo.lock", Edition::Student) => {
            let solutions = solution_packages(workspace_root)?;
            let text = text();
            let mut blocks = text.split("\n[[package]]\n");
            let mut out = blocks.next().unwrap_or_default().to_string();
            for block in blocks {
                let name = block
                    .lines()
                    .next()
                    .and_then(|l| l.strip_prefix("name = \""))
                    .and_then(|l| l.strip_suffix('"'))
                    .unwrap_or_default();
                if !solutions.iter().any(|s| s == name) {
                    out.push_str("\n[[package]]\n");
                    out.push_str(block);
                }
            }
            Some(out.into_bytes())
        }
        ("harness/Cargo.toml", _) => {
            let text = text();
            // The course-wide test target lives in tests/course/, which no edition has.
            let start = text
                .find("# The course-wide integration tests")
                .with_context(|| {
                    "publish cannot rewrite harness/Cargo.toml: the comment before the `course` \
                 test target moved; update harness/src/commands/publish/rules.rs"
                })?;
            let text = edit(
                &text[..start],
                relative,
                "doctest = false\n",
                "doctest = false\n# The grader's own unit tests read solutions/ and tests/fixtures/: \
                 they are the instructor's\n# (bench = false too: `--all-targets` would build them as benches).\ntest = false\nbench = false\n",
            )?;
            Some(text.trim_end().to_string().into_bytes()).map(|mut b| {
                b.push(b'\n');
                b
            })
        }
        (crate_manifest, _)
            if crate_manifest.starts_with("crates/")
                && crate_manifest.ends_with("/Cargo.toml")
                && crate_manifest.matches('/').count() == 2 =>
        {
            // As for the harness: a crate's unit tests are the instructor's.
            Some(
                edit(
                    &text(),
                    relative,
                    "doctest = false\n",
                    "doctest = false\n# The grader's unit tests are the instructor's (see harness/Cargo.toml).\ntest = false\nbench = false\n",
                )?
                .into_bytes(),
            )
        }
        ("README.md", Edition::Student) => Some(student_readme(&text())?.into_bytes()),
        _ => None,
    })
}

/// Sections of the README that are the instructor's.
const INSTRUCTOR_SECTIONS: &[&str] = &[
    "## For instructors",
    "## For CI",
    "## Untrusted submissions",
    "## How it works",
];

/// What the student README says about grading instead.
const STUDENT_GRADING: &str = "## Grading

Every push to your repository is graded by GitHub Classroom
([.github/workflows/classroom.yml](.github/workflows/classroom.yml)): the same checks as
`cargo run -p harness -- check --all`, on the scenes you can see. Your instructor's autograder
also grades hidden variants (other sizes and times) of each scene, so that only code that really
draws the scene passes: write the exercise, not the picture. This repository has no solutions;
`check` grades your `exercises/` and any folder laid out like one (`--submission DIR`).
";

/// The README without the instructor's sections, with [`STUDENT_GRADING`] in their place.
fn student_readme(readme: &str) -> anyhow::Result<String> {
    let mut out = String::new();
    let mut skipping = false;
    let mut found = 0;
    for line in readme.split_inclusive('\n') {
        if line.starts_with("## ") {
            skipping = INSTRUCTOR_SECTIONS.contains(&line.trim_end());
            if skipping {
                found += 1;
                if found == 1 {
                    out.push_str(STUDENT_GRADING);
                    out.push('\n');
                }
            }
        }
        if !skipping {
            out.push_str(line);
        }
    }
    if found == 0 {
        bail!(
            "publish cannot rewrite README.md: none of its sections {INSTRUCTOR_SECTIONS:?} is \
             there; update harness/src/commands/publish/rules.rs"
        );
    }
    Ok(out.trim_end().to_string() + "\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exclusions_match_whole_path_components() {
        let none = &[];
        assert!(excluded("harness/tests", Edition::Gradescope, none));
        assert!(excluded(
            "harness/tests/ssim_agreement.rs",
            Edition::Gradescope,
            none
        ));
        assert!(!excluded("harness/tests_x", Edition::Gradescope, none));
        assert!(!excluded(
            "harness/tests/ssim_agreement.rs",
            Edition::Student,
            none
        ));
        assert!(excluded(
            "headless/tests/post_chain.rs",
            Edition::Student,
            none
        ));
    }

    #[test]
    fn the_graders_test_only_modules_are_found() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let paths = test_only_paths(&root);
        for expected in [
            "crates/wgsl/src/tests",
            "crates/wgsl/src/tests/snapshots",
            "crates/plan/src/interface/tests.rs",
            "crates/engine/src/gpu_errors/cases.rs",
            "crates/report/src/render/test_reports.rs",
            "crates/report/src/render/snapshots",
        ] {
            assert!(paths.iter().any(|p| p == expected), "{expected}: {paths:?}");
        }
        assert!(excluded(
            "crates/wgsl/src/tests/mod.rs",
            Edition::Student,
            &paths
        ));
        assert!(!excluded(
            "crates/wgsl/src/tests/mod.rs",
            Edition::Gradescope,
            &paths
        ));
        assert!(!excluded(
            "crates/wgsl/src/lib.rs",
            Edition::Student,
            &paths
        ));
    }

    #[test]
    fn an_unlisted_top_level_entry_is_refused() {
        let e = top_level("newcrate", &[], Edition::Student).unwrap_err();
        assert!(e.to_string().contains("TOP_LEVEL"), "{e}");
        assert!(!top_level("solutions", &[], Edition::Student).unwrap());
        assert!(top_level("solutions", &[], Edition::Gradescope).unwrap());
        assert!(!top_level("target", &[], Edition::Gradescope).unwrap());
    }

    #[test]
    fn the_student_readme_keeps_the_students_part_only() {
        let readme =
            "# k\n\n## For students\nwork\n\n## For instructors\nsecret\n\n## For CI\nseed\n";
        let out = student_readme(readme).unwrap();
        assert!(out.contains("## For students\nwork"));
        assert!(out.contains("## Grading"));
        assert!(!out.contains("secret") && !out.contains("seed\n"), "{out}");
    }
}
