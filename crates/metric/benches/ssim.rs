//! `cargo bench -p kata-metric [-- SIZE ...]`: the metric's speed figures ([`kata_metric::bench`])
//! as a table, with the vector path taken, the load average before and after (the figures are
//! only as quiet as the machine), and the two targets read off the same run at 1024x1024.

use kata_metric::bench::{figures, SIZES};
use kata_metric::simd;

/// Repetitions per figure; the median is reported.
const REPETITIONS: usize = 7;

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg").map_or("unknown".into(), |l| {
        l.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    })
}

fn main() {
    // image-compare parallelises with rayon; its figure is per core, like canonical-1-thread.
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    // `cargo bench` passes `--bench`; numbers are sizes.
    let sizes: Vec<u32> = std::env::args().filter_map(|a| a.parse().ok()).collect();
    let sizes = if sizes.is_empty() {
        SIZES.to_vec()
    } else {
        sizes
    };
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!(
        "# vector path {} (detected {}), {cores} cores, load average {} (1, 5, 15 min)",
        simd::path().name(),
        simd::detected().name(),
        load_average()
    );
    let figures = figures(&sizes, REPETITIONS, &|what| eprintln!("bench: {what}…"));
    let width = figures.iter().map(|f| f.name.len()).max().unwrap_or(0);
    for f in &figures {
        println!("{:width$}  {:>10.3}  {}", f.name, f.value, f.unit);
    }
    println!("# load average at the end {}", load_average());
    let at = |name: &str| figures.iter().find(|f| f.name == name).map(|f| f.value);
    for n in sizes {
        if let (Some(speedup), Some(graded)) = (
            at(&format!("ssim/ratio/image-compare-over-canonical/{n}")),
            at(&format!("ssim/ratio/graded-over-canonical/{n}")),
        ) {
            println!(
                "# {n}x{n}: canonical is {speedup:.2}x faster than image-compare's gray SSIM \
                 (target >= 5 at 1024); graded costs {graded:.2}x canonical (target <= 1.3)"
            );
        }
    }
}
