//! The difference heatmap: per pixel, the largest channel difference between two images on a
//! black-blue-red-yellow-white ramp, so that one level of difference is visible and a large one
//! stands out, plus the counts the report prints beside it.

use image::{Rgba, RgbaImage};

/// What the heatmap shows, in numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeatStats {
    /// Pixels whose largest channel difference (R, G, B or A) is non-zero.
    pub differing: u64,
    /// Pixels compared.
    pub total: u64,
    /// The largest channel difference anywhere, in levels (0-255).
    pub max: u8,
}

/// The ramp: 0 black, then blue, red, yellow, white at 255. Differences are scaled by 4 first
/// (as `images::difference` does), so 1-64 levels use the whole ramp.
fn ramp(d: u8) -> Rgba<u8> {
    if d == 0 {
        return Rgba([0, 0, 0, 255]);
    }
    let v = (f32::from(d) * 4.0).min(255.0) / 255.0;
    let stops = [
        (0.0, [0.0, 0.0, 0.0]),
        (0.25, [0.0, 0.2, 1.0]),
        (0.5, [1.0, 0.0, 0.0]),
        (0.75, [1.0, 0.9, 0.0]),
        (1.0, [1.0, 1.0, 1.0]),
    ];
    let i = stops
        .iter()
        .rposition(|(at, _)| *at <= v)
        .unwrap_or(0)
        .min(3);
    let ((a, ca), (b, cb)) = (stops[i], stops[i + 1]);
    let t = ((v - a) / (b - a)).clamp(0.0, 1.0);
    // Even the smallest difference must not be black.
    let t = t.max(if i == 0 { 0.35 } else { 0.0 });
    let mix = |k: usize| ((ca[k] + (cb[k] - ca[k]) * t) * 255.0).round() as u8;
    Rgba([mix(0), mix(1), mix(2), 255])
}

/// The heatmap of `a` against `b` over their common area, and its statistics.
pub fn heatmap(a: &RgbaImage, b: &RgbaImage) -> (RgbaImage, HeatStats) {
    let (w, h) = (a.width().min(b.width()), a.height().min(b.height()));
    let mut stats = HeatStats {
        differing: 0,
        total: u64::from(w) * u64::from(h),
        max: 0,
    };
    let image = RgbaImage::from_fn(w, h, |x, y| {
        let (pa, pb) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
        let d = (0..4).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        if d > 0 {
            stats.differing += 1;
            stats.max = stats.max.max(d);
        }
        ramp(d)
    });
    (image, stats)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_pixels_are_black_and_any_difference_shows() {
        let a = RgbaImage::from_pixel(4, 2, Rgba([10, 20, 30, 255]));
        let mut b = a.clone();
        b.put_pixel(1, 1, Rgba([11, 20, 30, 255]));
        b.put_pixel(2, 0, Rgba([200, 20, 30, 255]));
        let (map, stats) = heatmap(&a, &b);
        assert_eq!(
            stats,
            HeatStats {
                differing: 2,
                total: 8,
                max: 190
            }
        );
        assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0, 255]);
        let small = map.get_pixel(1, 1).0;
        assert!(small[2] > 60, "one level is visibly blue: {small:?}");
        assert_eq!(map.get_pixel(2, 0).0, [255, 255, 255, 255]);
    }
}
