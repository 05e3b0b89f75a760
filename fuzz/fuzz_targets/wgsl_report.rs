//! WGSL bytes -> naga parse and validate -> diagnostics -> the report in every format.
//!
//! The first byte picks the exercise's shader (so every exercise's entry-point rules are
//! reached); the rest is the file. A panic, an abort, a hang or a broken promise of the report
//! (`kata_plan::shader_report::broken_promise`) is a finding.

#![no_main]

use kata_course::course::Course;
use kata_plan::shader_report::{broken_promise, check_and_render, shader_exercises};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

static COURSE: OnceLock<Course> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let course = COURSE.get_or_init(|| Course::load().expect("the compiled-in course loads"));
    let shaders = shader_exercises(course);
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let (exercise, file) = &shaders[pick as usize % shaders.len()];
    let out = check_and_render(exercise, file, bytes);
    if let Some(broken) = broken_promise(&out) {
        panic!("{broken}\n{}", out.rendered[0]);
    }
});
