//! Cheaper or different image metrics a grader could use instead of canonical SSIM, each scored
//! the way grading scores (lowest channel, over the drawn region where the metric has a map),
//! so that `harness tradeoff` can put what each one saves in time beside what it gets wrong.

use super::region::region_ssim;
use super::ssim::{ssim_map, ssim_rgb};
use image::RgbaImage;

/// The SSIM window's radius, and the region's growth (as `compare::picture` grows it).
const RADIUS: usize = 5;

/// One metric a grader could grade with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetricVariant {
    /// What grading uses: canonical SSIM over the drawn region, lowest channel.
    Canonical,
    /// Canonical SSIM averaged over the whole image (the background votes).
    WholeImage,
    /// Canonical SSIM windows evaluated only on every k-th pixel in each direction.
    Stride(usize),
    /// Canonical SSIM of both images box-downscaled by k.
    Downscaled(usize),
    /// Wang's formula on non-overlapping 8x8 tiles with a uniform window (properly normalised).
    Tiles8,
    /// Canonical SSIM of the BT.601 luma plane only.
    Luma,
    /// image-compare 0.5 `gray_similarity_structure` (MSSIMSimple) per channel, lowest.
    ImageCompareGray,
    /// image-compare 0.5 `rgb_hybrid_compare` (SSIM on Y, RMS on U and V).
    ImageCompareHybrid,
}

impl MetricVariant {
    /// Every variant the trade-off report measures, canonical first.
    pub const ALL: [MetricVariant; 10] = [
        MetricVariant::Canonical,
        MetricVariant::WholeImage,
        MetricVariant::Stride(2),
        MetricVariant::Stride(4),
        MetricVariant::Downscaled(2),
        MetricVariant::Downscaled(4),
        MetricVariant::Tiles8,
        MetricVariant::Luma,
        MetricVariant::ImageCompareGray,
        MetricVariant::ImageCompareHybrid,
    ];

    /// A short name for tables and figure names.
    pub fn name(self) -> String {
        match self {
            MetricVariant::Canonical => "canonical".into(),
            MetricVariant::WholeImage => "canonical-whole-image".into(),
            MetricVariant::Stride(k) => format!("stride-{k}"),
            MetricVariant::Downscaled(k) => format!("downscaled-{k}x"),
            MetricVariant::Tiles8 => "tiles-8x8".into(),
            MetricVariant::Luma => "luma-only".into(),
            MetricVariant::ImageCompareGray => "image-compare-per-channel".into(),
            MetricVariant::ImageCompareHybrid => "image-compare-hybrid".into(),
        }
    }

    /// The score of `actual` against `expected` (the reference, whose corner is the
    /// background), or why there is none (too small, sizes differ).
    pub fn score(self, actual: &RgbaImage, expected: &RgbaImage) -> Result<f64, String> {
        if actual.dimensions() != expected.dimensions() {
            return Err("sizes differ".into());
        }
        // Every variant needs one whole window (the downscaled ones, one after shrinking,
        // which `ssim_map` checks); below that there is no score, not a NaN.
        let (w, h) = actual.dimensions();
        if w < 11 || h < 11 {
            return Err(format!(
                "the image is {w}x{h}, smaller than the 11x11 SSIM window"
            ));
        }
        let region = || drawn_region(actual, expected);
        let err = |e: super::ssim::SsimError| e.to_string();
        match self {
            MetricVariant::Canonical => region_ssim(actual, expected, &region())
                .map(|s| s.score())
                .map_err(err),
            MetricVariant::WholeImage => ssim_rgb(actual, expected).map(|s| s.score()).map_err(err),
            MetricVariant::Stride(k) => Ok(lowest(|c| strided(actual, expected, c, k, &region()))),
            MetricVariant::Downscaled(k) => downscaled(actual, expected, k, &region()),
            MetricVariant::Tiles8 => Ok(lowest(|c| tiles8(actual, expected, c, &region()))),
            MetricVariant::Luma => {
                let (w, h) = (actual.width() as usize, actual.height() as usize);
                let map = ssim_map(&luma(actual), &luma(expected), w, h).map_err(err)?;
                Ok(region_mean(&map.values, map.width, w, &region(), 1))
            }
            MetricVariant::ImageCompareGray => {
                let mut worst = f64::INFINITY;
                for c in 0..3 {
                    let s = image_compare::gray_similarity_structure(
                        &image_compare::Algorithm::MSSIMSimple,
                        &channel_image(actual, c),
                        &channel_image(expected, c),
                    )
                    .map_err(|e| e.to_string())?;
                    worst = worst.min(s.score);
                }
                Ok(worst)
            }
            MetricVariant::ImageCompareHybrid => image_compare::rgb_hybrid_compare(
                &image::DynamicImage::ImageRgba8(actual.clone()).to_rgb8(),
                &image::DynamicImage::ImageRgba8(expected.clone()).to_rgb8(),
            )
            .map(|s| s.score)
            .map_err(|e| e.to_string()),
        }
    }
}

/// The region grading averages over: drawn in either image, grown by the window radius.
pub fn drawn_region(actual: &RgbaImage, expected: &RgbaImage) -> Vec<bool> {
    super::region::graded_region(actual, expected)
}

fn lowest(f: impl Fn(usize) -> f64) -> f64 {
    (0..3).map(f).fold(f64::INFINITY, f64::min)
}

/// Mean of an interior SSIM map (`map_width` wide, for an image `width` wide) over the region;
/// `step` is the image pixels per map pixel. With no region pixel, the mean of the whole map.
fn region_mean(map: &[f32], map_width: usize, width: usize, region: &[bool], step: usize) -> f64 {
    let (mut sum, mut n, mut all) = (0.0f64, 0usize, 0.0f64);
    for (i, &v) in map.iter().enumerate() {
        let (x, y) = (i % map_width, i / map_width);
        let v = f64::from(v);
        all += v;
        if region.get(((y + RADIUS) * width + x + RADIUS) * step) == Some(&true) {
            sum += v;
            n += 1;
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        all / map.len().max(1) as f64
    }
}

fn channel_image(img: &RgbaImage, c: usize) -> image::GrayImage {
    image::GrayImage::from_fn(img.width(), img.height(), |x, y| {
        image::Luma([img.get_pixel(x, y)[c]])
    })
}

fn luma(img: &RgbaImage) -> Vec<f32> {
    img.pixels()
        .map(|p| 0.299 * f32::from(p[0]) + 0.587 * f32::from(p[1]) + 0.114 * f32::from(p[2]))
        .collect()
}

/// The normalised 11-tap Gaussian (sigma 1.5), in f64.
fn gaussian() -> [f64; 11] {
    let g: [f64; 11] = std::array::from_fn(|i| {
        let x = i as f64 - 5.0;
        (-x * x / (2.0 * 1.5 * 1.5)).exp()
    });
    let sum: f64 = g.iter().sum();
    g.map(|v| v / sum)
}

/// Wang's SSIM from the five moments.
fn ssim_of(ux: f64, uy: f64, xx: f64, yy: f64, xy: f64) -> f64 {
    let (c1, c2) = (6.5025, 58.5225);
    let (vx, vy, cxy) = (xx - ux * ux, yy - uy * uy, xy - ux * uy);
    ((2.0 * ux * uy + c1) * (2.0 * cxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2))
}

/// Canonical SSIM windows centred on every k-th pixel of the interior only, each evaluated
/// separably (11 horizontal taps on the 11 rows it covers, then 11 vertical), over the region.
fn strided(a: &RgbaImage, b: &RgbaImage, c: usize, k: usize, region: &[bool]) -> f64 {
    let (w, h) = (a.width() as usize, a.height() as usize);
    let g = gaussian();
    let (ra, rb) = (a.as_raw(), b.as_raw());
    let at = |raw: &[u8], x: usize, y: usize| f64::from(raw[4 * (y * w + x) + c]);
    let (mut sum, mut n, mut all, mut count) = (0.0, 0usize, 0.0, 0usize);
    for oy in (0..h - 10).step_by(k) {
        for ox in (0..w - 10).step_by(k) {
            let mut m = [0.0f64; 5];
            for (j, gj) in g.iter().enumerate() {
                let mut r = [0.0f64; 5];
                for (i, gi) in g.iter().enumerate() {
                    let (x, y) = (at(ra, ox + i, oy + j), at(rb, ox + i, oy + j));
                    r[0] += gi * x;
                    r[1] += gi * y;
                    r[2] += gi * x * x;
                    r[3] += gi * y * y;
                    r[4] += gi * x * y;
                }
                for (mi, ri) in m.iter_mut().zip(r) {
                    *mi += gj * ri;
                }
            }
            let s = ssim_of(m[0], m[1], m[2], m[3], m[4]);
            all += s;
            count += 1;
            if region[(oy + RADIUS) * w + ox + RADIUS] {
                sum += s;
                n += 1;
            }
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        all / count as f64
    }
}

/// Both images averaged over k x k blocks (fractional values kept), then canonical SSIM per
/// channel over the downscaled region (a block is in it if any of its pixels is).
fn downscaled(a: &RgbaImage, b: &RgbaImage, k: usize, region: &[bool]) -> Result<f64, String> {
    let (w, h) = (a.width() as usize, a.height() as usize);
    let (dw, dh) = (w / k, h / k);
    let shrink = |img: &RgbaImage, c: usize| -> Vec<f32> {
        let raw = img.as_raw();
        let mut out = vec![0.0f32; dw * dh];
        for y in 0..dh * k {
            for x in 0..dw * k {
                out[(y / k) * dw + x / k] += f32::from(raw[4 * (y * w + x) + c]);
            }
        }
        let scale = 1.0 / (k * k) as f32;
        out.iter_mut().for_each(|v| *v *= scale);
        out
    };
    let mut small_region = vec![false; dw * dh];
    for y in 0..dh * k {
        for x in 0..dw * k {
            small_region[(y / k) * dw + x / k] |= region[y * w + x];
        }
    }
    let mut worst = f64::INFINITY;
    for c in 0..3 {
        let map = ssim_map(&shrink(a, c), &shrink(b, c), dw, dh).map_err(|e| e.to_string())?;
        worst = worst.min(region_mean(&map.values, map.width, dw, &small_region, 1));
    }
    Ok(worst)
}

/// Non-overlapping 8x8 tiles, uniform weights, population covariance, the canonical constants;
/// the mean over tiles that touch the region.
fn tiles8(a: &RgbaImage, b: &RgbaImage, c: usize, region: &[bool]) -> f64 {
    let (w, h) = (a.width() as usize, a.height() as usize);
    let (ra, rb) = (a.as_raw(), b.as_raw());
    let (mut sum, mut n, mut all, mut count) = (0.0, 0usize, 0.0, 0usize);
    for ty in (0..h - 7).step_by(8) {
        for tx in (0..w - 7).step_by(8) {
            let mut m = [0.0f64; 5];
            let mut touches = false;
            for y in ty..ty + 8 {
                for x in tx..tx + 8 {
                    let i = y * w + x;
                    let (p, q) = (f64::from(ra[4 * i + c]), f64::from(rb[4 * i + c]));
                    m[0] += p;
                    m[1] += q;
                    m[2] += p * p;
                    m[3] += q * q;
                    m[4] += p * q;
                    touches |= region[i];
                }
            }
            let m = m.map(|v| v / 64.0);
            let s = ssim_of(m[0], m[1], m[2], m[3], m[4]);
            all += s;
            count += 1;
            if touches {
                sum += s;
                n += 1;
            }
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        // At least one tile: the caller checked for 11x11.
        all / count as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(shift: u32) -> RgbaImage {
        RgbaImage::from_fn(64, 48, |x, y| {
            let inside = (16 + shift..40 + shift).contains(&x) && (10..36).contains(&y);
            if inside {
                image::Rgba([200, (x * 4) as u8, (y * 5) as u8, 255])
            } else {
                image::Rgba([30, 30, 30, 255])
            }
        })
    }

    #[test]
    fn every_variant_scores_identical_images_one_and_a_moved_shape_lower() {
        let (a, moved) = (scene(0), scene(6));
        for v in MetricVariant::ALL {
            let same = v.score(&a, &a).unwrap();
            assert!((same - 1.0).abs() < 1e-9, "{}: {same}", v.name());
            let diff = v.score(&moved, &a).unwrap();
            assert!(diff < 0.99, "{}: {diff}", v.name());
        }
    }

    #[test]
    fn stride_one_is_canonical() {
        let (a, b) = (scene(0), scene(2));
        let canonical = MetricVariant::Canonical.score(&b, &a).unwrap();
        let stride = MetricVariant::Stride(1).score(&b, &a).unwrap();
        assert!((canonical - stride).abs() < 1e-5, "{canonical} vs {stride}");
    }

    #[test]
    fn the_grown_region_is_the_square_dilation() {
        // The graded region's dilation against the definition, on scattered dots near edges.
        let (w, h, r) = (37i64, 23i64, 5i64);
        let dots = [(0, 0), (36, 22), (10, 3), (20, 20), (30, 11), (5, 17)];
        let img = |skip: usize| {
            RgbaImage::from_fn(w as u32, h as u32, |x, y| {
                let on = dots
                    .iter()
                    .skip(skip)
                    .step_by(2)
                    .any(|&(dx, dy)| (dx, dy) == (x as i64, y as i64));
                image::Rgba(if on {
                    [255, 255, 255, 255]
                } else {
                    [0, 0, 0, 255]
                })
            })
        };
        let (a, b) = (img(0), img(1));
        let grown = crate::region::drawn_either_grown(
            &a,
            &b,
            [0, 0, 0],
            crate::region::DRAWN_LEVELS,
            r as usize,
        );
        for y in 0..h {
            for x in 0..w {
                let want = dots
                    .iter()
                    .any(|&(dx, dy)| (dx - x).abs() <= r && (dy - y).abs() <= r);
                assert_eq!(grown[(y * w + x) as usize], want, "({x}, {y})");
            }
        }
    }
}
