//! Every finding of the fuzz target (`fuzz/regressions/NAME`, the input that broke it) and
//! every seed of its corpus, replayed through the same path the target drives
//! (`harness::shader_report`): it must not panic and must keep the report's promises.

use harness::course::Course;
use harness::shader_report::{broken_promise, check_and_render, shader_exercises};
use std::path::Path;

fn replay(folder: &str) -> usize {
    let course = Course::load().unwrap();
    let shaders = shader_exercises(&course);
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(folder);
    let mut count = 0;
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && p.extension().is_none_or(|e| e != "md"))
        .collect();
    entries.sort();
    for path in entries {
        let data = std::fs::read(&path).unwrap();
        let Some((&pick, bytes)) = data.split_first() else {
            continue;
        };
        let (exercise, file) = &shaders[pick as usize % shaders.len()];
        let out = check_and_render(exercise, file, bytes);
        if let Some(broken) = broken_promise(&out) {
            panic!("{}: {broken}\n{}", path.display(), out.rendered[0]);
        }
        count += 1;
    }
    count
}

#[test]
fn fuzz_findings_stay_fixed() {
    replay("fuzz/regressions");
}

#[test]
fn the_seed_corpus_keeps_the_report_promises() {
    assert!(replay("fuzz/corpus/wgsl_report") >= 10);
}
