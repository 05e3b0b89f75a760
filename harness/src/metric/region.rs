//! SSIM over the part of the image that was drawn.
//!
//! A mean over the whole target lets the background vote: an ex2 scene where nothing at all was
//! drawn still scores 0.92 against the triangle, because seven eighths of the target is the same
//! grey in both. Averaging the SSIM map only where either image differs from the background
//! (grown by the window's radius, so edges count) makes the score about the shape.

use super::ssim::{ssim_rgb_region, ssim_rgb_region_and_whole, ColourSsim, SsimError};
use image::RgbaImage;

/// Mean SSIM per channel over the pixels where `region` is true (`region` has one entry per
/// image pixel, row-major). With an empty region it is the plain mean over the whole map.
pub fn region_ssim(a: &RgbaImage, b: &RgbaImage, region: &[bool]) -> Result<ColourSsim, SsimError> {
    ssim_rgb_region(a, b, region)
}

/// [`region_ssim`] and the whole-image SSIM, `(region, whole)`, from one SSIM map per channel
/// (what grading reports: the score and `ssim_whole_image`).
pub fn region_and_whole_ssim(
    a: &RgbaImage,
    b: &RgbaImage,
    region: &[bool],
) -> Result<(ColourSsim, ColourSsim), SsimError> {
    ssim_rgb_region_and_whole(a, b, region)
}

/// The pixels set in `a` or `b` (one entry per pixel of a `width` x `height` image, row-major),
/// grown by `radius` in every direction (a square window): what
/// `compare::diagnose::Mask::union_grown` gives, computed row by row with contiguous ORs, so
/// it costs a small fraction of the SSIM it selects for (column-wise passes do not).
pub fn grown_union(
    a: &[bool],
    b: &[bool],
    width: usize,
    height: usize,
    radius: usize,
) -> Vec<bool> {
    assert!(
        a.len() == width * height && b.len() == width * height,
        "masks of one size"
    );
    // Rows first: each pixel ORs the pixels within `radius` left and right of it.
    let mut rows = vec![false; width * height];
    for ((dst, ra), rb) in rows
        .chunks_exact_mut(width.max(1))
        .zip(a.chunks_exact(width.max(1)))
        .zip(b.chunks_exact(width.max(1)))
    {
        for off in 0..=radius.min(width.saturating_sub(1)) {
            // Sources `off` to the right, then `off` to the left.
            let n = width - off;
            for (t, (p, q)) in dst[..n].iter_mut().zip(ra[off..].iter().zip(&rb[off..])) {
                *t |= *p | *q;
            }
            for (t, (p, q)) in dst[off..].iter_mut().zip(ra[..n].iter().zip(&rb[..n])) {
                *t |= *p | *q;
            }
        }
    }
    // Then columns: each row ORs the rows within `radius` above and below it.
    let mut out = vec![false; width * height];
    for (y, dst) in out.chunks_exact_mut(width.max(1)).enumerate() {
        for src in rows[y.saturating_sub(radius) * width..]
            .chunks_exact(width)
            .take((y + radius).min(height - 1) + 1 - y.saturating_sub(radius))
        {
            for (t, s) in dst.iter_mut().zip(src) {
                *t |= *s;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grown_union_is_the_masks_union_grown() {
        use crate::compare::diagnose::Mask;
        let mut state = 0x2545_f491_u32;
        for (w, h) in [(1, 1), (3, 17), (11, 11), (20, 9), (64, 48)] {
            for density in [1u32, 20, 200] {
                let mut random = || {
                    RgbaImage::from_fn(w, h, |_, _| {
                        state ^= state << 13;
                        state ^= state >> 17;
                        state ^= state << 5;
                        let v = if state % 1000 < density { 200 } else { 0 };
                        image::Rgba([v, 0, 0, 255])
                    })
                };
                let (a, b) = (random(), random());
                let (ma, mb) = (Mask::drawn(&a, [0; 3]), Mask::drawn(&b, [0; 3]));
                for radius in [0u32, 1, 5, 30] {
                    assert_eq!(
                        grown_union(
                            ma.bits(),
                            mb.bits(),
                            w as usize,
                            h as usize,
                            radius as usize
                        ),
                        ma.union_grown(&mb, radius),
                        "{w}x{h}, density {density}, radius {radius}"
                    );
                }
            }
        }
    }

    #[test]
    fn region_and_whole_are_the_two_separate_figures() {
        let a = RgbaImage::from_fn(40, 33, |x, y| {
            image::Rgba([(x * 6) as u8, (y * 7) as u8, 90, 255])
        });
        let b = RgbaImage::from_fn(40, 33, |x, y| {
            image::Rgba([(x * 6) as u8, (y * 7 + x % 5) as u8, 91, 255])
        });
        let region: Vec<bool> = (0..40 * 33).map(|i| i % 40 < 19).collect();
        let (inside, whole) = region_and_whole_ssim(&a, &b, &region).unwrap();
        assert_eq!(inside, region_ssim(&a, &b, &region).unwrap());
        assert_eq!(whole, super::super::ssim::ssim_rgb(&a, &b).unwrap());
        assert_ne!(inside, whole);
    }

    #[test]
    fn the_background_does_not_vote() {
        let background = image::Rgba([89, 89, 89, 255]);
        let blank = RgbaImage::from_pixel(64, 64, background);
        let mut drawn = blank.clone();
        for y in 20..40 {
            for x in 20..40 {
                drawn.put_pixel(x, y, image::Rgba([200, (x * 5) as u8, (y * 5) as u8, 255]));
            }
        }
        let region: Vec<bool> = (0..64 * 64)
            .map(|i| (15..45).contains(&(i % 64)) && (15..45).contains(&(i / 64)))
            .collect();
        let whole = super::super::ssim::ssim_rgb(&blank, &drawn)
            .unwrap()
            .score();
        let local = region_ssim(&blank, &drawn, &region).unwrap().score();
        assert!(
            local < whole,
            "region {local} should be below whole-image {whole}"
        );
        assert!(local < 0.5, "{local}");
        assert_eq!(region_ssim(&drawn, &drawn, &region).unwrap().score(), 1.0);
        assert_eq!(region_ssim(&drawn, &drawn, &[]).unwrap().score(), 1.0);
    }

    #[test]
    fn matches_the_map_averaged_over_the_region() {
        // The streaming sum against the per-pixel map, averaged here over the same region.
        let (w, h) = (48usize, 37usize);
        let a = RgbaImage::from_fn(w as u32, h as u32, |x, y| {
            image::Rgba([(x * 5) as u8, (y * 7) as u8, ((x * y) % 251) as u8, 255])
        });
        let b = RgbaImage::from_fn(w as u32, h as u32, |x, y| {
            let p = a.get_pixel(x, y);
            image::Rgba([p[0].saturating_add((x % 3) as u8), p[2], p[1], 255])
        });
        let region: Vec<bool> = (0..w * h).map(|i| (i % w) > 20 && (i / w) < 25).collect();
        let got = region_ssim(&a, &b, &region).unwrap();
        for (c, value) in [got.red, got.green, got.blue].into_iter().enumerate() {
            let plane = |img: &RgbaImage| -> Vec<f32> {
                img.as_raw()
                    .chunks_exact(4)
                    .map(|p| f32::from(p[c]))
                    .collect()
            };
            let map = super::super::ssim::ssim_map(&plane(&a), &plane(&b), w, h).unwrap();
            let (mut sum, mut n) = (0.0f64, 0usize);
            for (i, &v) in map.values.iter().enumerate() {
                let (x, y) = (i % map.width, i / map.width);
                if region[(y + 5) * w + x + 5] {
                    sum += f64::from(v);
                    n += 1;
                }
            }
            assert!((value - sum / n as f64).abs() < 1e-12, "channel {c}");
        }
    }
}
