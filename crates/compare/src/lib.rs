//! Comparing a scene's output with its reference, and explaining what a failure means: the
//! comparators, the clues read from a submission's source, the course's hints and the facts.
//! A crate of its own (the harness re-exports it as `harness::compare`); it names no exercise
//! (an exercise's own words come from its course file, [`hints`]).

pub mod clues;
pub mod colour;
pub mod diagnose;
pub mod facts;
pub mod geometry;
pub mod hints;
pub mod picture;
pub mod points;
pub mod post;
pub mod score;
pub mod sdf;
pub mod sdf_clues;
pub mod texture;
pub mod tone;
pub mod turn;
pub mod variant;

use image::{Rgba, RgbaImage};
use kata_report::report::CheckResult;

// The other crates under their module names, so that `crate::report::...` paths read as they
// do in the harness.
use kata_course::{course, submission};
use kata_metric as metric;
use kata_report::report;

/// What a scene produced: its image and its named byte outputs (Exercise 4's `checkerboard`,
/// Exercise 5's `stepN` checkpoints).
#[derive(Debug, Clone)]
pub struct SceneOutput {
    /// The target, as rendered.
    pub image: RgbaImage,
    /// Named outputs, by name.
    pub outputs: std::collections::BTreeMap<String, Vec<u8>>,
}

/// A scene's output, or the failed check that says why there is none.
pub type SceneImage = Result<SceneOutput, Box<CheckResult>>;

/// " (bytes of the Rgba8UnormSrgb target)", said after quoted colours.
pub fn stored_in(target: Option<headless::protocol::TargetFormat>) -> String {
    match target {
        Some(format) => format!(" (bytes of the {format:?} target)"),
        None => String::new(),
    }
}

/// An RGB triple as feedback prints it: `rgb(100, 149, 237)`.
pub fn rgb(p: Rgba<u8>) -> String {
    format!("rgb({}, {}, {})", p[0], p[1], p[2])
}

/// True when every channel of `a` is within `tolerance` levels of `b` (alpha ignored).
pub fn close(a: [u8; 3], b: [u8; 3], tolerance: u8) -> bool {
    (0..3).all(|c| a[c].abs_diff(b[c]) <= tolerance)
}

/// The fraction of pixels whose RGB differs from `colour` by more than `tolerance`.
pub fn fraction_not(image: &RgbaImage, colour: [u8; 3], tolerance: u8) -> f64 {
    let total = (image.width() as u64 * image.height() as u64).max(1);
    let off = image
        .pixels()
        .filter(|p| !close([p[0], p[1], p[2]], colour, tolerance))
        .count() as u64;
    off as f64 / total as f64
}
