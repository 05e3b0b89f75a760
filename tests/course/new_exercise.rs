//! The course is data read at run time: an exercise of an existing kind is added with its own
//! files only (a course file, a stub, a solution), no Rust and no rebuild of the harness. A
//! scratch course gets an `ex99` (an id no real course is likely to hold; the test checks that
//! it is free before it writes anything) of Exercise 2's kind (`new_exercise/ex99.toml`; its solution is
//! ex2's with other vertex colours), and this harness binary blesses it and grades its solution
//! and a wrong submission there, through `KATA_WORKSPACE`.

use crate::bless::copy_dir;
use crate::support::{check, copy_tree, harness_with_env, root};
use std::path::{Path, PathBuf};

/// A scratch course: `harness/course/` and `reference/` are copies (a test may add or edit
/// course files and bless), everything else links to this workspace, `target/` included, so
/// wgpu and the framework are never rebuilt. `solutions/` and `exercises/` are folders of
/// links, so that a test may add an exercise's own.
pub fn scratch_course(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join("shader-kata-workspaces")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("harness")).unwrap();
    let real = root();
    for entry in [
        "Cargo.toml",
        "Cargo.lock",
        "crates",
        "headless",
        "shaders",
        "target",
    ] {
        std::os::unix::fs::symlink(real.join(entry), dir.join(entry)).unwrap();
    }
    for folder in ["exercises", "solutions"] {
        std::fs::create_dir_all(dir.join(folder)).unwrap();
        for entry in std::fs::read_dir(real.join(folder)).unwrap().flatten() {
            std::os::unix::fs::symlink(entry.path(), dir.join(folder).join(entry.file_name()))
                .unwrap();
        }
    }
    copy_dir(&real.join("harness/course"), &dir.join("harness/course"));
    copy_dir(&real.join("reference"), &dir.join("reference"));
    dir
}

/// Copies an exercise folder (`src/` and its shaders) from `from` to `to`, replacing text in
/// its files; every `find` must be there, so a changed ex2 cannot silently stop the test.
/// `to` must not exist yet: the scratch course's `exercises/` and `solutions/` hold links into
/// the real workspace, and a write through one of them would overwrite an instructor's files.
fn derive(from: &Path, to: &Path, edits: &[(&str, &str, &str)]) {
    assert!(
        std::fs::symlink_metadata(to).is_err(),
        "{} exists (a link into the real workspace?): refusing to write there",
        to.display()
    );
    std::fs::create_dir_all(to).unwrap();
    copy_tree(from, to);
    for (file, find, replace) in edits {
        let path = to.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(find), "{}: no {find:?}", path.display());
        std::fs::write(&path, text.replace(find, replace)).unwrap();
    }
}

/// Exercise 99's solution: Exercise 2's triangle in red, yellow and blue (yellow and blue, so
/// that exchanging the bottom colours is no channel permutation of the image).
const EX99_COLOURS: &[(&str, &str, &str)] = &[
    (
        "src/main.rs",
        "color: [0.0, 1.0, 0.0] }, // bottom-left — green",
        "color: [1.0, 1.0, 0.0] }, // bottom-left — yellow",
    ),
    ("src/main.rs", "check ex2", "check ex99"),
];

/// A wrong submission: the gradient reversed left to right (the bottom corners' colours
/// exchanged), which Exercise 2's course file would answer with a hint about `VERTICES`.
const EX99_REVERSED: &[(&str, &str, &str)] = &[
    (
        "src/main.rs",
        "[1.0, 1.0, 0.0] }, // bottom-left",
        "[0.0, 0.0, 1.0] }, // bottom-left",
    ),
    (
        "src/main.rs",
        "[0.0, 0.0, 1.0] }, // bottom-right",
        "[1.0, 1.0, 0.0] }, // bottom-right",
    ),
];

#[test]
fn a_new_exercise_needs_only_its_own_files() {
    let started = std::time::Instant::now();
    let workspace = scratch_course("new-exercise");
    let real = root();
    // The real course must not hold the scratch exercise: its folders would be linked into the
    // scratch course, and `derive` would refuse them.
    assert!(
        harness::course::Course::load()
            .unwrap()
            .exercise("ex99")
            .is_err(),
        "the real course has an ex99: give this test's exercise another id"
    );
    std::fs::copy(
        real.join("tests/course/new_exercise/ex99.toml"),
        workspace.join("harness/course/ex99.toml"),
    )
    .unwrap();
    let solution = workspace.join("solutions/ex99");
    derive(&real.join("solutions/ex2"), &solution, EX99_COLOURS);
    derive(
        &real.join("exercises/ex2"),
        &workspace.join("exercises/ex99"),
        &[
            ("src/main.rs", "ex2", "ex99"),
            ("shader.wgsl", "TODO(ex2)", "TODO(ex99)"),
        ],
    );
    let wrong = workspace.join("submissions/reversed");
    derive(&solution, &wrong, EX99_REVERSED);
    let env = [("KATA_WORKSPACE", workspace.to_str().unwrap())];

    // The course is the scratch one: ex99 is listed, and the real course does not have it.
    let list = harness_with_env(&["list"], &env);
    assert!(
        list.stdout()
            .contains("Draw a triangle in red, yellow and blue"),
        "{}",
        list.explain()
    );

    let bless = harness_with_env(&["bless", "ex99", "--yes", "-q"], &env);
    assert_eq!(bless.code(), 0, "{}", bless.explain());
    let out = bless.stdout();
    assert!(out.contains("reference/ex99/triangle.png  new"), "{out}");
    assert!(
        out.contains("margin of ex99/triangle (pass mark 0.95)"),
        "{out}"
    );
    assert!(workspace.join("reference/ex99/triangle.png").is_file());

    let passed = harness_with_env(
        &["check", "ex99", "--solution", "--format", "json", "-q"],
        &env,
    );
    assert_eq!(passed.code(), 0, "{}", passed.explain());
    let report = passed.json();
    assert_eq!(report["passed"], true, "{}", passed.explain());
    assert_eq!(report["exercise"], "ex99");

    let failed = harness_with_env(
        &[
            "check",
            "ex99",
            "--submission",
            wrong.to_str().unwrap(),
            "--format",
            "json",
            "-q",
        ],
        &env,
    );
    assert_eq!(failed.code(), 1, "{}", failed.explain());
    let report = failed.json();
    let scene = check(&report, "scene:triangle");
    assert_eq!(scene["passed"], false, "{}", failed.explain());
    assert_eq!(scene["diagnosis"], "mirrored", "{}", failed.explain());
    // Its feedback names no other exercise's code: the hint is the generic one, since ex8's
    // course file gives none of its own.
    let words = format!("{} {}", scene["message"], scene["hints"]);
    for other in ["VERTICES", "in.color", "ex2", "Exercise 2"] {
        assert!(!words.contains(other), "names {other}: {words}");
    }
    assert!(words.contains("the vertex data"), "{words}");
    eprintln!(
        "new exercise: listed, blessed and graded twice in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&workspace);
}
