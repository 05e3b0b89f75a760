//! The image-metric knob: every [`MetricVariant`] on every labelled sample, its time per image,
//! its largest disagreement with canonical SSIM, and whether it still fails every image that
//! must fail and passes every image that must pass, at the scene's own pass mark.

use super::samples::Sample;
use crate::metric::variants::MetricVariant;
use std::time::Instant;

/// One row of the metric table.
#[derive(Debug, Clone)]
pub struct MetricRow {
    /// The variant.
    pub variant: MetricVariant,
    /// Mean milliseconds per image over the samples (median of the repetitions).
    pub ms_per_image: f64,
    /// Nanoseconds per pixel (per channel for the per-channel variants).
    pub ns_per_px: f64,
    /// Largest |score - canonical score| over the samples.
    pub max_disagreement: f64,
    /// Must-fail samples it fails, of all must-fail samples.
    pub caught: (usize, usize),
    /// Must-pass samples it passes, of all must-pass samples.
    pub passed: (usize, usize),
    /// The samples it misjudges, `ex2/culled/triangle 0.93`.
    pub misjudged: Vec<String>,
}

/// Scores every sample with every variant, `repetitions` times for the clock.
pub fn measure(samples: &[Sample], repetitions: usize) -> Vec<MetricRow> {
    let canonical: Vec<f64> = samples
        .iter()
        .map(|s| {
            MetricVariant::Canonical
                .score(&s.actual, &s.expected)
                .unwrap_or(f64::NAN)
        })
        .collect();
    let pixels: f64 = samples
        .iter()
        .map(|s| f64::from(s.actual.width()) * f64::from(s.actual.height()))
        .sum();
    MetricVariant::ALL
        .into_iter()
        .map(|variant| {
            let mut times = Vec::new();
            let mut scores = Vec::new();
            for _ in 0..repetitions.max(1) {
                let t = Instant::now();
                scores = samples
                    .iter()
                    .map(|s| variant.score(&s.actual, &s.expected).unwrap_or(f64::NAN))
                    .collect();
                times.push(t.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let seconds = times[times.len() / 2];
            let channels = match variant {
                MetricVariant::Luma | MetricVariant::ImageCompareHybrid => 1.0,
                _ => 3.0,
            };
            let mut row = MetricRow {
                variant,
                ms_per_image: seconds * 1e3 / samples.len().max(1) as f64,
                ns_per_px: seconds * 1e9 / (pixels * channels).max(1.0),
                max_disagreement: 0.0,
                caught: (0, 0),
                passed: (0, 0),
                misjudged: Vec::new(),
            };
            for ((s, &score), &c) in samples.iter().zip(&scores).zip(&canonical) {
                row.max_disagreement = row.max_disagreement.max((score - c).abs());
                let passes = score >= s.scene.pass_mark();
                let right = passes == s.must_pass;
                if s.must_pass {
                    row.passed.1 += 1;
                    row.passed.0 += usize::from(right);
                } else {
                    row.caught.1 += 1;
                    row.caught.0 += usize::from(right);
                }
                if !right {
                    row.misjudged.push(format!(
                        "{}/{}/{} {score:.3}",
                        s.exercise, s.source, s.scene.name
                    ));
                }
            }
            row
        })
        .collect()
}
