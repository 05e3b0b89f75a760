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
//! an 11-tap horizontal pass per input row into a 12-row ring buffer, then an 11-tap vertical
//! pass that produces two output rows at a time (they share 10 of their 12 input rows). Those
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

/// Window radius: skimage uses `int(truncate * sigma + 0.5)` = `int(3.5 * 1.5 + 0.5)` = 5.
const RADIUS: usize = 5;
/// Window width, 2 * RADIUS + 1.
const WIN: usize = 2 * RADIUS + 1;
/// Gaussian sigma of the canonical window.
const SIGMA: f64 = 1.5;
/// (K1 * L)^2 with K1 = 0.01, L = 255.
const C1: f32 = 6.5025;
/// (K2 * L)^2 with K2 = 0.03, L = 255.
const C2: f32 = 58.5225;
/// Number of moment maps filtered: a, b, a*a + b*b, (a - b)^2.
const MAPS: usize = 4;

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
    let load = plane_rows(a, b, width);
    let mut rows = vec![0.0f64; oh];
    run_bands(&mut rows, 1, threads_for(ow, oh), |work, first, band| {
        filter_band(work, width, first, band.len(), shift, &load, |r, row| {
            band[r - first] = fast_sum(row);
        });
    });
    Ok(mean_of(in_order(&rows), width, height))
}

/// Per-pixel SSIM map over the valid interior ((w-10) x (h-10)), for difference heatmaps.
pub fn ssim_map(a: &[f32], b: &[f32], width: usize, height: usize) -> Result<SsimMap, SsimError> {
    check_plane(a, b, width, height)?;
    let (ow, oh) = (width - 2 * RADIUS, height - 2 * RADIUS);
    let mut values = vec![0.0f32; ow * oh];
    let shift = shift_for(fast_sum(a) + fast_sum(b), a.len());
    let load = plane_rows(a, b, width);
    run_bands(&mut values, ow, threads_for(ow, oh), |work, first, band| {
        let count = band.len() / ow;
        filter_band(work, width, first, count, shift, &load, |r, row| {
            band[(r - first) * ow..][..ow].copy_from_slice(row);
        });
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
        for (c, &shift) in shifts.iter().enumerate() {
            let load = |y: usize, pa: &mut [f32], pb: &mut [f32]| {
                let row = 4 * width * y..4 * width * (y + 1);
                unpack_channel(c, &raw_a[row.clone()], pa);
                unpack_channel(c, &raw_b[row], pb);
            };
            filter_band(work, width, first, band.len(), shift, &load, |r, row| {
                let sums = &mut band[r - first];
                sums.total[c] = fast_sum(row);
                if let Some(mask) = mask(r) {
                    sums.inside[c] = masked_sum(row, mask);
                }
            });
        }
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

/// The sum of per-row sums, top to bottom: the same order whatever the bands were, so the
/// result does not depend on the number of threads.
fn in_order(rows: impl IntoIterator<Item = impl std::borrow::Borrow<f64>>) -> f64 {
    rows.into_iter().fold(0.0, |total, s| total + *s.borrow())
}

/// The sum of the values whose mask entry is true, in f64, eight lanes at a time without a
/// branch (a masked-out value adds 0.0).
fn masked_sum(row: &[f32], mask: &[bool]) -> f64 {
    let mask = &mask[..row.len()];
    let mut acc = [0.0f64; 8];
    let (values, masks) = (row.chunks_exact(8), mask.chunks_exact(8));
    let tail: f64 = values
        .remainder()
        .iter()
        .zip(masks.remainder())
        .map(|(&v, &m)| if m { f64::from(v) } else { 0.0 })
        .sum();
    for (v, m) in values.zip(masks) {
        for ((s, &v), &m) in acc.iter_mut().zip(v).zip(m) {
            *s += if m { f64::from(v) } else { 0.0 };
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// Per-channel sums (R, G, B) of an RGBA8 buffer. Blocks of 65536 pixels are summed in u32
/// lanes (which vectorises and cannot overflow: 255 * 65536 < 2^32), then added up in u64.
fn channel_sums(raw: &[u8]) -> [u64; 3] {
    let mut total = [0u64; 3];
    for block in raw.chunks(4 << 16) {
        let mut acc = [0u32; 4];
        for px in block.chunks_exact(4) {
            for (s, &v) in acc.iter_mut().zip(px) {
                *s += u32::from(v);
            }
        }
        for (t, &s) in total.iter_mut().zip(&acc) {
            *t += u64::from(s);
        }
    }
    total
}

/// Converts channel `c` of an RGBA8 row into f32. Dispatching to a constant channel index
/// lets the compiler drop the bounds check and vectorise the strided load.
fn unpack_channel(c: usize, src: &[u8], out: &mut [f32]) {
    fn unpack<const C: usize>(src: &[u8], out: &mut [f32]) {
        for (o, px) in out.iter_mut().zip(src.chunks_exact(4)) {
            *o = f32::from(px[C]);
        }
    }
    match c {
        0 => unpack::<0>(src, out),
        1 => unpack::<1>(src, out),
        _ => unpack::<2>(src, out),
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

/// Row loader for two row-major planes.
fn plane_rows<'p>(
    a: &'p [f32],
    b: &'p [f32],
    width: usize,
) -> impl Fn(usize, &mut [f32], &mut [f32]) + Sync + 'p {
    move |y, pa, pb| {
        pa.copy_from_slice(&a[y * width..][..width]);
        pb.copy_from_slice(&b[y * width..][..width]);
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

/// Sums in f64 with eight independent accumulators (so it vectorises and is not bound by the
/// latency of one serial add chain). Sums of 1.0s stay exact integers.
fn fast_sum(row: &[f32]) -> f64 {
    let mut acc = [0.0f64; 8];
    let chunks = row.chunks_exact(8);
    let tail = chunks.remainder();
    for c in chunks {
        for (s, &v) in acc.iter_mut().zip(c) {
            *s += f64::from(v);
        }
    }
    let tail: f64 = tail.iter().map(|&v| f64::from(v)).sum();
    acc.iter().sum::<f64>() + tail
}

/// Scratch buffers, sized on first use and reusable across planes of the same size.
#[derive(Default)]
struct Workspace {
    /// One input row of each moment map (shifted a, b, a*a + b*b, (a - b)^2), `MAPS * width`.
    products: Vec<f32>,
    /// Horizontally filtered rows, a ring of SLOTS slots, each `MAPS * ow`.
    ring: Vec<f32>,
    /// Vertically filtered moments for the current pair of output rows, `2 * MAPS * ow`.
    moments: Vec<f32>,
    /// SSIM of the current output row, `ow`.
    out: Vec<f32>,
}

/// The normalised 11-tap Gaussian, folded by symmetry: `w[k]` multiplies the two samples at
/// distance `RADIUS - k` from the centre, `w[RADIUS]` the centre. Weights are computed in
/// f64 exactly as scipy.ndimage does (exp(-x^2 / (2 sigma^2)), divided by the sum), then
/// rounded to f32.
fn half_kernel() -> [f32; RADIUS + 1] {
    let full: [f64; WIN] = std::array::from_fn(|i| {
        let x = i as f64 - RADIUS as f64;
        (-0.5 / (SIGMA * SIGMA) * x * x).exp()
    });
    let sum: f64 = full.iter().sum();
    let mut w = [0.0f32; RADIUS + 1];
    for (k, wk) in w.iter_mut().enumerate() {
        *wk = (full[k] / sum) as f32;
    }
    w
}

/// out[x] = sum over the 11 taps of w * s_k[x], where `s` are the 11 tap-aligned inputs
/// (s[k][x] is the sample at offset k - 5 from the centre of output x). Symmetric folding
/// halves the multiplies; slicing every input to `out.len()` lets the compiler drop bounds
/// checks and vectorise the loop.
#[inline(always)]
fn taps11(out: &mut [f32], s: [&[f32]; WIN], w: &[f32; RADIUS + 1]) {
    let n = out.len();
    let [s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10] = s.map(|r| &r[..n]);
    let [w0, w1, w2, w3, w4, w5] = *w;
    for x in 0..n {
        out[x] = w0 * (s0[x] + s10[x])
            + w1 * (s1[x] + s9[x])
            + w2 * (s2[x] + s8[x])
            + w3 * (s3[x] + s7[x])
            + w4 * (s4[x] + s6[x])
            + w5 * s5[x];
    }
}

/// Ring slots: one more than the window, so two output rows can be filtered together.
const SLOTS: usize = WIN + 1;

/// Two vertically adjacent outputs at once: `out0` from taps s[0..11], `out1` from s[1..12].
/// They share 10 of their 12 input rows, so this needs 12 loads per pair instead of 22.
#[inline(always)]
fn taps11_pair(out0: &mut [f32], out1: &mut [f32], s: [&[f32]; SLOTS], w: &[f32; RADIUS + 1]) {
    let n = out0.len();
    let out1 = &mut out1[..n];
    let [s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11] = s.map(|r| &r[..n]);
    let [w0, w1, w2, w3, w4, w5] = *w;
    for x in 0..n {
        out0[x] = w0 * (s0[x] + s10[x])
            + w1 * (s1[x] + s9[x])
            + w2 * (s2[x] + s8[x])
            + w3 * (s3[x] + s7[x])
            + w4 * (s4[x] + s6[x])
            + w5 * s5[x];
        out1[x] = w0 * (s1[x] + s11[x])
            + w1 * (s2[x] + s10[x])
            + w2 * (s3[x] + s9[x])
            + w3 * (s4[x] + s8[x])
            + w4 * (s5[x] + s7[x])
            + w5 * s6[x];
    }
}

/// Most threads one SSIM uses.
const MAX_THREADS: usize = 8;
/// Output pixels per channel below which a band is not worth a thread of its own (spawning
/// and joining one costs tens of microseconds; filtering 2^14 pixels of three channels, about
/// half a millisecond). A 256x256 scene gets two bands.
const MIN_BAND_PIXELS: usize = 1 << 14;

thread_local! {
    /// [`with_threads`]'s limit for SSIMs computed on this thread.
    static THREADS: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
    /// One workspace per band, kept between calls on this thread (the batch path then
    /// allocates no scratch per image); spawned band threads borrow theirs from here.
    static POOL: std::cell::RefCell<Vec<Workspace>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// How many row bands (threads) to split an `ow` x `oh` map into: [`with_threads`]'s number
/// where one is set, else the cores available (at most [`MAX_THREADS`]), none smaller than
/// [`MIN_BAND_PIXELS`].
fn threads_for(ow: usize, oh: usize) -> usize {
    static AVAILABLE: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    let available = *AVAILABLE
        .get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .min(&MAX_THREADS);
    match THREADS.with(|t| t.get()) {
        Some(forced) => forced.min(oh).max(1),
        None => available.min((ow * oh) / MIN_BAND_PIXELS).min(oh).max(1),
    }
}

/// Splits `out` (`per_row` entries per map row) into `threads` bands of consecutive rows and
/// calls `f(workspace, first_row, band)` for each, the first on this thread and the others on
/// scoped threads. Every row's values are computed the same way whatever band it falls in.
fn run_bands<T: Send>(
    out: &mut [T],
    per_row: usize,
    threads: usize,
    f: impl Fn(&mut Workspace, usize, &mut [T]) + Sync,
) {
    let oh = out.len() / per_row.max(1);
    let threads = threads.clamp(1, oh.max(1));
    POOL.with_borrow_mut(|pool| {
        if pool.len() < threads {
            pool.resize_with(threads, Workspace::default);
        }
        if threads == 1 {
            f(&mut pool[0], 0, out);
            return;
        }
        let f = &f;
        std::thread::scope(|scope| {
            let (mut rest, mut first) = (out, 0);
            let mut own = None;
            for (b, work) in pool.iter_mut().take(threads).enumerate() {
                let end = (b + 1) * oh / threads;
                let (band, tail) = std::mem::take(&mut rest).split_at_mut((end - first) * per_row);
                if b == 0 {
                    own = Some((work, band));
                } else {
                    scope.spawn(move || f(work, first, band));
                }
                (rest, first) = (tail, end);
            }
            if let Some((work, band)) = own {
                f(work, 0, band);
            }
        });
    });
}

/// Runs the separable filter for map rows `first..first + count` and calls `sink(r, values)`
/// with each map row's SSIM values, top to bottom; the band reads image rows `first..first +
/// count + 10`. `load(y, a_row, b_row)` writes image row y of each image (values in 0..=255);
/// `shift` is subtracted from both before forming moments. The caller has validated sizes.
fn filter_band(
    work: &mut Workspace,
    width: usize,
    first: usize,
    count: usize,
    shift: f32,
    load: &impl Fn(usize, &mut [f32], &mut [f32]),
    mut sink: impl FnMut(usize, &[f32]),
) {
    let ow = width - 2 * RADIUS;
    let w = half_kernel();
    // Offset of map m of input row y in the ring.
    let at = |y: usize, m: usize| ((y % SLOTS) * MAPS + m) * ow;

    work.products.resize(MAPS * width, 0.0);
    work.ring.resize(SLOTS * MAPS * ow, 0.0);
    work.moments.resize(2 * MAPS * ow, 0.0);
    work.out.resize(ow, 0.0);

    for y in first..first + count + 2 * RADIUS {
        // Moment maps of input row y, shifted.
        {
            let (pa, rest) = work.products.split_at_mut(width);
            let (pb, rest) = rest.split_at_mut(width);
            let (pss, pdd) = rest.split_at_mut(width);
            load(y, pa, pb);
            for x in 0..width {
                let va = pa[x] - shift;
                let vb = pb[x] - shift;
                pa[x] = va;
                pb[x] = vb;
                pss[x] = va * va + vb * vb;
                let d = va - vb;
                pdd[x] = d * d;
            }
        }

        // Horizontal pass into the ring.
        let slot = &mut work.ring[at(y, 0)..][..MAPS * ow];
        for (dst, src) in slot
            .chunks_exact_mut(ow)
            .zip(work.products.chunks_exact(width))
        {
            taps11(dst, std::array::from_fn(|k| &src[k..]), &w);
        }

        // Map row first + o covers input rows first + o ..= first + o + 10. Rows are emitted
        // in pairs (o - 1, o) once o is odd; a final unpaired row (odd count) alone. A pair
        // computes each row exactly as a single row would, so bands may start anywhere.
        let Some(o) = (y + 1).checked_sub(WIN + first) else {
            continue;
        };
        let r = first + o;
        let ring = &work.ring;
        let (m0, m1) = work.moments.split_at_mut(MAPS * ow);
        let top = if o % 2 == 1 {
            for (m, (d0, d1)) in m0
                .chunks_exact_mut(ow)
                .zip(m1.chunks_exact_mut(ow))
                .enumerate()
            {
                let rows = std::array::from_fn(|k| &ring[at(r - 1 + k, m)..][..ow]);
                taps11_pair(d0, d1, rows, &w);
            }
            r - 1
        } else if o + 1 == count {
            for (m, dst) in m0.chunks_exact_mut(ow).enumerate() {
                let rows = std::array::from_fn(|k| &ring[at(r + k, m)..][..ow]);
                taps11(dst, rows, &w);
            }
            r
        } else {
            continue;
        };

        for (i, moments) in work.moments.chunks_exact(MAPS * ow).enumerate() {
            if top + i > r {
                break;
            }
            let [mx, my, mss, mdd]: [&[f32]; MAPS] =
                std::array::from_fn(|m| &moments[m * ow..][..ow]);
            let out = &mut work.out[..ow];
            for x in 0..ow {
                out[x] = ssim_pixel(mx[x], my[x], mss[x], mdd[x], shift);
            }
            sink(top + i, out);
        }
    }
}

/// SSIM of one window from its shifted Gaussian moments: means mx, my; mss = E[a^2 + b^2];
/// mdd = E[(a - b)^2].
///
/// The contrast-structure term is evaluated through var(a - b) rather than cov(a, b), using
/// 2 cov(a, b) = var(a) + var(b) - var(a - b):
///   (2 cov + C2) / (var a + var b + C2) = (B2 - var(a - b)) / B2.
/// var(a - b) comes from the small differences, so it is accurate even where a and b are
/// large and flat; the large, cancellation-prone B2 then only scales a small correction,
/// which is where a grader's scores near 1 live. With a == b, var(a - b) is exactly 0 and
/// numerator and denominator are bitwise equal; the order of operations is deliberate.
#[inline(always)]
fn ssim_pixel(mx: f32, my: f32, mss: f32, mdd: f32, shift: f32) -> f32 {
    let md = mx - my;
    let var_d = mdd - md * md;
    let b2 = (mss - (mx * mx + my * my)) + C2;
    let a2 = b2 - var_d;
    // Luminance uses the true means; (2*ux)*uy is an exact doubling of ux*uy.
    let ux = mx + shift;
    let uy = my + shift;
    let a1 = 2.0 * ux * uy + C1;
    let b1 = (ux * ux + uy * uy) + C1;
    ((a1 * a2) / (b1 * b2)).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    /// ring-buffered, paired-row and var(a - b) machinery above.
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
        // Odd and even output heights exercise both the paired and the single-row path.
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
