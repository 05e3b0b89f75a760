//! Tone diagnoses of a failing picture whose shape is right: gamma applied twice (or undone),
//! too dark, too bright. Measured in linear light, where "half as bright" means what the
//! student's `* 0.5` did, whatever the sRGB target then stored.

use super::colour::{linear_to_srgb, srgb_to_linear};
use super::diagnose::Mask;
use super::geometry::Finding;
use crate::report::Diagnosis;
use crate::score::graded_ssim;
use image::RgbaImage;

/// Below this share of the reference's light the shape is "too dark"; above its inverse
/// "too bright". A half-bright triangle measures 0.5, colours written as 0..255 about 3.
const DARK_RATIO: f64 = 0.7;

/// The drawn areas must overlap this much for a tone diagnosis (the shape is right).
const SAME_SHAPE: f64 = 0.8;

/// The share of the pass mark a re-toned image must reach (the transfer curves the student
/// writes, `pow(c, 1.0 / 2.2)`, are near the sRGB curve, not on it).
const RETONED_SLACK: f64 = 0.9;

/// The drawn pixels of `image` taken through `f`; the background stays (it is the clear colour,
/// which the mistake did not touch).
fn through(image: &RgbaImage, background: [u8; 3], f: fn(f64) -> f64) -> RgbaImage {
    let mut out = image.clone();
    for p in out.pixels_mut() {
        if super::close([p[0], p[1], p[2]], background, 2) {
            continue;
        }
        for c in 0..3 {
            p[c] = (f(p[c] as f64 / 255.0) * 255.0).round().clamp(0.0, 255.0) as u8;
        }
    }
    out
}

/// Linear light of `image` summed over the pixels `mask` marks.
fn light(image: &RgbaImage, mask: &[bool]) -> f64 {
    image
        .pixels()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(p, _)| {
            (0..3)
                .map(|c| srgb_to_linear(p[c] as f64 / 255.0))
                .sum::<f64>()
        })
        .sum()
}

/// The drawn pixels of `image` with their linear light multiplied by `k`.
fn scaled_light(image: &RgbaImage, background: [u8; 3], k: f64) -> RgbaImage {
    let mut out = image.clone();
    for p in out.pixels_mut() {
        if super::close([p[0], p[1], p[2]], background, 2) {
            continue;
        }
        for c in 0..3 {
            let l = srgb_to_linear(p[c] as f64 / 255.0) * k;
            p[c] = (linear_to_srgb(l.clamp(0.0, 1.0)) * 255.0).round() as u8;
        }
    }
    out
}

/// Mean absolute difference in levels over the pixels `mask` marks.
fn mean_error(a: &RgbaImage, b: &RgbaImage, mask: &[bool]) -> f64 {
    let (mut sum, mut n) = (0u64, 0u64);
    for ((p, q), m) in a.pixels().zip(b.pixels()).zip(mask) {
        if *m {
            sum += (0..3).map(|c| p[c].abs_diff(q[c]) as u64).sum::<u64>();
            n += 3;
        }
    }
    sum as f64 / n.max(1) as f64
}

/// The tone mistake that explains `actual`, if its shape is the reference's.
pub fn diagnose(
    actual: &RgbaImage,
    expected: &RgbaImage,
    background: [u8; 3],
    min_ssim: f64,
) -> Option<Finding> {
    let drawn = Mask::drawn(actual, background);
    let wanted = Mask::drawn(expected, background);
    if drawn.iou(&wanted) < SAME_SHAPE || wanted.count() == 0 {
        return None;
    }
    let region = wanted.bits();
    let ratio = light(actual, region) / light(expected, region).max(1e-9);
    // Each hypothesis undone; the one that lands nearest the reference is the explanation
    // (a half-bright image through the sRGB curve also lands near, but not as near).
    let twice = through(actual, background, srgb_to_linear);
    let decoded = through(actual, background, linear_to_srgb);
    let scaled = scaled_light(actual, background, 1.0 / ratio.max(1e-9));
    let errors = [&twice, &decoded, &scaled].map(|c| mean_error(c, expected, region));
    let best = (0..3).min_by(|&a, &b| errors[a].total_cmp(&errors[b]))?;
    let mark = min_ssim * RETONED_SLACK;
    let passes = |c: &RgbaImage| graded_ssim(c, expected).is_ok_and(|s| s.score() >= mark);
    if best == 0 && passes(&twice) {
        return Some((
            Diagnosis::SrgbEncodedTwice,
            "Your colours are the reference's with the sRGB curve applied a second time (too light \
             and washed out)."
                .into(),
            "The target is an sRGB format: the GPU encodes what the fragment shader returns. \
             Return linear colours and remove your own pow(c, 1.0 / 2.2).",
        ));
    }
    if best == 1 && passes(&decoded) {
        return Some((
            Diagnosis::SrgbDecoded,
            "Your colours are the reference's taken through the sRGB curve backwards (too dark \
             and saturated)."
                .into(),
            "The target is an sRGB format and encodes for you: remove the pow(c, 2.2) (or the \
             linear-to-sRGB conversion) from the fragment shader.",
        ));
    }
    if ratio < DARK_RATIO {
        return Some((
            Diagnosis::TooDark,
            format!(
                "The shape is right but it has {:.0}% of the reference's light: your colours are \
                 too dark.",
                ratio * 100.0
            ),
            "Something multiplies the colour: check the vertex colours (1.0 is full intensity) \
             and that the fragment shader returns the colour unchanged.",
        ));
    }
    if ratio > 1.0 / DARK_RATIO {
        return Some((
            Diagnosis::TooBright,
            format!(
                "The shape is right but it has {:.1} times the reference's light: your colours \
                 are too bright.",
                ratio
            ),
            "Colours in WGSL run from 0.0 to 1.0, not 0 to 255: check the vertex colours and \
             what the fragment shader adds or multiplies.",
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    const BG: [u8; 3] = [25, 25, 25];

    fn square(f: impl Fn(u32, u32) -> [f64; 3]) -> RgbaImage {
        RgbaImage::from_fn(48, 48, |x, y| {
            if (10..38).contains(&x) && (10..38).contains(&y) {
                let l = f(x, y);
                let e = |v: f64| (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0).round() as u8;
                Rgba([e(l[0]), e(l[1]), e(l[2]), 255])
            } else {
                Rgba([BG[0], BG[1], BG[2], 255])
            }
        })
    }

    fn colours(k: f64) -> impl Fn(u32, u32) -> [f64; 3] {
        move |x, y| [k * x as f64 / 48.0, k * 0.6, k * y as f64 / 48.0]
    }

    #[test]
    fn tones_are_named() {
        let e = square(colours(1.0));
        let code = |a: &RgbaImage| diagnose(a, &e, BG, 0.95).map(|f| f.0);
        assert_eq!(code(&square(colours(0.5))), Some(Diagnosis::TooDark));
        assert_eq!(code(&square(colours(3.0))), Some(Diagnosis::TooBright));
        assert_eq!(
            code(&square(|x, y| colours(1.0)(x, y).map(|v| v.powf(1.0 / 2.2)))),
            Some(Diagnosis::SrgbEncodedTwice)
        );
        assert_eq!(
            code(&square(|x, y| colours(1.0)(x, y).map(|v| v.powf(2.2)))),
            Some(Diagnosis::SrgbDecoded)
        );
        assert_eq!(code(&e), None);
    }
}
