//! What a post-processing scene costs on lavapipe, by the length of its declared chain: the
//! framework builds and runs only the passes a scene lists, so the time should follow the list.
//!
//! `cargo bench -p headless --bench post_chain` prints, per chain, the median time to build the
//! chain's pipelines and to run it (draw every pass and read every stage back, as the grader
//! does), over a few runs at the bloom scene's 512x384.

use headless::post::Chain;
use headless::protocol::TargetFormat;
use headless::{AdapterChoice, Gpu, Target};
use std::path::PathBuf;
use std::time::{Duration, Instant};

const RUNS: usize = 7;
const SIZE: (u32, u32) = (512, 384);

fn median(mut samples: Vec<Duration>) -> f64 {
    samples.sort();
    samples[samples.len() / 2].as_secs_f64() * 1e3
}

fn main() {
    let solution = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../solutions/ex6");
    let gpu = Gpu::new(&AdapterChoice::Lavapipe, solution).expect("lavapipe");
    let chains: [&[&str]; 5] = [
        &[],
        &["threshold"],
        &["threshold", "blur_h"],
        &["threshold", "blur_h", "blur_v"],
        &["threshold", "blur_h", "blur_v", "composite"],
    ];
    println!(
        "post-processing chain cost on {} at {}x{} (median of {RUNS} runs)",
        gpu.adapter.get_info().name,
        SIZE.0,
        SIZE.1
    );
    println!(
        "{:<44} {:>9} {:>9} {:>9} {:>9}",
        "chain", "passes", "build ms", "run ms", "total ms"
    );
    for chain in chains {
        let names: Vec<String> = chain.iter().map(|p| p.to_string()).collect();
        let (mut build, mut run) = (Vec::new(), Vec::new());
        let mut tally = None;
        for _ in 0..RUNS {
            let target = Target::new(&gpu.device, SIZE.0, SIZE.1, TargetFormat::Rgba8Unorm);
            let started = Instant::now();
            let mut built = Chain::new(&gpu, &names, SIZE.0, SIZE.1, target.format).unwrap();
            gpu.device.poll(wgpu::Maintain::Wait);
            let built_at = Instant::now();
            built.run(&gpu, &target, None).unwrap();
            target.read_rgba8(&gpu.device, &gpu.queue);
            build.push(built_at - started);
            run.push(built_at.elapsed());
            tally = Some(built.tally);
        }
        let (b, r) = (median(build), median(run));
        let label = if chain.is_empty() {
            "(none: scene only)".to_string()
        } else {
            chain.join(" -> ")
        };
        let passes = tally.map(|t| t.render_passes).unwrap_or(0);
        println!("{label:<44} {passes:>9} {b:>9.2} {r:>9.2} {:>9.2}", b + r);
    }
}
