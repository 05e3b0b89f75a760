//! Diagnoses that only the textured exercises have (Exercise 4): which texture mistake explains a
//! failing image.

use image::RgbaImage;

/// A diagnosis: its code, what it means, and what to try.
pub type Diagnosis = (&'static str, String, String);

/// The texture mistake that explains `actual`, if the exercise has textures and one does.
pub fn diagnose(exercise: &str, actual: &RgbaImage, expected: &RgbaImage) -> Option<Diagnosis> {
    let _ = (exercise, actual, expected);
    None
}
