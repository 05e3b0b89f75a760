//! SSIM over the part of the image that was drawn.
//!
//! A mean over the whole target lets the background vote: an ex2 scene where nothing at all was
//! drawn still scores 0.92 against the triangle, because seven eighths of the target is the same
//! grey in both. Averaging the SSIM map only where either image differs from the background
//! (grown by the window's radius, so edges count) makes the score about the shape.

use super::ssim::{ssim_rgb_region, ssim_rgb_region_and_whole, ColourSsim, SsimError};
use crate::simd::Kernel;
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

/// Radius by which the drawn region is grown: the SSIM window's, so that edges count.
pub const REGION_GROWTH: usize = 5;

/// What grading computes for a scene, `(graded, whole)`: canonical SSIM per channel over
/// [`graded_region`] and over the whole image, from one SSIM map per channel. The harness's
/// `compare::picture::graded_and_whole_ssim` is the same (its tests/ssim_reference.rs holds
/// them equal); the bench times this.
pub fn graded_and_whole(
    actual: &RgbaImage,
    expected: &RgbaImage,
) -> Result<(ColourSsim, ColourSsim), SsimError> {
    comparable(actual, expected)?;
    region_and_whole_ssim(actual, expected, &graded_region(actual, expected))
}

/// Why two images cannot be graded, if they cannot: sizes that differ, or an image under one
/// SSIM window. [`graded_region`] may be called once this is `Ok`.
pub fn comparable(actual: &RgbaImage, expected: &RgbaImage) -> Result<(), SsimError> {
    if actual.dimensions() != expected.dimensions() {
        return Err(SsimError::SizeMismatch {
            a: actual.dimensions(),
            b: expected.dimensions(),
        });
    }
    // Below one window there is no score; say so before reading the corner (a 0x0 image has
    // none).
    let (width, height) = (expected.width() as usize, expected.height() as usize);
    if width < 11 || height < 11 {
        return Err(SsimError::TooSmall { width, height });
    }
    Ok(())
}

/// The region grading averages over: drawn in either image against the background the
/// reference (`expected`) shows at its corner, grown by [`REGION_GROWTH`]. Panics if the
/// images differ in size or are empty.
pub fn graded_region(actual: &RgbaImage, expected: &RgbaImage) -> Vec<bool> {
    let bg = expected.get_pixel(0, 0);
    let background = [bg[0], bg[1], bg[2]];
    drawn_either_grown(actual, expected, background, DRAWN_LEVELS, REGION_GROWTH)
}

/// How far (in levels, in any channel) a pixel may be from the background and still count as
/// background: the harness's `compare::diagnose::Mask::drawn` tolerance (its
/// tests/ssim_reference.rs holds them equal).
pub const DRAWN_LEVELS: u8 = 8;

/// The region grading averages over: the pixels drawn in `a` or `b` (some channel more than
/// `levels` from `background`), grown by `radius` in every direction (a square window), one
/// entry per pixel, row-major. The same as `Mask::drawn(a, ..).union_grown(&Mask::drawn(b, ..),
/// radius)`, computed in row bands over the cores (as SSIM's, [`super::ssim::threads`]) with
/// contiguous, vectorisable passes only, so that it costs a small fraction of the SSIM it
/// selects for. Panics if the images differ in size.
pub fn drawn_either_grown(
    a: &RgbaImage,
    b: &RgbaImage,
    background: [u8; 3],
    levels: u8,
    radius: usize,
) -> Vec<bool> {
    assert_eq!(a.dimensions(), b.dimensions(), "images of one size");
    let (width, height) = (a.width() as usize, a.height() as usize);
    if width == 0 || height == 0 {
        return Vec::new();
    }
    let threads = super::ssim::threads(width, height).min(height);
    let bands = |len: usize| (0..threads).map(move |t| t * len / threads..(t + 1) * len / threads);
    let path = crate::simd::path();
    // One thread per band does both passes, so that the bands meet once: rows first (drawn
    // in either image, then OR-ed over `radius` left and right) for the band and the
    // `radius` rows beyond it on each side, then columns (each row ORs the rows within
    // `radius` above and below it).
    let mut out = vec![false; width * height];
    in_bands(
        &mut out,
        width,
        bands(height),
        &|first: usize, band: &mut [bool]| {
            let from = first.saturating_sub(radius);
            let to = (first + band.len() / width + radius).min(height);
            let mut rows = vec![false; (to - from) * width];
            let pass = RowPass {
                a: a.as_raw(),
                b: b.as_raw(),
                width,
                background,
                levels,
                radius,
                first: from,
                band: &mut rows,
            };
            crate::simd::run_on(path, pass);
            let pass = ColumnPass {
                rows: &rows,
                from,
                width,
                height,
                radius,
                first,
                band,
            };
            crate::simd::run_on(path, pass);
        },
    );
    out
}

/// The row pass of [`drawn_either_grown`] for the rows of `band` (from image row `first`), at
/// the best vector width ([`crate::simd`]).
struct RowPass<'a> {
    a: &'a [u8],
    b: &'a [u8],
    width: usize,
    background: [u8; 3],
    levels: u8,
    radius: usize,
    first: usize,
    band: &'a mut [bool],
}

impl Kernel for RowPass<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let RowPass {
            a,
            b,
            width,
            background,
            levels,
            radius,
            first,
            band,
        } = self;
        // A pixel is read as one little-endian u32 (contiguous loads that vectorise), its
        // channels shifted out.
        let drawn = |p: &[u8; 4]| {
            let w = u32::from_le_bytes(*p);
            let mut any = false;
            for (c, &bg) in background.iter().enumerate() {
                any |= (((w >> (8 * c)) & 0xff) as u8).abs_diff(bg) > levels;
            }
            any
        };
        let mut either = vec![false; width];
        for (i, dst) in band.chunks_exact_mut(width).enumerate() {
            let bytes = 4 * width * (first + i)..4 * width * (first + i + 1);
            let (ra, rb) = (
                a[bytes.clone()].as_chunks::<4>().0,
                b[bytes].as_chunks::<4>().0,
            );
            for ((e, pa), pb) in either.iter_mut().zip(ra).zip(rb) {
                *e = drawn(pa) | drawn(pb);
            }
            for off in 0..=radius.min(width - 1) {
                // Sources `off` to the right, then `off` to the left.
                let n = width - off;
                for (t, s) in dst[..n].iter_mut().zip(&either[off..]) {
                    *t |= *s;
                }
                for (t, s) in dst[off..].iter_mut().zip(&either[..n]) {
                    *t |= *s;
                }
            }
        }
    }
}

/// Columns of the region OR-ed at a time by the column pass: one pass over the rows within `radius` keeps
/// them in registers instead of writing the output row back after each.
const COLUMNS: usize = 64;

/// The column pass of [`drawn_either_grown`] for the rows of `band` (from row `first`) over
/// the row pass's `rows` (image rows from `from` on), at the best vector width
/// ([`crate::simd`]).
struct ColumnPass<'a> {
    rows: &'a [bool],
    from: usize,
    width: usize,
    height: usize,
    radius: usize,
    first: usize,
    band: &'a mut [bool],
}

impl Kernel for ColumnPass<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let ColumnPass {
            rows,
            from,
            width,
            height,
            radius,
            first,
            band,
        } = self;
        for (i, dst) in band.chunks_exact_mut(width).enumerate() {
            let y = first + i;
            let (top, bottom) = (y.saturating_sub(radius), (y + radius).min(height - 1));
            let sources = &rows[(top - from) * width..(bottom + 1 - from) * width];
            let (whole, tail) = dst.as_chunks_mut::<COLUMNS>();
            for (k, chunk) in whole.iter_mut().enumerate() {
                let mut acc = [false; COLUMNS];
                for src in sources.chunks_exact(width) {
                    let src: &[bool; COLUMNS] = src[k * COLUMNS..][..COLUMNS]
                        .try_into()
                        .expect("COLUMNS entries");
                    for (t, &s) in acc.iter_mut().zip(src) {
                        *t |= s;
                    }
                }
                *chunk = acc;
            }
            let done = width - tail.len();
            for src in sources.chunks_exact(width) {
                for (t, &s) in tail.iter_mut().zip(&src[done..]) {
                    *t |= s;
                }
            }
        }
    }
}

/// Calls `f(first_row, band)` for consecutive row bands of `out` (`width` entries a row), the
/// first on this thread and the others on scoped threads.
fn in_bands(
    out: &mut [bool],
    width: usize,
    bands: impl Iterator<Item = std::ops::Range<usize>>,
    f: &(impl Fn(usize, &mut [bool]) + Sync),
) {
    std::thread::scope(|scope| {
        let mut rest = out;
        let mut own = None;
        for rows in bands {
            let (band, tail) = std::mem::take(&mut rest).split_at_mut(rows.len() * width);
            rest = tail;
            if own.is_none() {
                own = Some((rows.start, band));
            } else {
                scope.spawn(move || f(rows.start, band));
            }
        }
        if let Some((first, band)) = own {
            f(first, band);
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition, by brute force: drawn (some channel more than `levels` from the
    /// background) in either image anywhere within `radius` in both directions.
    fn definition(a: &RgbaImage, b: &RgbaImage, bg: [u8; 3], radius: i64) -> Vec<bool> {
        let (w, h) = (i64::from(a.width()), i64::from(a.height()));
        let drawn = |img: &RgbaImage, x: i64, y: i64| {
            let p = img.get_pixel(x as u32, y as u32);
            (0..3).any(|c| p[c].abs_diff(bg[c]) > DRAWN_LEVELS)
        };
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut any = false;
                for yy in (y - radius).max(0)..=(y + radius).min(h - 1) {
                    for xx in (x - radius).max(0)..=(x + radius).min(w - 1) {
                        any |= drawn(a, xx, yy) || drawn(b, xx, yy);
                    }
                }
                out.push(any);
            }
        }
        out
    }

    /// Images mostly at the background (40, 50, 60) within a few levels, some drawn, some
    /// exactly at the tolerance; `density` per mille drawn.
    fn speckled(w: u32, h: u32, density: u32, state: &mut u32) -> RgbaImage {
        RgbaImage::from_fn(w, h, |_, _| {
            *state ^= *state << 13;
            *state ^= *state >> 17;
            *state ^= *state << 5;
            let d = if *state % 1000 < density {
                (*state >> 10) as u8
            } else {
                ((*state >> 10) % 17) as u8
            };
            let c = ((*state >> 20) % 3) as usize;
            let mut p = [40u8, 50, 60, 255];
            p[c] = if *state & (1 << 30) != 0 {
                p[c].saturating_add(d)
            } else {
                p[c].saturating_sub(d)
            };
            image::Rgba(p)
        })
    }

    #[test]
    fn drawn_either_grown_is_the_definition_on_any_threads() {
        // The harness holds it equal to `compare::diagnose::Mask` too (tests/ssim_reference.rs).
        let mut state = 0x2545_f491_u32;
        for (w, h) in [(1, 1), (3, 17), (11, 11), (20, 9), (64, 48), (97, 41)] {
            for density in [1u32, 20, 200] {
                let a = speckled(w, h, density, &mut state);
                let b = speckled(w, h, density, &mut state);
                let bg = [40, 50, 60];
                for radius in [0usize, 1, 5, 30] {
                    let want = definition(&a, &b, bg, radius as i64);
                    for threads in [1, 2, 3] {
                        let got = crate::ssim::with_threads(threads, || {
                            drawn_either_grown(&a, &b, bg, DRAWN_LEVELS, radius)
                        });
                        assert_eq!(
                            got, want,
                            "{w}x{h}, density {density}, radius {radius}, {threads} threads"
                        );
                    }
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
