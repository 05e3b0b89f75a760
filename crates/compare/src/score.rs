//! The graded score: canonical SSIM per channel over the region drawn in either image. Below
//! the `ssim` comparison (`picture.rs`, the dispatcher) and the comparators it calls
//! (`geometry`, `tone`, `post`, the bonus variants), which all score candidates with it.

use crate::metric::region::{self, graded_and_whole, region_ssim};
use crate::metric::ssim::{ColourSsim, SsimError};
use image::RgbaImage;

/// The graded score: canonical SSIM per channel over the region drawn in either image (see
/// [`crate::metric::region`]), against the background the reference shows at its corner.
pub fn graded_ssim(actual: &RgbaImage, expected: &RgbaImage) -> Result<ColourSsim, SsimError> {
    let region = graded_region(actual, expected)?;
    region_ssim(actual, expected, &region)
}

/// [`graded_ssim`] and the whole-image SSIM, `(graded, whole)`, from one SSIM map per channel:
/// the metric's [`crate::metric::region::graded_and_whole`], which the bench times.
pub fn graded_and_whole_ssim(
    actual: &RgbaImage,
    expected: &RgbaImage,
) -> Result<(ColourSsim, ColourSsim), SsimError> {
    graded_and_whole(actual, expected)
}

/// The region [`graded_ssim`] averages over ([`crate::metric::region::graded_region`]), or why
/// the images cannot be compared ([`crate::metric::region::comparable`], the refusals of
/// [`crate::metric::region::graded_and_whole`]).
fn graded_region(actual: &RgbaImage, expected: &RgbaImage) -> Result<Vec<bool>, SsimError> {
    region::comparable(actual, expected)?;
    Ok(region::graded_region(actual, expected))
}
