//! Compiles a copy of the course into the course model: every `*.toml` of the workspace's
//! `harness/course/` but `course.toml` becomes an entry of `EXERCISE_FILES` (see
//! `src/course.rs`), in course order.
//! The harness reads the graded workspace's `harness/course/` at run time (so that adding an
//! exercise needs its course file and no rebuild); this copy is the fallback where a workspace
//! has no such folder.

use std::path::Path;

fn main() {
    let dir = Path::new(&std::env::var("CARGO_MANIFEST_DIR").expect("set by cargo"))
        .join("../../harness/course");
    // A directory: cargo re-runs this script when any file in it is added, removed or changed.
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut files: Vec<(String, String)> = std::fs::read_dir(&dir)
        .expect("harness/course/ exists")
        .flatten()
        .filter_map(|entry| {
            let name = entry.file_name().to_string_lossy().into_owned();
            let is_exercise = name.ends_with(".toml") && name != "course.toml";
            is_exercise.then(|| (name, entry.path().display().to_string()))
        })
        .collect();
    // Course order: by the number in the name (ex2 before ex10), then by name.
    let number = |name: &str| -> u64 {
        let digits: String = name.chars().filter(char::is_ascii_digit).collect();
        digits.parse().unwrap_or(u64::MAX)
    };
    files.sort_by(|(a, _), (b, _)| number(a).cmp(&number(b)).then(a.cmp(b)));
    let mut out = String::from(
        "/// Every exercise's course file, in course order: (file name, contents).\n\
         const EXERCISE_FILES: &[(&str, &str)] = &[\n",
    );
    for (name, path) in &files {
        out.push_str(&format!("    ({name:?}, include_str!({path:?})),\n"));
    }
    out.push_str("];\n");
    let target =
        Path::new(&std::env::var("OUT_DIR").expect("set by cargo")).join("course_files.rs");
    std::fs::write(target, out).expect("writing course_files.rs");
}
