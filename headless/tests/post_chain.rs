//! The post-processing framework on lavapipe: it builds only the passes a chain declares, and
//! runs them with the solution's shaders.

use headless::post::{Chain, Tally};
use headless::protocol::TargetFormat;
use headless::{AdapterChoice, Gpu, Target};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Lavapipe with the solution's bloom.wgsl, and every wgpu validation error collected.
fn gpu() -> (Gpu, Arc<Mutex<Vec<String>>>) {
    let solution = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../solutions/ex6");
    let gpu = Gpu::new(&AdapterChoice::Lavapipe, solution).expect("lavapipe");
    let errors = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&errors);
    gpu.device.on_uncaptured_error(Box::new(move |e| {
        eprintln!("wgpu: {e}");
        sink.lock().unwrap().push(e.to_string())
    }));
    (gpu, errors)
}

fn chain(passes: &[&str]) -> Vec<String> {
    passes.iter().map(|p| p.to_string()).collect()
}

fn run(passes: &[&str]) -> (Tally, Vec<String>, Vec<String>) {
    let (gpu, errors) = gpu();
    let target = Target::new(&gpu.device, 128, 96, TargetFormat::Rgba8Unorm);
    let mut built = Chain::new(&gpu, &chain(passes), 128, 96, target.format).unwrap();
    let stages = built.run(&gpu, &target, None).unwrap();
    gpu.device.poll(wgpu::Maintain::Wait);
    let names = stages.into_iter().map(|(n, _)| n).collect();
    let errors = errors.lock().unwrap().clone();
    (built.tally, names, errors)
}

#[test]
fn the_full_bloom_builds_four_pipelines_and_reports_every_stage() {
    let (tally, stages, errors) = run(&["threshold", "blur_h", "blur_v", "composite"]);
    assert_eq!(errors, Vec::<String>::new());
    assert_eq!(
        tally.pipelines,
        chain(&["threshold", "blur_h", "blur_v", "composite"])
    );
    // The scene and one texture between each pair of passes; the last pass draws the target.
    assert_eq!(tally.textures, 4);
    assert_eq!(tally.render_passes, 5);
    assert_eq!(
        stages,
        chain(&["scene", "threshold", "blur_h", "blur_v", "composite"])
    );
}

#[test]
fn a_scene_without_bloom_builds_no_bloom_pass() {
    let (tally, stages, errors) = run(&[]);
    assert_eq!(errors, Vec::<String>::new());
    assert_eq!(
        tally,
        Tally {
            pipelines: vec![],
            textures: 0,
            render_passes: 1,
            student_module: false,
        }
    );
    assert!(stages.is_empty());
}

#[test]
fn a_blur_alone_builds_neither_threshold_nor_composite() {
    let (tally, _, errors) = run(&["blur_h", "blur_v"]);
    assert_eq!(errors, Vec::<String>::new());
    assert_eq!(tally.pipelines, chain(&["blur_h", "blur_v"]));
    assert_eq!(tally.textures, 2);
    assert_eq!(tally.render_passes, 3);
}

#[test]
fn an_unknown_pass_is_refused_before_anything_is_built() {
    let (gpu, _) = gpu();
    let Err(e) = Chain::new(
        &gpu,
        &chain(&["bloom"]),
        64,
        64,
        wgpu::TextureFormat::Rgba8Unorm,
    ) else {
        panic!("an unknown pass was accepted");
    };
    assert!(e.contains("unknown post-processing pass `bloom`"), "{e}");
}
