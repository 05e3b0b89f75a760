//! Geometric diagnoses of a failing picture: the student's image, moved back by a flip, a
//! rotation, a shift or a scale, matches the reference. Each names its own mistake (upside
//! down, mirrored, rotated, offset, scaled), so feedback says which coordinate is wrong.
//!
//! Every candidate is judged by the graded metric itself (SSIM over the drawn area, lowest
//! channel) on the undone image, not by the shape alone: ex2's triangle is symmetric left to
//! right, so only its colours tell a mirrored triangle from a correct one.

use super::diagnose::Mask;
use crate::report::Diagnosis;
use crate::score::graded_ssim;
use image::RgbaImage;

/// A diagnosis: its code, what it says, what to try.
pub type Finding = (Diagnosis, String, &'static str);

/// The drawn pixels' bounding box: `(min_x, min_y, max_x, max_y)`, inclusive.
pub fn bounding_box(image: &RgbaImage, background: [u8; 3]) -> Option<(u32, u32, u32, u32)> {
    let mut found: Option<(u32, u32, u32, u32)> = None;
    for (x, y, p) in image.enumerate_pixels() {
        if super::close([p[0], p[1], p[2]], background, DRAWN_LEVELS) {
            continue;
        }
        found = Some(match found {
            None => (x, y, x, y),
            Some((a, b, c, d)) => (a.min(x), b.min(y), c.max(x), d.max(y)),
        });
    }
    found
}

/// Levels from the background that count as drawn (as `diagnose::Mask`).
const DRAWN_LEVELS: u8 = 8;

/// A shift undone must leave the shape within this many pixels of the reference's box.
const SHIFT_MIN_PX: i64 = 3;

/// Resampled images (shift, scale) lose a little at the edges: they pass at this share of the
/// pass mark. Measured on the ex2 fixtures: a shifted triangle undone scores 0.99, scaled 0.93.
const RESAMPLED_SLACK: f64 = 0.85;

/// The image with pixel `(x, y)` taken from `f(x, y)` of `image` (background where `f` falls
/// outside).
fn remap(
    image: &RgbaImage,
    size: (u32, u32),
    background: [u8; 3],
    f: impl Fn(i64, i64) -> (i64, i64),
) -> RgbaImage {
    let (w, h) = (image.width() as i64, image.height() as i64);
    let bg = image::Rgba([background[0], background[1], background[2], 255]);
    RgbaImage::from_fn(size.0, size.1, |x, y| {
        let (sx, sy) = f(x as i64, y as i64);
        if (0..w).contains(&sx) && (0..h).contains(&sy) {
            *image.get_pixel(sx as u32, sy as u32)
        } else {
            bg
        }
    })
}

/// Drawn areas overlapping less than this cannot pass SSIM; checked first because it is cheap
/// (a failing scene tries up to seven candidates, each a full SSIM otherwise).
const MIN_OVERLAP: f64 = 0.7;

fn passes(candidate: &RgbaImage, expected: &RgbaImage, background: [u8; 3], mark: f64) -> bool {
    let overlap = Mask::drawn(candidate, background).iou(&Mask::drawn(expected, background));
    overlap >= MIN_OVERLAP && graded_ssim(candidate, expected).is_ok_and(|s| s.score() >= mark)
}

/// The first geometric mistake that explains `actual`, if any.
pub fn diagnose(
    actual: &RgbaImage,
    expected: &RgbaImage,
    background: [u8; 3],
    min_ssim: f64,
) -> Option<Finding> {
    let (w, h) = (actual.width() as i64, actual.height() as i64);
    let size = actual.dimensions();
    // Flips and rotations move every pixel exactly: the full pass mark applies.
    let upside_down = remap(actual, size, background, |x, y| (x, h - 1 - y));
    if passes(&upside_down, expected, background, min_ssim) {
        return Some((
            Diagnosis::UpsideDown,
            "Turned upside down, your image matches the reference: y is flipped.".into(),
            "Clip space has y pointing up (+1 is the top of the target): check the sign of y in \
             the vertex data and in what the vertex shader writes to the position.",
        ));
    }
    let mirrored = remap(actual, size, background, |x, y| (w - 1 - x, y));
    if passes(&mirrored, expected, background, min_ssim) {
        return Some((
            Diagnosis::Mirrored,
            "Mirrored left to right, your image matches the reference: x is flipped.".into(),
            "Clip space has x pointing right: check the sign of x in the vertex data and in what \
             the vertex shader writes to the position.",
        ));
    }
    let turned = remap(actual, size, background, |x, y| (w - 1 - x, h - 1 - y));
    if passes(&turned, expected, background, min_ssim) {
        return Some((
            Diagnosis::Rotated,
            "Turned by 180 degrees, your image matches the reference: both x and y are negated."
                .into(),
            "Check the signs of both coordinates of the position the vertex shader writes.",
        ));
    }
    if w == h {
        // The student's image turned a quarter clockwise (undoing a counter-clockwise turn).
        let back_cw = remap(actual, size, background, |x, y| (y, w - 1 - x));
        let back_ccw = remap(actual, size, background, |x, y| (w - 1 - y, x));
        for (candidate, way) in [(back_cw, "counter-clockwise"), (back_ccw, "clockwise")] {
            if passes(&candidate, expected, background, min_ssim) {
                return Some((
                    Diagnosis::Rotated,
                    format!(
                        "Your image is the reference turned a quarter {way}: x and y are swapped \
                         (with one sign changed)."
                    ),
                    "Check that x and y are not exchanged in the position the vertex shader \
                     writes or in the vertex data.",
                ));
            }
        }
    }
    let (Some(a), Some(e)) = (
        bounding_box(actual, background),
        bounding_box(expected, background),
    ) else {
        return None;
    };
    let box_size = |b: (u32, u32, u32, u32)| ((b.2 - b.0 + 1) as f64, (b.3 - b.1 + 1) as f64);
    let ((aw, ah), (ew, eh)) = (box_size(a), box_size(e));
    let mark = min_ssim * RESAMPLED_SLACK;
    let same_size = (aw - ew).abs() <= 2.0 && (ah - eh).abs() <= 2.0;
    let (dx, dy) = (a.0 as i64 - e.0 as i64, a.1 as i64 - e.1 as i64);
    if same_size && (dx.abs() >= SHIFT_MIN_PX || dy.abs() >= SHIFT_MIN_PX) {
        let back = remap(actual, size, background, |x, y| (x + dx, y + dy));
        if passes(&back, expected, background, mark) {
            return Some((
                Diagnosis::Offset,
                format!(
                    "Your shape is the reference's moved {}: the right size in the wrong place.",
                    describe_shift(dx, dy, size)
                ),
                "Something adds to the position: check the vertex positions and that the vertex \
                 shader adds no offset to them.",
            ));
        }
    }
    let (sx, sy) = (aw / ew, ah / eh);
    let scaled = (sx - 1.0).abs() > 0.1 || (sy - 1.0).abs() > 0.1;
    if scaled && sx > 0.0 && sy > 0.0 {
        // Map each reference pixel to the student's, about the two boxes' centres.
        let (acx, acy) = ((a.0 + a.2) as f64 / 2.0, (a.1 + a.3) as f64 / 2.0);
        let (ecx, ecy) = ((e.0 + e.2) as f64 / 2.0, (e.1 + e.3) as f64 / 2.0);
        let back = remap(actual, size, background, |x, y| {
            (
                (acx + (x as f64 - ecx) * sx).round() as i64,
                (acy + (y as f64 - ecy) * sy).round() as i64,
            )
        });
        if passes(&back, expected, background, mark) {
            let factor = if (sx - sy).abs() < 0.05 {
                format!("{:.2} times", (sx + sy) / 2.0)
            } else {
                format!("{sx:.2} times as wide and {sy:.2} times as high")
            };
            return Some((
                Diagnosis::Scaled,
                format!("Your shape is the reference's scaled {factor}: the right shape at the wrong size."),
                "Something scales the position: check the vertex positions and that the vertex \
                 shader does not multiply them, or divide by w.",
            ));
        }
    }
    None
}

/// "32 px right and 16 px down", "a quarter of the target to the left".
fn describe_shift(dx: i64, dy: i64, size: (u32, u32)) -> String {
    let mut parts = Vec::new();
    if dx != 0 {
        let way = if dx > 0 { "right" } else { "left" };
        parts.push(format!(
            "{} px {way} ({:.2} in clip space)",
            dx.abs(),
            2.0 * dx.abs() as f64 / size.0 as f64
        ));
    }
    if dy != 0 {
        let way = if dy > 0 { "down" } else { "up" };
        parts.push(format!(
            "{} px {way} ({:.2} in clip space)",
            dy.abs(),
            2.0 * dy.abs() as f64 / size.1 as f64
        ));
    }
    parts.join(" and ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    const BG: [u8; 3] = [25, 25, 25];

    /// A 64x64 image with an asymmetric, colourful L shape at `(x0, y0)` and size `s`.
    fn shape(x0: u32, y0: u32, s: u32) -> RgbaImage {
        RgbaImage::from_fn(64, 64, |x, y| {
            let (u, v) = (x as i64 - x0 as i64, y as i64 - y0 as i64);
            let inside = (0..s as i64).contains(&u) && (0..s as i64).contains(&v);
            let l = inside && (u < s as i64 / 3 || v > 2 * s as i64 / 3);
            if l {
                Rgba([
                    (40 + u * 200 / s as i64) as u8,
                    200,
                    (40 + v * 200 / s as i64) as u8,
                    255,
                ])
            } else {
                Rgba([BG[0], BG[1], BG[2], 255])
            }
        })
    }

    fn code(actual: &RgbaImage, expected: &RgbaImage) -> Option<Diagnosis> {
        diagnose(actual, expected, BG, 0.95).map(|f| f.0)
    }

    #[test]
    fn each_transform_is_named() {
        let e = shape(16, 12, 30);
        let (w, h) = (64i64, 64i64);
        let flip = remap(&e, (64, 64), BG, |x, y| (x, h - 1 - y));
        let mirror = remap(&e, (64, 64), BG, |x, y| (w - 1 - x, y));
        let half = remap(&e, (64, 64), BG, |x, y| (w - 1 - x, h - 1 - y));
        let quarter = remap(&e, (64, 64), BG, |x, y| (y, w - 1 - x));
        assert_eq!(code(&flip, &e), Some(Diagnosis::UpsideDown));
        assert_eq!(code(&mirror, &e), Some(Diagnosis::Mirrored));
        assert_eq!(code(&half, &e), Some(Diagnosis::Rotated));
        assert_eq!(code(&quarter, &e), Some(Diagnosis::Rotated));
        assert_eq!(code(&shape(24, 12, 30), &e), Some(Diagnosis::Offset));
        assert_eq!(code(&shape(24, 20, 15), &e), Some(Diagnosis::Scaled));
        assert_eq!(code(&e, &e), None);
    }

    #[test]
    fn shifts_are_said_in_pixels_and_clip_space() {
        assert_eq!(
            describe_shift(32, -16, (256, 256)),
            "32 px right (0.25 in clip space) and 16 px up (0.12 in clip space)"
        );
    }
}
