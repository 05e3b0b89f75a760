//! SSIM over the part of the image that was drawn.
//!
//! A mean over the whole target lets the background vote: an ex2 scene where nothing at all was
//! drawn still scores 0.92 against the triangle, because seven eighths of the target is the same
//! grey in both. Averaging the SSIM map only where either image differs from the background
//! (grown by the window's radius, so edges count) makes the score about the shape.

use super::ssim::{ssim_map, ColourSsim, SsimError};
use image::RgbaImage;

/// The SSIM window's radius: the map covers the image less this many pixels on each side.
const RADIUS: usize = 5;

/// Mean SSIM per channel over the pixels where `region` is true (`region` has one entry per
/// image pixel, row-major). With an empty region it is the plain mean over the whole map.
pub fn region_ssim(a: &RgbaImage, b: &RgbaImage, region: &[bool]) -> Result<ColourSsim, SsimError> {
    if a.dimensions() != b.dimensions() {
        return Err(SsimError::SizeMismatch {
            a: a.dimensions(),
            b: b.dimensions(),
        });
    }
    let (width, height) = (a.width() as usize, a.height() as usize);
    let plane = |img: &RgbaImage, c: usize| -> Vec<f32> {
        img.as_raw().chunks_exact(4).map(|p| p[c] as f32).collect()
    };
    let mut scores = [0.0f64; 3];
    for (c, score) in scores.iter_mut().enumerate() {
        let map = ssim_map(&plane(a, c), &plane(b, c), width, height)?;
        let (mut sum, mut count, mut all) = (0.0f64, 0usize, 0.0f64);
        for y in 0..map.height {
            for x in 0..map.width {
                let v = map.values[y * map.width + x] as f64;
                all += v;
                if region.get((y + RADIUS) * width + x + RADIUS) == Some(&true) {
                    sum += v;
                    count += 1;
                }
            }
        }
        *score = if count > 0 {
            sum / count as f64
        } else {
            all / (map.width * map.height) as f64
        };
    }
    Ok(ColourSsim {
        red: scores[0],
        green: scores[1],
        blue: scores[2],
    })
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
}
