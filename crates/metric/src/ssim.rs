//! Canonical SSIM (Wang et al. 2004), computed the way scikit-image's `structural_similarity`
//! does with `gaussian_weights=True, sigma=1.5, use_sample_covariance=False, data_range=255`.
//!
//! Definition: an 11x11 Gaussian window (sigma 1.5; skimage's truncate 3.5 gives radius 5),
//! weights normalised to sum 1, K1 = 0.01, K2 = 0.03, L = 255, population (not sample)
//! covariance. skimage filters with `mode='reflect'` and then crops 5 pixels from every border
//! before taking the mean; the pixels it keeps only ever see interior samples, so a "valid"
//! convolution over the (w-10)x(h-10) interior gives the same mean without any padding.
//!
//! Implementation: four moment maps, a, b, a*a + b*b and (a-b)^2, are filtered separably:
//! an 11-tap horizontal pass per input row into a 14-row ring buffer, then an 11-tap vertical
//! pass that produces four output rows at a time (they share 10 of their 14 input rows), in
//! chunks of 64 columns that go straight on to the SSIM formula (`filter.rs`). Those
//! four maps carry everything SSIM needs, one fewer than skimage's five (see below). All
//! filtering is f32 over contiguous rows (so it auto-vectorises) with no allocation per pixel;
//! only the sums for the mean are f64.
//!
//! Threads: the map is cut into bands of consecutive rows, one per core (`std::thread::scope`;
//! small images stay on one thread), each band re-reading the 10 image rows its window needs
//! beyond its own. Every map value is computed by the same operations whatever band it falls
//! in, and rows' sums are added in row order afterwards, so the result does not depend on the
//! number of threads by a single bit. The scratch (ring and row buffers) is kept per calling
//! thread between calls, so grading many images allocates it once.
//!
//! One pass serves grading: each map row's sum over the whole row and over the drawn region
//! are taken as the row comes out ([`ssim_rgb_region_and_whole`]), so the graded score and
//! the whole-image figure cost one SSIM map per channel, not two.
//!
//! Numerics:
//! * Cancellation: a variance computed as E[x^2] - E[x]^2 in f32 loses bits when the values
//!   are large relative to their spread, and in flat regions that error is the same in every
//!   window, so it does not average out. Two measures keep us within ~1e-7 of skimage's
//!   float64 result (see tests/ssim_agreement.rs):
//!   - Both planes are shifted by one shared integer (the rounded mean of both planes) before
//!     moments are formed. Second moments do not change under a common shift, the means are
//!     shifted back for the luminance term, and integer samples and their squares stay exact.
//!   - The contrast-structure term uses 2 cov(a, b) = var(a) + var(b) - var(a - b), i.e.
//!     (2 cov + C2) / (var a + var b + C2) = 1 - var(a - b) / (var a + var b + C2).
//!     var(a - b) is formed from the differences, which are small when the images are close,
//!     so it is accurate; the cancellation-prone denominator only scales that small term.
//!     (This is why the maps are a*a + b*b and (a-b)^2 instead of a*a, b*b and a*b.)
//! * Identical inputs give exactly 1.0: with a == b, a - b is exactly 0 so var(a - b) is 0,
//!   the filtered means are bitwise equal, and `ssim_pixel` orders its operations so that the
//!   numerator and denominator are then the same rounded values (`(2*ux)*uy` is an exact
//!   doubling of `ux*ux`, as is `ux*ux + uy*uy`). Each pixel's ratio is exactly 1 and the mean
//!   of ones is exactly 1. Every step is also symmetric in a and b (a - b only ever appears
//!   squared or as `mx - my` squared), so ssim(a, b) == ssim(b, a) bitwise.
//! * Each pixel's value is clamped to [-1, 1], its mathematical range, so rounding can never
//!   push a score past 1. The denominators are always positive (about C1 * C2 at least;
//!   rounding errors are far below C2), so no NaN arises from finite inputs in 0..=255.
//!
//! Agreement with scikit-image (float64) is checked by `tests/ssim_agreement.rs`.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::filter::{
    fast_sum, row_sums, run_bands, threads_for, Band, Channel, Planes, Rows, Sink, Workspace,
    RADIUS, THREADS, WIN,
};
use crate::simd;

/// Why an SSIM could not be computed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SsimError {
    /// The two images have different dimensions (width, height).
    SizeMismatch { a: (u32, u32), b: (u32, u32) },
    /// The image is smaller than the 11x11 SSIM window in at least one direction.
    TooSmall { width: usize, height: usize },
    /// A plane's buffer length is not `width * height` (plane API only).
    PlaneLength {
        width: usize,
        height: usize,
        a: usize,
        b: usize,
    },
}

impl fmt::Display for SsimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SsimError::SizeMismatch { a, b } => write!(
                f,
                "images differ in size ({}x{} vs {}x{}); SSIM compares pixel by pixel, so render \
                 the output at the reference image's size (or re-bless the reference)",
                a.0, a.1, b.0, b.1
            ),
            SsimError::TooSmall { width, height } => write!(
                f,
                "image is {width}x{height}, smaller than SSIM's 11x11 window; render at least \
                 11x11 pixels (the score averages over the (width-10)x(height-10) interior, so \
                 larger images give a more meaningful score)"
            ),
            SsimError::PlaneLength {
                width,
                height,
                a,
                b,
            } => write!(
                f,
                "SSIM planes must hold width*height values for {width}x{height}, but got {a} \
                 and {b}; pass one row-major value per pixel for each plane"
            ),
        }
    }
}

impl std::error::Error for SsimError {}

/// Per-pixel SSIM over the valid interior: `values[y * width + x]` is the SSIM of the window
/// centred on input pixel (x + 5, y + 5). `width`/`height` are the input's minus 10.
#[derive(Debug, Clone, PartialEq)]
pub struct SsimMap {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f32>,
}

/// Per-channel SSIM of two colour images (alpha ignored).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColourSsim {
    pub red: f64,
    pub green: f64,
    pub blue: f64,
}

impl ColourSsim {
    /// The grade score: the lowest channel, so that a colour error in one channel cannot hide
    /// behind two good ones (a red/blue swap must fail).
    pub fn score(&self) -> f64 {
        self.red.min(self.green).min(self.blue)
    }

    /// The mean of the three channels, which is what skimage reports with `channel_axis=-1`.
    pub fn mean(&self) -> f64 {
        (self.red + self.green + self.blue) / 3.0
    }
}

/// Mean canonical SSIM of one plane of values in 0..=255 (row-major, width*height).
pub fn ssim_plane(a: &[f32], b: &[f32], width: usize, height: usize) -> Result<f64, SsimError> {
    check_plane(a, b, width, height)?;
    let shift = shift_for(fast_sum(a) + fast_sum(b), a.len());
    let (ow, oh) = (width - 2 * RADIUS, height - 2 * RADIUS);
    let planes = Planes { a, b, width };
    let mut rows = vec![0.0f64; oh];
    run_bands(&mut rows, 1, threads_for(ow, oh), |work, first, band| {
        let count = band.len();
        let sink = PlaneSums { first, band };
        band_on(work, width, first, count, shift, &planes, sink);
    });
    Ok(mean_of(in_order(&rows), width, height))
}

/// Per-pixel SSIM map over the valid interior ((w-10) x (h-10)), for difference heatmaps.
pub fn ssim_map(a: &[f32], b: &[f32], width: usize, height: usize) -> Result<SsimMap, SsimError> {
    check_plane(a, b, width, height)?;
    let (ow, oh) = (width - 2 * RADIUS, height - 2 * RADIUS);
    let mut values = vec![0.0f32; ow * oh];
    let shift = shift_for(fast_sum(a) + fast_sum(b), a.len());
    let planes = Planes { a, b, width };
    run_bands(&mut values, ow, threads_for(ow, oh), |work, first, band| {
        let count = band.len() / ow;
        let sink = MapRows { first, band, ow };
        band_on(work, width, first, count, shift, &planes, sink);
    });
    Ok(SsimMap {
        width: ow,
        height: oh,
        values,
    })
}

/// Colour SSIM of two RGBA8 images: SSIM of R, G and B planes separately (alpha ignored).
pub fn ssim_rgb(a: &image::RgbaImage, b: &image::RgbaImage) -> Result<ColourSsim, SsimError> {
    rgb_over(a, b, None).map(|(whole, _)| whole)
}

/// [`ssim_rgb`] averaged only over the map pixels whose image pixel is true in `region` (one
/// entry per image pixel, row-major); with no such pixel, over the whole map. The same filter
/// as [`ssim_rgb`], summed as rows come out: no map and no plane copies.
pub fn ssim_rgb_region(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    region: &[bool],
) -> Result<ColourSsim, SsimError> {
    rgb_over(a, b, Some(region)).map(|(_, inside)| inside)
}

/// [`ssim_rgb_region`] and [`ssim_rgb`] from one pass: `(over the region, whole image)`. Both
/// averages come from the same SSIM map, computed once per channel.
pub fn ssim_rgb_region_and_whole(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    region: &[bool],
) -> Result<(ColourSsim, ColourSsim), SsimError> {
    rgb_over(a, b, Some(region)).map(|(whole, inside)| (inside, whole))
}

/// Runs `f` with every SSIM computed on this thread split into `threads` row bands (at least
/// one, at most one per map row), each on its own thread, whatever the machine has and however
/// small the image: `harness bench` uses it for its one-core figures, tests to check that the
/// bands change no bit.
pub fn with_threads<R>(threads: usize, f: impl FnOnce() -> R) -> R {
    let before = THREADS.with(|t| t.replace(Some(threads.max(1))));
    let out = f();
    THREADS.with(|t| t.set(before));
    out
}

/// How many threads an SSIM of a `width` x `height` image uses on this thread: the cores
/// available (at most 8) or [`with_threads`]'s number, fewer for small images.
pub fn threads(width: usize, height: usize) -> usize {
    if width < WIN || height < WIN {
        return 1;
    }
    threads_for(width - 2 * RADIUS, height - 2 * RADIUS)
}

/// The SSIM map's sums over one output row, per channel: all of it, and over the region.
#[derive(Debug, Clone, Copy, Default)]
struct RowSums {
    total: [f64; 3],
    inside: [f64; 3],
}

/// The whole-image and the region means per channel (the region's is the whole one where
/// the region is missing or holds no interior pixel).
fn rgb_over(
    a: &image::RgbaImage,
    b: &image::RgbaImage,
    region: Option<&[bool]>,
) -> Result<(ColourSsim, ColourSsim), SsimError> {
    if a.dimensions() != b.dimensions() {
        return Err(SsimError::SizeMismatch {
            a: a.dimensions(),
            b: b.dimensions(),
        });
    }
    let (width, height) = (a.width() as usize, a.height() as usize);
    if width < WIN || height < WIN {
        return Err(SsimError::TooSmall { width, height });
    }
    let (ow, oh) = (width - 2 * RADIUS, height - 2 * RADIUS);
    // Rows are converted from the interleaved RGBA buffer as they are needed, so no plane
    // copies are made; one workspace per band serves all three channels.
    let (raw_a, raw_b) = (a.as_raw(), b.as_raw());
    // Integer channel sums are exact, and cheap, for the cancellation shift.
    let (sums_a, sums_b) = (channel_sums(raw_a), channel_sums(raw_b));
    let shifts: [f32; 3] =
        std::array::from_fn(|c| shift_for((sums_a[c] + sums_b[c]) as f64, width * height));
    // Map row r is centred on image row r + RADIUS, column x on x + RADIUS.
    let mask = |r: usize| {
        let start = (r + RADIUS) * width + RADIUS;
        region.and_then(|m| m.get(start..start + ow))
    };
    let mut rows = vec![RowSums::default(); oh];
    run_bands(&mut rows, 1, threads_for(ow, oh), |work, first, band| {
        let count = band.len();
        let (a, b) = (raw_a.as_slice(), raw_b.as_slice());
        let red = Channel::<0> { a, b, width };
        band_on(
            work,
            width,
            first,
            count,
            shifts[0],
            &red,
            ChannelSums::new(first, band, 0, region, width),
        );
        let green = Channel::<1> { a, b, width };
        band_on(
            work,
            width,
            first,
            count,
            shifts[1],
            &green,
            ChannelSums::new(first, band, 1, region, width),
        );
        let blue = Channel::<2> { a, b, width };
        band_on(
            work,
            width,
            first,
            count,
            shifts[2],
            &blue,
            ChannelSums::new(first, band, 2, region, width),
        );
    });
    let count: usize = (0..oh)
        .filter_map(mask)
        .map(|m| m.iter().filter(|&&inside| inside).count())
        .sum();
    let channel = |c: usize, inside: bool| {
        let whole = mean_of(in_order(rows.iter().map(|s| s.total[c])), width, height);
        if inside && count > 0 {
            in_order(rows.iter().map(|s| s.inside[c])) / count as f64
        } else {
            whole
        }
    };
    let colour = |inside: bool| ColourSsim {
        red: channel(0, inside),
        green: channel(1, inside),
        blue: channel(2, inside),
    };
    Ok((colour(false), colour(true)))
}

/// Runs one band of the filter at the best vector width ([`simd::run`]).
fn band_on<R: Rows, S: Sink>(
    work: &mut Workspace,
    width: usize,
    first: usize,
    count: usize,
    shift: f32,
    rows: &R,
    sink: S,
) {
    simd::run(Band {
        work,
        width,
        first,
        count,
        shift,
        rows,
        sink,
    });
}

/// Each map row's sum, for [`ssim_plane`].
struct PlaneSums<'a> {
    first: usize,
    band: &'a mut [f64],
}

impl Sink for PlaneSums<'_> {
    #[inline(always)]
    fn take(&mut self, r: usize, values: &[f32]) {
        self.band[r - self.first] = fast_sum(values);
    }
}

/// The map itself, for [`ssim_map`].
struct MapRows<'a> {
    first: usize,
    band: &'a mut [f32],
    ow: usize,
}

impl Sink for MapRows<'_> {
    #[inline(always)]
    fn take(&mut self, r: usize, values: &[f32]) {
        self.band[(r - self.first) * self.ow..][..self.ow].copy_from_slice(values);
    }
}

/// Channel `c`'s sums of each map row, over all of it and over the region, for [`rgb_over`].
struct ChannelSums<'a> {
    first: usize,
    band: &'a mut [RowSums],
    c: usize,
    region: Option<&'a [bool]>,
    width: usize,
}

impl<'a> ChannelSums<'a> {
    fn new(
        first: usize,
        band: &'a mut [RowSums],
        c: usize,
        region: Option<&'a [bool]>,
        width: usize,
    ) -> Self {
        ChannelSums {
            first,
            band,
            c,
            region,
            width,
        }
    }
}

impl Sink for ChannelSums<'_> {
    #[inline(always)]
    fn take(&mut self, r: usize, values: &[f32]) {
        // Map row r is centred on image row r + RADIUS, column x on x + RADIUS.
        let start = (r + RADIUS) * self.width + RADIUS;
        let mask = self.region.and_then(|m| m.get(start..start + values.len()));
        let (total, inside) = row_sums(values, mask);
        let sums = &mut self.band[r - self.first];
        sums.total[self.c] = total;
        sums.inside[self.c] = inside;
    }
}

/// The sum of per-row sums, top to bottom: the same order whatever the bands were, so the
/// result does not depend on the number of threads.
fn in_order(rows: impl IntoIterator<Item = impl std::borrow::Borrow<f64>>) -> f64 {
    rows.into_iter().fold(0.0, |total, s| total + *s.borrow())
}

/// Per-channel sums (R, G, B) of an RGBA8 buffer, at the best vector width ([`simd`]).
fn channel_sums(raw: &[u8]) -> [u64; 3] {
    simd::run(ChannelTotals(raw))
}

/// Per-channel sums (R, G, B) of an RGBA8 buffer. Blocks of 65536 pixels are summed in u32
/// lanes, 16 pixels at a time (each read as one little-endian u32 word, its channels masked
/// out), which vectorises and cannot overflow (255 * 4096 per lane < 2^32); the lanes of
/// each channel are then added up in u64. Integer sums: exact in any order.
struct ChannelTotals<'a>(&'a [u8]);

/// Pixels a ChannelTotals lane group covers at a time.
const LANES: usize = 16;

impl simd::Kernel for ChannelTotals<'_> {
    type Output = [u64; 3];
    #[inline(always)]
    fn run(self) -> [u64; 3] {
        let mut total = [0u64; 3];
        for block in self.0.chunks(4 << 16) {
            let mut acc = [[0u32; LANES]; 3];
            let (pixels, _) = block.as_chunks::<4>();
            let (groups, rest) = pixels.as_chunks::<LANES>();
            for group in groups {
                for (i, px) in group.iter().enumerate() {
                    let w = u32::from_le_bytes(*px);
                    for (c, lanes) in acc.iter_mut().enumerate() {
                        lanes[i] += (w >> (8 * c)) & 0xff;
                    }
                }
            }
            for (i, px) in rest.iter().enumerate() {
                for (c, lanes) in acc.iter_mut().enumerate() {
                    lanes[i] += u32::from(px[c]);
                }
            }
            for (t, lanes) in total.iter_mut().zip(&acc) {
                *t += lanes.iter().map(|&v| u64::from(v)).sum::<u64>();
            }
        }
        total
    }
}

fn check_plane(a: &[f32], b: &[f32], width: usize, height: usize) -> Result<(), SsimError> {
    if width < WIN || height < WIN {
        return Err(SsimError::TooSmall { width, height });
    }
    match width.checked_mul(height) {
        Some(n) if n == a.len() && n == b.len() => Ok(()),
        _ => Err(SsimError::PlaneLength {
            width,
            height,
            a: a.len(),
            b: b.len(),
        }),
    }
}

/// The shared cancellation shift: the mean of both planes, rounded to an integer so that
/// integer samples stay exact after shifting. Symmetric in a and b.
fn shift_for(sum_of_both: f64, pixels: usize) -> f32 {
    (sum_of_both / (2 * pixels) as f64).round() as f32
}

/// The mean of the SSIM map from its sum. A map of ones sums to an exact integer, so
/// identical inputs give exactly 1.0 here.
fn mean_of(total: f64, width: usize, height: usize) -> f64 {
    total / ((width - 2 * RADIUS) * (height - 2 * RADIUS)) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{half_kernel, SIGMA};

    /// A deterministic pseudo-random generator (xorshift), so tests need no extra crates.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// A coloured image whose channels carry different structure, like a rendered scene.
    fn coloured(width: u32, height: u32) -> image::RgbaImage {
        image::RgbaImage::from_fn(width, height, |x, y| {
            let (fx, fy) = (x as f32, y as f32);
            let r = 255.0 * fx / (width - 1) as f32;
            let g = 128.0 + 100.0 * (fx / 3.0).sin() * (fy / 4.0).cos();
            let b = 255.0 * (1.0 - fy / (height - 1) as f32);
            image::Rgba([r as u8, g as u8, b as u8, 255])
        })
    }

    fn noise_plane(rng: &mut Rng, n: usize) -> Vec<f32> {
        (0..n).map(|_| rng.below(256) as f32).collect()
    }

    #[test]
    fn identical_is_exactly_one() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        for (w, h) in [(11, 11), (37, 23), (64, 64)] {
            let a = noise_plane(&mut rng, w * h);
            assert_eq!(ssim_plane(&a, &a, w, h), Ok(1.0), "{w}x{h}");
            let map = ssim_map(&a, &a, w, h).unwrap();
            assert!(map.values.iter().all(|&v| v == 1.0));
        }
        let img = coloured(40, 30);
        let s = ssim_rgb(&img, &img).unwrap();
        assert_eq!(
            s,
            ColourSsim {
                red: 1.0,
                green: 1.0,
                blue: 1.0
            }
        );
        assert_eq!(s.score(), 1.0);
        assert_eq!(s.mean(), 1.0);
    }

    #[test]
    fn constant_and_black_are_exactly_one() {
        for v in [0u8, 1, 128, 254, 255] {
            let img = image::RgbaImage::from_pixel(16, 13, image::Rgba([v, v, v, 0]));
            let s = ssim_rgb(&img, &img).unwrap();
            assert_eq!(s.score(), 1.0, "constant {v}");
            assert!(!s.red.is_nan());
        }
    }

    #[test]
    fn different_constants_are_luminance_only() {
        // With no variance, SSIM is the luminance term (2 ux uy + C1) / (ux^2 + uy^2 + C1).
        let (w, h) = (16, 16);
        let a = vec![100.0f32; w * h];
        let b = vec![140.0f32; w * h];
        let expected =
            (2.0 * 100.0 * 140.0 + 6.5025) / (100.0f64.powi(2) + 140.0f64.powi(2) + 6.5025);
        let got = ssim_plane(&a, &b, w, h).unwrap();
        assert!((got - expected).abs() < 1e-6, "{got} vs {expected}");
    }

    #[test]
    fn size_mismatch_and_too_small() {
        let a = image::RgbaImage::new(20, 20);
        let b = image::RgbaImage::new(20, 21);
        let err = ssim_rgb(&a, &b).unwrap_err();
        assert_eq!(
            err,
            SsimError::SizeMismatch {
                a: (20, 20),
                b: (20, 21)
            }
        );
        assert!(err.to_string().contains("20x20 vs 20x21"));

        let small = image::RgbaImage::new(10, 40);
        assert_eq!(
            ssim_rgb(&small, &small),
            Err(SsimError::TooSmall {
                width: 10,
                height: 40
            })
        );
        let p = vec![0.0f32; 11 * 10];
        assert_eq!(
            ssim_plane(&p, &p, 11, 10),
            Err(SsimError::TooSmall {
                width: 11,
                height: 10
            })
        );
        assert!(ssim_map(&p, &p, 11, 10).is_err());

        let p = vec![0.0f32; 12 * 12];
        let q = vec![0.0f32; 12 * 12 - 1];
        assert!(matches!(
            ssim_plane(&p, &q, 12, 12),
            Err(SsimError::PlaneLength { .. })
        ));
    }

    #[test]
    fn red_blue_swap_scores_low() {
        let a = coloured(48, 40);
        let mut b = a.clone();
        for px in b.pixels_mut() {
            px.0.swap(0, 2);
        }
        let s = ssim_rgb(&a, &b).unwrap();
        assert_eq!(s.green, 1.0);
        assert!(s.red < 0.5 && s.blue < 0.5, "{s:?}");
        assert!(s.score() < 0.5, "{s:?}");
    }

    #[test]
    fn plus_minus_one_noise_scores_high() {
        let a = coloured(64, 48);
        let mut b = a.clone();
        let mut rng = Rng(12345);
        for px in b.pixels_mut() {
            for c in &mut px.0[..3] {
                *c = (i32::from(*c) + rng.below(3) as i32 - 1).clamp(0, 255) as u8;
            }
        }
        let s = ssim_rgb(&a, &b).unwrap();
        assert!(s.score() > 0.98, "{s:?}");
        assert!(s.score() < 1.0, "{s:?}");
    }

    #[test]
    fn symmetric() {
        let mut rng = Rng(777);
        let (w, h) = (29, 41);
        let a = noise_plane(&mut rng, w * h);
        let b: Vec<f32> = a
            .iter()
            .map(|&v| (v * 0.7 + rng.below(40) as f32).min(255.0))
            .collect();
        assert_eq!(
            ssim_plane(&a, &b, w, h).unwrap(),
            ssim_plane(&b, &a, w, h).unwrap()
        );
        assert_eq!(ssim_map(&a, &b, w, h), ssim_map(&b, &a, w, h));
    }

    #[test]
    fn map_has_interior_size_and_mean_matches() {
        let mut rng = Rng(4242);
        let (w, h) = (30, 17);
        let a = noise_plane(&mut rng, w * h);
        let b = noise_plane(&mut rng, w * h);
        let map = ssim_map(&a, &b, w, h).unwrap();
        assert_eq!((map.width, map.height, map.values.len()), (20, 7, 140));
        let mean: f64 = map.values.iter().map(|&v| f64::from(v)).sum::<f64>() / 140.0;
        assert!((mean - ssim_plane(&a, &b, w, h).unwrap()).abs() < 1e-12);
        assert!(map.values.iter().all(|v| (-1.0..=1.0).contains(v)));
    }

    /// The textbook definition, straight from the paper in f64: a full 2-D 11x11 window per
    /// output pixel, covariance as E[ab] - E[a]E[b]. Slow, but independent of the separable,
    /// ring-buffered, grouped-row, chunked and var(a - b) machinery above.
    fn naive_map(a: &[f32], b: &[f32], width: usize, height: usize) -> Vec<f64> {
        let g: Vec<f64> = (0..WIN)
            .map(|i| (-((i as f64 - 5.0).powi(2)) / (2.0 * SIGMA * SIGMA)).exp())
            .collect();
        let norm: f64 = g.iter().sum::<f64>().powi(2);
        let (c1, c2) = ((0.01f64 * 255.0).powi(2), (0.03f64 * 255.0).powi(2));
        let mut out = Vec::new();
        for oy in 0..height - 10 {
            for ox in 0..width - 10 {
                let (mut ux, mut uy, mut uxx, mut uyy, mut uxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
                for j in 0..WIN {
                    for i in 0..WIN {
                        let k = g[i] * g[j] / norm;
                        let p = (oy + j) * width + ox + i;
                        let (x, y) = (f64::from(a[p]), f64::from(b[p]));
                        ux += k * x;
                        uy += k * y;
                        uxx += k * x * x;
                        uyy += k * y * y;
                        uxy += k * x * y;
                    }
                }
                let (vx, vy, vxy) = (uxx - ux * ux, uyy - uy * uy, uxy - ux * uy);
                out.push(
                    (2.0 * ux * uy + c1) * (2.0 * vxy + c2)
                        / ((ux * ux + uy * uy + c1) * (vx + vy + c2)),
                );
            }
        }
        out
    }

    #[test]
    fn matches_naive_definition() {
        let mut rng = Rng(31337);
        // Map heights 1, 2, 14 and 11 exercise groups of 4 and the last 1, 2 and 3 rows; map
        // widths 1, 2, 9 and 23, a last chunk that reaches past the row.
        for (w, h) in [(11, 11), (12, 12), (19, 24), (33, 21)] {
            let a = noise_plane(&mut rng, w * h);
            let b: Vec<f32> = a
                .iter()
                .map(|&v| (v * 0.8 + rng.below(60) as f32).min(255.0))
                .collect();
            let ours = ssim_map(&a, &b, w, h).unwrap();
            let want = naive_map(&a, &b, w, h);
            assert_eq!(ours.values.len(), want.len());
            for (i, (&o, &n)) in ours.values.iter().zip(&want).enumerate() {
                assert!((f64::from(o) - n).abs() < 1e-5, "{w}x{h} #{i}: {o} vs {n}");
            }
        }
    }

    #[test]
    fn kernel_is_normalised() {
        let w = half_kernel();
        let sum: f64 =
            2.0 * w[..RADIUS].iter().map(|&v| f64::from(v)).sum::<f64>() + f64::from(w[RADIUS]);
        assert!((sum - 1.0).abs() < 1e-6);
    }
}
