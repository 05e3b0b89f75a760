//! `compare A.png B.png`: the grader's image metric on any two images, for instructors.

use super::{harness_failure, PASSED};
use crate::compare::picture::graded_ssim;
use crate::metric::ssim::ssim_rgb;
use crate::render::Format;
use anyhow::Context;
use std::path::Path;
use std::process::ExitCode;

/// Prints canonical SSIM between two images: over the drawn area as `check` grades (B taken as
/// the reference), over the whole image, and image-compare's score beside them.
pub fn run(a: &Path, b: &Path, format: Format) -> ExitCode {
    match measure(a, b) {
        Ok(value) => {
            match format {
                // compare has one machine-readable shape: the CI formats describe grades.
                Format::Json | Format::Gradescope | Format::Classroom | Format::Junit => {
                    println!("{}", serde_json::to_string_pretty(&value).expect("json"))
                }
                Format::Text => {
                    let v = |k: &str| value[k].as_f64().unwrap_or(f64::NAN);
                    println!(
                        "SSIM {:.6} over the drawn area, as the grader scores (lowest channel; red \
                         {:.6}, green {:.6}, blue {:.6}); B's corner colour is the background",
                        v("ssim"),
                        v("ssim_red"),
                        v("ssim_green"),
                        v("ssim_blue"),
                    );
                    println!("SSIM {:.6} over the whole image", v("ssim_whole_image"));
                    println!(
                        "image-compare 0.5 RGB hybrid score {:.6} (not canonical SSIM; shown for comparison only)",
                        value["image_compare_hybrid"].as_f64().unwrap_or(f64::NAN)
                    );
                }
            }
            ExitCode::from(PASSED)
        }
        Err(e) => harness_failure(&e, format),
    }
}

fn measure(a: &Path, b: &Path) -> anyhow::Result<serde_json::Value> {
    let load = |p: &Path| -> anyhow::Result<image::RgbaImage> {
        Ok(image::open(p)
            .with_context(|| format!("cannot read {} as an image", p.display()))?
            .to_rgba8())
    };
    let (ia, ib) = (load(a)?, load(b)?);
    let score = graded_ssim(&ia, &ib).map_err(|e| anyhow::anyhow!("{e}"))?;
    let whole = ssim_rgb(&ia, &ib).map_err(|e| anyhow::anyhow!("{e}"))?;
    // image-compare's RGB hybrid score, through the metric's variants (the one place the
    // grader's crates call image-compare).
    let hybrid = crate::metric::variants::MetricVariant::ImageCompareHybrid
        .score(&ia, &ib)
        .ok();
    Ok(serde_json::json!({
        "a": a.display().to_string(),
        "b": b.display().to_string(),
        "ssim": score.score(),
        "ssim_red": score.red,
        "ssim_green": score.green,
        "ssim_blue": score.blue,
        "ssim_whole_image": whole.score(),
        "image_compare_hybrid": hybrid,
    }))
}
