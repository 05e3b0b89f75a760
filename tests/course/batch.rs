//! Batch grading: a small class graded at once, summaries in CSV and JSON, and shards that
//! merge back into the whole.

use crate::support::{harness, materialise};
use harness::summary::Summary;
use std::path::PathBuf;

fn class() -> Vec<PathBuf> {
    [
        "index_buffer",
        "channels_swapped",
        "culled",
        "wgsl_syntax_error",
    ]
    .iter()
    .map(|name| materialise("ex2", name).0)
    .collect()
}

fn grade(dirs: &[PathBuf], extra: &[&str], out: &std::path::Path) -> crate::support::Run {
    let mut args = vec!["grade", "ex2"];
    let dirs: Vec<&str> = dirs.iter().map(|d| d.to_str().unwrap()).collect();
    args.extend(dirs);
    args.extend(["--summary", out.to_str().unwrap()]);
    args.extend(extra);
    harness(&args)
}

#[test]
fn a_class_is_graded_with_one_row_per_submission_and_check() {
    let dirs = class();
    let out = std::env::temp_dir().join("shader-kata-batch/whole");
    let _ = std::fs::remove_dir_all(&out);
    let run = grade(&dirs, &["--jobs", "2"], &out);
    assert_eq!(run.code(), 1, "one not passed makes 1: {}", run.explain());
    let summary = Summary::read(&out.join("summary.json")).unwrap();
    assert_eq!(summary.submissions.len(), 4);
    let passed: Vec<bool> = summary.submissions.iter().map(|s| s.passed).collect();
    // Sorted by folder: channels_swapped, culled, index_buffer, wgsl_syntax_error.
    assert_eq!(passed, [false, false, true, false]);
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let rows: usize = summary.submissions.iter().map(|s| s.checks.len()).sum();
    assert_eq!(csv.lines().count(), rows + 1, "{csv}");
    assert!(
        csv.contains(",scene:triangle,fail,0,10,channels_swapped,false"),
        "{csv}"
    );
    assert_eq!(std::fs::read_dir(out.join("reports")).unwrap().count(), 4);
}

#[test]
fn shards_split_the_class_and_merge_back() {
    let dirs = class();
    let base = std::env::temp_dir().join("shader-kata-batch/shards");
    let _ = std::fs::remove_dir_all(&base);
    let mut parts = Vec::new();
    for shard in ["1/2", "2/2"] {
        let out = base.join(shard.replace('/', "-of-"));
        let run = grade(&dirs, &["--shard", shard], &out);
        assert!(run.code() <= 1, "{}", run.explain());
        parts.push(out.join("summary.json"));
    }
    let sizes: Vec<usize> = parts
        .iter()
        .map(|p| Summary::read(p).unwrap().submissions.len())
        .collect();
    assert_eq!(sizes, [2, 2]);
    let merged_dir = base.join("merged");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    args.extend(["--summary", merged_dir.to_str().unwrap()]);
    let run = harness(&args);
    assert_eq!(run.code(), 0, "{}", run.explain());
    let merged = Summary::read(&merged_dir.join("summary.json")).unwrap();
    assert_eq!(merged.shards, ["1/2", "2/2"]);
    let mut names: Vec<String> = merged
        .submissions
        .iter()
        .map(|s| s.submission.clone())
        .collect();
    let mut expected: Vec<String> = dirs
        .iter()
        .map(|d| d.to_string_lossy().into_owned())
        .collect();
    names.sort();
    expected.sort();
    assert_eq!(names, expected);
}
