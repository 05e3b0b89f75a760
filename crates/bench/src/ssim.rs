//! SSIM figures for `harness bench`: the metric crate's own ([`crate::metric::bench`]: canonical
//! SSIM on the grading threads, on one and on the baseline vector path, as grading runs it,
//! the drawn region, the arithmetic floor, image-compare's SSIM, the ratios), measured on the
//! same images in the same run, as `cargo bench -p kata-metric` prints them.

use super::BenchFigure;
pub use crate::metric::bench::{pair, SIZES};

/// The figures at each size (see [`crate::metric::bench::figures`] for each name), in ns per
/// pixel per channel, then the ratios (`x`) from the same run.
pub fn figures(sizes: &[u32], repetitions: usize, progress: &dyn Fn(&str)) -> Vec<BenchFigure> {
    crate::metric::bench::figures(sizes, repetitions, progress)
        .into_iter()
        .map(|f| BenchFigure {
            name: f.name,
            value: f.value,
            unit: f.unit.into(),
        })
        .collect()
}
