//! A scene's margin, shown by `bless`: the graded score (SSIM over the drawn area, lowest
//! channel, exactly as `check` computes it) of simple wrong images made from the reference
//! (the background alone, the reference's mean colour, the reference mirrored left to right,
//! the reference shifted a few pixels) against the scene's pass mark. A wrong image that
//! scores within [`WARN_WITHIN`] of the pass mark, or passes it, is warned about, so an
//! instructor chooses a pass mark from evidence rather than by feel.

use crate::compare::picture::graded_ssim;
use image::{Rgba, RgbaImage};

/// A wrong image closer than this below the pass mark (or above it) is warned about.
pub const WARN_WITHIN: f64 = 0.05;

/// Pixels the shifted image is moved right by: fewer than the SSIM window's radius (5), so
/// the shift is what a window sees as a small, local change.
pub const SHIFT_PX: u32 = 4;

/// The scores of the wrong images against one scene's reference.
#[derive(Debug, Clone)]
pub struct Margin {
    /// The scene's pass mark (`min_ssim`).
    pub pass_mark: f64,
    /// Each wrong image's name and graded score, in a fixed order.
    pub scores: Vec<(String, f64)>,
}

impl Margin {
    /// The wrong images' scores against `reference` (an image that cannot be scored, a target
    /// under one SSIM window, is left out).
    pub fn of(reference: &RgbaImage, pass_mark: f64) -> Margin {
        let scores = wrong_images(reference)
            .into_iter()
            .filter_map(|(name, image)| {
                let score = graded_ssim(&image, reference).ok()?.score();
                Some((name, score))
            })
            .collect();
        Margin { pass_mark, scores }
    }

    /// One line for bless's preview: `margin of ex2/triangle (pass mark 0.95): blank 0.571, …`.
    pub fn line(&self, scene: &str) -> String {
        let scores: Vec<String> = self
            .scores
            .iter()
            .map(|(name, s)| format!("{name} {s:.3}"))
            .collect();
        let closest = self
            .scores
            .iter()
            .map(|(_, s)| self.pass_mark - s)
            .fold(f64::INFINITY, f64::min);
        format!(
            "margin of {scene} (pass mark {:.2}): {}; closest {closest:.3} below the pass mark",
            self.pass_mark,
            scores.join(", ")
        )
    }

    /// A warning for every wrong image that passes or comes within [`WARN_WITHIN`] of the pass
    /// mark.
    pub fn warnings(&self, scene: &str) -> Vec<String> {
        self.scores
            .iter()
            .filter(|(_, s)| *s >= self.pass_mark - WARN_WITHIN)
            .map(|(name, s)| {
                let how = if *s >= self.pass_mark {
                    "passes it".to_string()
                } else {
                    format!("is within {WARN_WITHIN} of it")
                };
                format!(
                    "warning: {scene}: the {name} image scores {s:.4} against pass mark {:.2} and \
                     {how}: a mistake this simple would (nearly) pass. Raise min_ssim in the \
                     scene's course file, or change the scene so the mistake shows.",
                    self.pass_mark
                )
            })
            .collect()
    }
}

/// Prints a scene's margin and its warnings (bless's preview), and returns them as metrics
/// for the scene's part of the diff report.
pub fn preview(scene: &str, reference: &RgbaImage, pass_mark: f64) -> Vec<(String, String)> {
    let margin = Margin::of(reference, pass_mark);
    println!("{}", margin.line(scene));
    for warning in margin.warnings(scene) {
        println!("{warning}");
    }
    margin
        .scores
        .iter()
        .map(|(name, s)| {
            (
                format!("score of the {name} image (pass mark {pass_mark:.2})"),
                format!("{s:.4}"),
            )
        })
        .collect()
}

/// The simple wrong images, by name: the background alone (nothing drawn), the reference's
/// mean colour everywhere, the reference mirrored left to right, and shifted right by
/// [`SHIFT_PX`] (the background coming in from the left).
fn wrong_images(reference: &RgbaImage) -> Vec<(String, RgbaImage)> {
    let (w, h) = reference.dimensions();
    let background = *reference.get_pixel(0, 0);
    let count = (w as u64 * h as u64).max(1);
    let mut sums = [0u64; 4];
    for p in reference.pixels() {
        for (sum, v) in sums.iter_mut().zip(p.0) {
            *sum += v as u64;
        }
    }
    let mean = Rgba(sums.map(|s| (s as f64 / count as f64).round() as u8));
    let blank = RgbaImage::from_pixel(w, h, background);
    let flat = RgbaImage::from_pixel(w, h, mean);
    let mirrored = image::imageops::flip_horizontal(reference);
    let shifted = RgbaImage::from_fn(w, h, |x, y| {
        if x >= SHIFT_PX {
            *reference.get_pixel(x - SHIFT_PX, y)
        } else {
            background
        }
    });
    vec![
        ("blank".to_string(), blank),
        ("mean colour".to_string(), flat),
        ("mirrored".to_string(), mirrored),
        (format!("shifted {SHIFT_PX} px"), shifted),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64x64 image: a colourful, lopsided shape on a dark background.
    fn scene() -> RgbaImage {
        RgbaImage::from_fn(64, 64, |x, y| {
            if (12..44).contains(&x) && (10..50).contains(&y) && x < y + 8 {
                Rgba([(x * 4) as u8, 200, (y * 4) as u8, 255])
            } else {
                Rgba([25, 25, 25, 255])
            }
        })
    }

    #[test]
    fn every_wrong_image_is_scored_below_a_sound_pass_mark() {
        let margin = Margin::of(&scene(), 0.95);
        let names: Vec<&str> = margin.scores.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["blank", "mean colour", "mirrored", "shifted 4 px"]);
        for (name, s) in &margin.scores {
            assert!(*s < 0.9, "{name} scores {s}");
        }
        assert!(margin.warnings("ex/scene").is_empty());
        let line = margin.line("ex/scene");
        assert!(
            line.starts_with("margin of ex/scene (pass mark 0.95): blank 0."),
            "{line}"
        );
    }

    #[test]
    fn a_pass_mark_too_close_to_a_wrong_image_is_warned_about() {
        let margin = Margin::of(&scene(), 0.95);
        let blank = margin.scores[0].1;
        // Just above the blank image's score: within the warning distance, not passed.
        let near = Margin::of(&scene(), blank + WARN_WITHIN / 2.0);
        let warnings = near.warnings("ex/scene");
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("the blank image") && w.contains("is within 0.05")),
            "{warnings:?}"
        );
        // At or below it, the blank image passes.
        let low = Margin::of(&scene(), blank);
        assert!(
            low.warnings("ex/scene")
                .iter()
                .any(|w| w.contains("the blank image") && w.contains("passes it")),
            "{:?}",
            low.warnings("ex/scene")
        );
    }
}
