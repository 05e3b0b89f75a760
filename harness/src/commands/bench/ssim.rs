//! SSIM figures for `harness bench`: canonical SSIM (whole image and as grading runs it, over
//! the drawn region) beside image-compare's SSIM, on the same images in the same run, in
//! nanoseconds per pixel per channel.

use super::{median_seconds, BenchFigure};
use crate::compare::picture::graded_ssim;
use crate::metric::ssim::ssim_rgb;
use image::RgbaImage;
use std::hint::black_box;

/// The sizes measured (square).
pub const SIZES: [u32; 4] = [256, 512, 1024, 2048];

/// A rendered-looking pair at `n` x `n`: a smooth background and a shaded disc, and the same
/// with +-1 level noise (what a different GPU's rounding gives) and the disc moved by 2 px.
pub fn pair(n: u32) -> (RgbaImage, RgbaImage) {
    let draw = |dx: f32, noise: bool| {
        let mut state = 0x9e37_79b9_u32;
        RgbaImage::from_fn(n, n, |x, y| {
            let (fx, fy) = (x as f32 / n as f32, y as f32 / n as f32);
            let (cx, cy) = (fx - 0.5 - dx / n as f32, fy - 0.5);
            let inside = cx * cx + cy * cy < 0.09;
            let mut px = if inside {
                [
                    (255.0 * fx) as i32,
                    (128.0 + 100.0 * (fx * 20.0).sin()) as i32,
                    (255.0 * (1.0 - fy)) as i32,
                ]
            } else {
                [40 + (20.0 * fy) as i32, 40, 60]
            };
            if noise {
                for c in &mut px {
                    state ^= state << 13;
                    state ^= state >> 17;
                    state ^= state << 5;
                    *c += (state % 3) as i32 - 1;
                }
            }
            let [r, g, b] = px.map(|c| c.clamp(0, 255) as u8);
            image::Rgba([r, g, b, 255])
        })
    };
    (draw(0.0, false), draw(2.0, true))
}

/// The figures at each size: `ssim/canonical/N`, `ssim/graded/N` (region and mask included),
/// `ssim/image-compare/N` (its gray SSIM on each channel) and `ssim/image-compare-hybrid/N`,
/// all in ns per pixel per channel (the hybrid: per pixel, it reads all three at once).
pub fn figures(sizes: &[u32], repetitions: usize, progress: &dyn Fn(&str)) -> Vec<BenchFigure> {
    let mut out = Vec::new();
    for &n in sizes {
        progress(&format!("SSIM at {n}x{n}"));
        let (a, b) = pair(n);
        let per_channel = 1e9 / (f64::from(n) * f64::from(n) * 3.0);
        let mut push = |what: &str, seconds: f64, scale: f64| {
            out.push(BenchFigure {
                name: format!("ssim/{what}/{n}"),
                value: seconds * scale,
                unit: "ns/px".into(),
            })
        };
        let s = median_seconds(repetitions, || {
            black_box(ssim_rgb(black_box(&a), black_box(&b)).ok());
        });
        push("canonical", s, per_channel);
        let s = median_seconds(repetitions, || {
            black_box(graded_ssim(black_box(&a), black_box(&b)).ok());
        });
        push("graded", s, per_channel);
        let planes = |img: &RgbaImage| -> [image::GrayImage; 3] {
            std::array::from_fn(|c| {
                image::GrayImage::from_fn(n, n, |x, y| image::Luma([img.get_pixel(x, y)[c]]))
            })
        };
        let (pa, pb) = (planes(&a), planes(&b));
        let s = median_seconds(repetitions, || {
            for c in 0..3 {
                black_box(
                    image_compare::gray_similarity_structure(
                        &image_compare::Algorithm::MSSIMSimple,
                        &pa[c],
                        &pb[c],
                    )
                    .ok()
                    .map(|s| s.score),
                );
            }
        });
        push("image-compare", s, per_channel);
        let (ra, rb) = (
            image::DynamicImage::ImageRgba8(a.clone()).to_rgb8(),
            image::DynamicImage::ImageRgba8(b.clone()).to_rgb8(),
        );
        let s = median_seconds(repetitions, || {
            black_box(
                image_compare::rgb_hybrid_compare(&ra, &rb)
                    .ok()
                    .map(|s| s.score),
            );
        });
        push("image-compare-hybrid", s, per_channel);
    }
    out
}
