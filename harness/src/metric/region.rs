//! SSIM over the part of the image that was drawn.
//!
//! A mean over the whole target lets the background vote: an ex2 scene where nothing at all was
//! drawn still scores 0.92 against the triangle, because seven eighths of the target is the same
//! grey in both. Averaging the SSIM map only where either image differs from the background
//! (grown by the window's radius, so edges count) makes the score about the shape.

use super::ssim::{ssim_rgb_region, ColourSsim, SsimError};
use image::RgbaImage;

/// Mean SSIM per channel over the pixels where `region` is true (`region` has one entry per
/// image pixel, row-major). With an empty region it is the plain mean over the whole map.
pub fn region_ssim(a: &RgbaImage, b: &RgbaImage, region: &[bool]) -> Result<ColourSsim, SsimError> {
    ssim_rgb_region(a, b, region)
}

#[cfg(test)]
mod tests {
    use super::*;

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
