//! `harness dev check`: the course as shipped is sound, and each static check fails on a
//! course with the defect it looks for (in a scratch copy of exercises/, solutions/ and
//! reference/, via `KATA_WORKSPACE`). The grading half (stubs fail, solutions pass) runs in
//! `.ci/run` as `harness dev check`; its judgements are unit-tested in `commands/dev/grading.rs`.

use crate::bless::copy_dir;
use crate::support::{harness, harness_with_env, root};

#[test]
fn the_course_as_shipped_passes_the_static_checks() {
    let run = harness(&["dev", "check", "--no-grading"]);
    assert_eq!(run.code(), 0, "{}", run.explain());
    assert!(
        run.stdout().contains("the course is sound"),
        "{}",
        run.explain()
    );
}

#[test]
fn each_defect_of_a_course_is_found_with_its_path() {
    let dir = std::env::temp_dir()
        .join("shader-kata-workspaces")
        .join("dev-defects");
    let _ = std::fs::remove_dir_all(&dir);
    for folder in ["exercises", "solutions", "reference"] {
        copy_dir(&root().join(folder), &dir.join(folder));
    }
    let edit = |path: &str, find: &str, replace: &str| {
        let path = dir.join(path);
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains(find), "{}: no {find:?}", path.display());
        std::fs::write(&path, text.replacen(find, replace, 1)).unwrap();
    };
    // Stray files, in an exercise, in reference/, and a folder for no exercise.
    std::fs::write(dir.join("exercises/ex2/notes.txt"), "mine").unwrap();
    std::fs::write(dir.join("reference/ex2/old.png"), "x").unwrap();
    std::fs::create_dir_all(dir.join("solutions/ex99/src")).unwrap();
    // A tampered reference.
    let triangle = dir.join("reference/ex2/triangle.png");
    let mut bytes = std::fs::read(&triangle).unwrap();
    bytes.push(0);
    std::fs::write(&triangle, bytes).unwrap();
    // A stub edited outside its solution's regions.
    edit(
        "exercises/ex3/src/main.rs",
        "use headless::{",
        "use headless::{Exercise as _, ",
    );
    // A stub whose TODOs were renamed.
    edit("exercises/ex1/src/main.rs", "TODO(ex1)", "NOTE(ex1)");
    // A declared shader missing from a stub, and a reference the manifest does not list.
    std::fs::remove_file(dir.join("exercises/ex5/render.wgsl")).unwrap();
    edit(
        "reference/manifest.json",
        "\"ex3/t4.png\"",
        "\"ex3/t4-renamed.png\"",
    );
    // A misplaced marker in a solution.
    let shader = dir.join("solutions/ex2/shader.wgsl");
    let text = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(&shader, format!("{text}// kata:solution begin\n")).unwrap();

    let run = harness_with_env(
        &["dev", "check", "--no-grading"],
        &[("KATA_WORKSPACE", dir.to_str().unwrap())],
    );
    assert_eq!(run.code(), 1, "{}", run.explain());
    let out = run.stdout();
    for expected in [
        "[stray] exercises/ex2/notes.txt: is not part of the exercise",
        "[stray] reference/ex2/old.png: is no reference",
        "[stray] solutions/ex99/: is not an exercise",
        "[manifest] reference/ex2/triangle.png: does not hash to the manifest's sha256",
        "[drift] solutions/ex3/src/main.rs:",
        "`use headless::{Exercise as _, ",
        "[todo] exercises/ex1/src/main.rs: has no `TODO(ex1)` comment",
        "[drift] solutions/ex2/shader.wgsl:",
        "has no `// kata:solution end`",
        "[layout] exercises/ex5/render.wgsl: is missing",
        "[manifest] reference/ex3/t4.png: is not in reference/manifest.json",
        "lists ex3/t4-renamed.png, which is no image-graded scene",
    ] {
        assert!(out.contains(expected), "missing {expected:?} in:\n{out}");
    }
    assert!(out.contains("problem(s) in the course"), "{out}");
}
