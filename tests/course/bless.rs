//! `harness bless`: what would change is shown first (per reference and as a diff report), and
//! nothing is written without `--yes` (stdin is no terminal here, so there is no prompt).
//! The changed-reference cases run in a scratch workspace whose `reference/` is a copy and
//! whose other folders link to this one (so builds are shared), via `KATA_WORKSPACE`.

use crate::support::{harness_with_env, root};
use std::path::{Path, PathBuf};

/// A workspace sharing everything with this one but `reference/`, which is a copy.
pub fn scratch_workspace(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join("shader-kata-workspaces")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let real = root();
    for entry in [
        "Cargo.toml",
        "Cargo.lock",
        "crates",
        "headless",
        "harness",
        "exercises",
        "solutions",
        "shaders",
        "target",
    ] {
        std::os::unix::fs::symlink(real.join(entry), dir.join(entry)).unwrap();
    }
    copy_dir(&real.join("reference"), &dir.join("reference"));
    dir
}

/// Copies a folder tree.
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            copy_dir(&path, &to.join(entry.file_name()));
        } else {
            std::fs::copy(&path, to.join(entry.file_name())).unwrap();
        }
    }
}

fn bless(workspace: &Path, extra: &[&str]) -> crate::support::Run {
    let mut args = vec!["bless", "ex1", "-q"];
    args.extend(extra);
    harness_with_env(&args, &[("KATA_WORKSPACE", workspace.to_str().unwrap())])
}

#[test]
fn an_unchanged_reference_is_reported_and_nothing_is_written() {
    let reference = root().join("reference");
    let before = (
        std::fs::read(reference.join("ex1/clear.png")).unwrap(),
        std::fs::read(reference.join("manifest.json")).unwrap(),
    );
    let run = bless(&root(), &[]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(run.stdout().contains("reference/ex1/clear.png  unchanged"));
    assert!(
        run.stdout().contains("nothing to write"),
        "{}",
        run.explain()
    );
    let after = (
        std::fs::read(reference.join("ex1/clear.png")).unwrap(),
        std::fs::read(reference.join("manifest.json")).unwrap(),
    );
    assert!(
        before == after,
        "bless wrote reference/ with nothing to change"
    );
}

#[test]
fn a_changed_reference_is_shown_and_written_only_with_yes() {
    let workspace = scratch_workspace("bless-changed");
    let clear = workspace.join("reference/ex1/clear.png");
    // Another exercise's image where ex1's reference belongs: what a bad bless would leave.
    std::fs::copy(root().join("reference/ex2/triangle.png"), &clear).unwrap();
    let tampered = std::fs::read(&clear).unwrap();

    let run = bless(&workspace, &[]);
    assert_eq!(run.code(), 1, "refused without --yes: {}", run.explain());
    let out = run.stdout();
    assert!(
        out.contains("reference/ex1/clear.png  changed (SSIM 0.") && out.contains("pixels differ"),
        "{out}"
    );
    assert!(out.contains("rerun with --yes"), "{out}");
    let report = out
        .lines()
        .find_map(|l| l.strip_prefix("report: "))
        .unwrap_or_else(|| panic!("no report: {out}"));
    let html = std::fs::read_to_string(report).unwrap();
    assert!(
        html.contains("committed reference")
            && html.contains("SSIM against the committed reference")
    );
    assert_eq!(std::fs::read(&clear).unwrap(), tampered, "nothing written");

    let run = bless(&workspace, &["--yes"]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(
        run.stdout().contains("wrote 1 reference(s)"),
        "{}",
        run.explain()
    );
    assert_eq!(
        std::fs::read(&clear).unwrap(),
        std::fs::read(root().join("reference/ex1/clear.png")).unwrap(),
        "the solution's render is the committed reference again"
    );
}

#[test]
fn a_solution_that_does_not_build_is_refused_in_the_words_of_check() {
    let workspace = scratch_workspace("bless-broken");
    // This workspace's own solutions, one of them broken; the rest still link to this one.
    let solutions = workspace.join("solutions");
    std::fs::remove_file(&solutions).unwrap();
    copy_dir(&root().join("solutions"), &solutions);
    let main = solutions.join("ex1/src/main.rs");
    let mut text = std::fs::read_to_string(&main).unwrap();
    text.push_str("\nfn broken() -> u32 {\n    \"not a number\"\n}\n");
    std::fs::write(&main, text).unwrap();
    let before = std::fs::read(workspace.join("reference/manifest.json")).unwrap();

    let env = [("KATA_WORKSPACE", workspace.to_str().unwrap())];
    let checked = harness_with_env(
        &["check", "ex1", "--solution", "--format", "json", "-q"],
        &env,
    );
    assert_eq!(checked.code(), 1, "{}", checked.explain());
    let build = crate::support::check(&checked.json(), "build")["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        build.starts_with("The Rust code does not compile: "),
        "{build}"
    );

    // One build-and-run path (engine.rs): bless stops at the same stage, with check's message.
    let run = bless(&workspace, &["--yes"]);
    assert_eq!(run.code(), 2, "a harness failure: {}", run.explain());
    let stderr = String::from_utf8_lossy(&run.output.stderr).into_owned();
    assert!(
        stderr.contains(&format!("cannot bless ex1: {build}")),
        "bless gives check's reason ({build}): {}",
        run.explain()
    );
    assert_eq!(
        std::fs::read(workspace.join("reference/manifest.json")).unwrap(),
        before,
        "nothing written"
    );
}

#[test]
fn bless_shows_each_scenes_margin_and_warns_of_a_pass_mark_too_close() {
    // Exercise 2 with its pass mark lowered to 0.6: nothing drawn scores about 0.57 there.
    let workspace = crate::new_exercise::scratch_course("bless-margin");
    let course = workspace.join("harness/course/ex2.toml");
    let text = std::fs::read_to_string(&course).unwrap();
    assert!(text.contains("min_ssim = 0.95"));
    std::fs::write(&course, text.replace("min_ssim = 0.95", "min_ssim = 0.6")).unwrap();
    let env = [("KATA_WORKSPACE", workspace.to_str().unwrap())];
    // The scratch course's references made on this machine first (they are a copy): lavapipe
    // is compiled for the CPU it runs on, and a 256-bit llvmpipe on an AVX2 EPYC draws ex2's
    // triangle with 196 edge pixels unlike the committed ones (SSIM 0.99998), which bless
    // rightly calls a change. What follows is about margins, not about this machine's
    // rasteriser.
    let run = harness_with_env(&["bless", "ex2", "--yes", "-q"], &env);
    assert_eq!(run.code(), 0, "{}", run.explain());

    // A pass mark decides no reference: nothing to write, and the margin is shown.
    let run = harness_with_env(&["bless", "ex2", "-q"], &env);
    assert_eq!(run.code(), 0, "{}", run.explain());
    let out = run.stdout();
    let line = out
        .lines()
        .find(|l| l.starts_with("margin of ex2/triangle (pass mark 0.60): blank 0.5"))
        .unwrap_or_else(|| panic!("no margin line: {out}"));
    for wrong in ["mean colour 0.", "mirrored 0.", "shifted 4 px 0."] {
        assert!(line.contains(wrong), "{line}");
    }
    assert!(
        out.contains("warning: ex2/triangle: the blank image scores 0.5")
            && out.contains("is within 0.05 of it"),
        "{out}"
    );

    // The course's own pass mark: the same margin, no warning.
    std::fs::write(&course, &text).unwrap();
    let run = harness_with_env(&["bless", "ex2", "-q"], &env);
    assert_eq!(run.code(), 0, "{}", run.explain());
    let out = run.stdout();
    assert!(
        out.contains("margin of ex2/triangle (pass mark 0.95): blank 0.5"),
        "{out}"
    );
    assert!(!out.contains("warning:"), "{out}");
    let _ = std::fs::remove_dir_all(&workspace);
}
