//! The metric's speed figures, measured side by side in one run: canonical SSIM (on the
//! grading threads, on one, and on the baseline vector path), SSIM as grading runs it (drawn
//! region and all), the drawn region alone, the arithmetic floor, and image-compare's SSIM, in
//! nanoseconds per pixel per channel, with the ratios the targets are stated in. Both
//! `cargo bench -p kata-metric` (benches/ssim.rs) and `harness bench` print these; no test
//! asserts a time.

use crate::region::{drawn_either_grown, graded_and_whole, DRAWN_LEVELS};
use crate::simd::{self, Kernel};
use crate::ssim::{self, ssim_rgb};
use image::RgbaImage;
use std::hint::black_box;
use std::time::Instant;

/// The sizes measured (square).
pub const SIZES: [u32; 4] = [256, 512, 1024, 2048];

/// One measured figure: `ssim/canonical/1024`, its value, `ns/px` or `x`.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
}

/// Seconds for one call of `f`, the median of `repetitions` (after one warm-up).
pub fn median_seconds(repetitions: usize, mut f: impl FnMut()) -> f64 {
    f();
    let mut times: Vec<f64> = (0..repetitions.max(1))
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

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

/// The figures at each size, all in ns per pixel per channel (the hybrid: per pixel, it reads
/// all three at once):
/// - `ssim/canonical/N`: [`ssim_rgb`] on the threads grading uses; `canonical-1-thread` on
///   one; `canonical-avx2-1-thread` and `canonical-sse2-1-thread` on one, on at most AVX2
///   and on the baseline vector path ([`simd`]: the same as `canonical-1-thread` where the
///   CPU has no wider one);
/// - `ssim/graded/N`: what `check` runs, [`graded_and_whole`] (the drawn region, then SSIM
///   over it and over the whole image from one map per channel); `graded-1-thread` on one;
/// - `ssim/region-mask/N`: the drawn region alone, what grading adds to canonical;
/// - `ssim/floor/N`, `floor-1-thread`: [`floor`], on the vector path canonical takes;
/// - `ssim/image-compare/N`: its gray SSIM on each channel (rayon: as many threads as
///   `RAYON_NUM_THREADS` allows; the benches hold it to one); `image-compare-hybrid`;
///
/// then `ssim/ratio/...` (`x`) from the same run, and `ssim/vector-lanes` (the f32 lanes of
/// the path canonical took: 16 AVX-512, 8 AVX2, 4 SSE2).
pub fn figures(sizes: &[u32], repetitions: usize, progress: &dyn Fn(&str)) -> Vec<Figure> {
    let mut out = Vec::new();
    for &n in sizes {
        let (a, b) = pair(n);
        let threads = ssim::threads(n as usize, n as usize);
        progress(&format!(
            "SSIM at {n}x{n} (canonical on {threads} threads, {})",
            simd::path().name()
        ));
        let per_channel = 1e9 / (f64::from(n) * f64::from(n) * 3.0);
        let mut times = std::collections::BTreeMap::new();
        let mut push = |what: &'static str, seconds: f64, scale: f64| {
            times.insert(what, seconds * scale);
            out.push(Figure {
                name: format!("ssim/{what}/{n}"),
                value: seconds * scale,
                unit: "ns/px",
            })
        };
        let time = |f: &mut dyn FnMut()| median_seconds(repetitions, f);
        let one = |f: &mut dyn FnMut()| ssim::with_threads(1, || median_seconds(repetitions, f));
        let mut canonical = || {
            black_box(ssim_rgb(black_box(&a), black_box(&b)).ok());
        };
        push("canonical", time(&mut canonical), per_channel);
        push("canonical-1-thread", one(&mut canonical), per_channel);
        let s = simd::with_path(simd::Path::Avx2, || one(&mut canonical));
        push("canonical-avx2-1-thread", s, per_channel);
        let s = simd::with_baseline(|| one(&mut canonical));
        push("canonical-sse2-1-thread", s, per_channel);
        let mut graded = || {
            black_box(graded_and_whole(black_box(&a), black_box(&b)).ok());
        };
        push("graded", time(&mut graded), per_channel);
        push("graded-1-thread", one(&mut graded), per_channel);
        let corner = b.get_pixel(0, 0);
        let s = time(&mut || {
            black_box(drawn_either_grown(
                black_box(&a),
                black_box(&b),
                [corner[0], corner[1], corner[2]],
                DRAWN_LEVELS,
                5,
            ));
        });
        push("region-mask", s, per_channel);
        let mut scratch = Vec::new();
        let s = time(&mut || {
            black_box(floor(black_box(&a), black_box(&b), threads, &mut scratch));
        });
        push("floor", s, per_channel);
        let s = time(&mut || {
            black_box(floor(black_box(&a), black_box(&b), 1, &mut scratch));
        });
        push("floor-1-thread", s, per_channel);
        let planes = |img: &RgbaImage| -> [image::GrayImage; 3] {
            std::array::from_fn(|c| {
                image::GrayImage::from_fn(n, n, |x, y| image::Luma([img.get_pixel(x, y)[c]]))
            })
        };
        let (pa, pb) = (planes(&a), planes(&b));
        let s = time(&mut || {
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
        let s = time(&mut || {
            black_box(
                image_compare::rgb_hybrid_compare(&ra, &rb)
                    .ok()
                    .map(|s| s.score),
            );
        });
        push("image-compare-hybrid", s, per_channel);
        for (name, over, under) in RATIOS {
            out.push(Figure {
                name: format!("ssim/ratio/{name}/{n}"),
                value: times[over] / times[under],
                unit: "x",
            });
        }
    }
    out.push(Figure {
        name: "ssim/vector-lanes".into(),
        value: match simd::path() {
            simd::Path::Avx512 => 16.0,
            simd::Path::Avx2 => 8.0,
            simd::Path::Baseline => 4.0,
        },
        unit: "f32",
    });
    out
}

/// The ratios the targets are stated in: (name, numerator, denominator).
const RATIOS: [(&str, &str, &str); 9] = [
    ("image-compare-over-canonical", "image-compare", "canonical"),
    (
        "image-compare-over-canonical-1-thread",
        "image-compare",
        "canonical-1-thread",
    ),
    ("graded-over-canonical", "graded", "canonical"),
    (
        "graded-1-thread-over-canonical-1-thread",
        "graded-1-thread",
        "canonical-1-thread",
    ),
    ("region-mask-over-canonical", "region-mask", "canonical"),
    (
        "avx2-over-best-1-thread",
        "canonical-avx2-1-thread",
        "canonical-1-thread",
    ),
    (
        "sse2-over-best-1-thread",
        "canonical-sse2-1-thread",
        "canonical-1-thread",
    ),
    ("canonical-over-floor", "canonical", "floor"),
    (
        "canonical-1-thread-over-floor-1-thread",
        "canonical-1-thread",
        "floor-1-thread",
    ),
];

/// Arithmetic operations canonical SSIM does per map pixel per channel: forming the four
/// moment maps (7), the 11-tap horizontal and vertical passes over each (4 x 2 x 16: five adds
/// folding the symmetric taps, six multiplies, five adds), the SSIM formula (24, one division)
/// and the f64 row sum (2). No fused multiply-adds (see [`simd`]).
pub const OPS_PER_PIXEL: usize = 7 + 4 * 2 * 16 + 24 + 2;

/// The floor canonical SSIM is measured against: the same RGBA bytes streamed in, channel by
/// channel and row by row, converted to f32 the same way, then as many arithmetic operations
/// per pixel ([`OPS_PER_PIXEL`]) as independent multiply-add chains in registers, vectorised
/// by the compiler on the vector path canonical SSIM takes ([`simd::path`]): no ring of rows,
/// no intermediate planes, no dependence between taps. Runs on `threads` row bands, like
/// canonical SSIM. Returns a value so the work is not dropped.
pub fn floor(a: &RgbaImage, b: &RgbaImage, threads: usize, scratch: &mut Vec<f32>) -> f32 {
    let (width, height) = (a.width() as usize, a.height() as usize);
    let threads = threads.clamp(1, height.max(1));
    scratch.resize(3 * width * threads, 0.0);
    let path = simd::path();
    let band = |rows: std::ops::Range<usize>, buffer: &mut [f32]| -> f32 {
        simd::run_on(
            path,
            FloorBand {
                a: a.as_raw(),
                b: b.as_raw(),
                width,
                rows,
                buffer,
            },
        )
    };
    let bands: Vec<(std::ops::Range<usize>, &mut [f32])> = scratch
        .chunks_exact_mut(3 * width)
        .enumerate()
        .map(|(t, buffer)| (t * height / threads..(t + 1) * height / threads, buffer))
        .collect();
    let mut bands = bands.into_iter();
    let Some((rows, buffer)) = bands.next() else {
        return 0.0;
    };
    std::thread::scope(|scope| {
        let band = &band;
        let handles: Vec<_> = bands
            .map(|(rows, buffer)| scope.spawn(move || band(rows, buffer)))
            .collect();
        let first = band(rows, buffer);
        first
            + handles
                .into_iter()
                .map(|h| h.join().unwrap_or(0.0))
                .sum::<f32>()
    })
}

/// One band of [`floor`]: image rows `rows`, with `buffer` (3 * width) as its scratch.
struct FloorBand<'a> {
    a: &'a [u8],
    b: &'a [u8],
    width: usize,
    rows: std::ops::Range<usize>,
    buffer: &'a mut [f32],
}

impl Kernel for FloorBand<'_> {
    type Output = f32;

    #[inline(always)]
    fn run(self) -> f32 {
        /// Independent chains per pixel, each a multiply and an add per round.
        const CHAINS: usize = 8;
        /// Rounds: CHAINS * 2 * ROUNDS, plus the CHAINS - 1 adds joining the chains and the
        /// CHAINS - 1 offsets seeding them, is OPS_PER_PIXEL (within a couple).
        const ROUNDS: usize = (OPS_PER_PIXEL - 2 * (CHAINS - 1)) / (2 * CHAINS);
        let width = self.width;
        let (pa, rest) = self.buffer.split_at_mut(width);
        let (pb, out) = rest.split_at_mut(width);
        let mut seen = 0.0f32;
        for c in 0..3 {
            for y in self.rows.clone() {
                let row = 4 * width * y..4 * width * (y + 1);
                for (dst, src) in [(&mut *pa, &self.a[row.clone()]), (&mut *pb, &self.b[row])] {
                    for (o, px) in dst.iter_mut().zip(src.chunks_exact(4)) {
                        *o = f32::from(px[c]);
                    }
                }
                for ((o, &va), &vb) in out.iter_mut().zip(pa.iter()).zip(pb.iter()) {
                    let mut acc: [f32; CHAINS] = std::array::from_fn(|j| va + j as f32);
                    for _ in 0..ROUNDS {
                        for (j, s) in acc.iter_mut().enumerate() {
                            *s = *s * 0.5 + if j % 2 == 0 { va } else { vb };
                        }
                    }
                    *o = acc.iter().sum();
                }
                seen += black_box(out[width / 2]);
            }
        }
        seen
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_name_every_row_at_each_size() {
        let figures = figures(&[32, 64], 1, &|_| {});
        for n in [32, 64] {
            for what in [
                "canonical",
                "canonical-1-thread",
                "canonical-avx2-1-thread",
                "canonical-sse2-1-thread",
                "graded",
                "graded-1-thread",
                "region-mask",
                "floor",
                "floor-1-thread",
                "image-compare",
                "image-compare-hybrid",
            ] {
                let f = figures
                    .iter()
                    .find(|f| f.name == format!("ssim/{what}/{n}"))
                    .unwrap_or_else(|| panic!("no ssim/{what}/{n} in {figures:?}"));
                assert!(f.value > 0.0 && f.value.is_finite(), "{f:?}");
                assert_eq!(f.unit, "ns/px");
            }
            for (name, _, _) in RATIOS {
                assert!(figures
                    .iter()
                    .any(|f| f.name == format!("ssim/ratio/{name}/{n}") && f.unit == "x"));
            }
        }
        assert!(figures.iter().any(|f| f.name == "ssim/vector-lanes"));
    }

    #[test]
    fn the_bench_pair_differs_a_little() {
        let (a, b) = pair(64);
        let s = ssim_rgb(&a, &b).unwrap().score();
        assert!(s > 0.5 && s < 1.0, "{s}");
    }
}
