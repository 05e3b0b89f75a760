//! The separable filter behind canonical SSIM ([`crate::ssim`]): moment maps, the 11-tap
//! passes, the per-pixel formula, and the row bands over threads.
//!
//! Four moment maps of each input row (shifted a, b, a*a + b*b, (a - b)^2) go through an
//! 11-tap horizontal pass into a 14-row ring; the 11-tap vertical pass and the SSIM formula
//! then make four map rows at a time (they share 10 of their 14 input rows), 64 columns at a
//! time, so that the ring rows a chunk reads and the moments it makes stay in L1; each map
//! row's SSIM values go to a [`Sink`] as they come out. Everything is f32 over contiguous rows, so it vectorises; the band is a
//! [`Kernel`], so it runs at the widest vector width the CPU has ([`crate::simd`]). Where rows
//! come from ([`Rows`]: planes, or one channel of RGBA8 images) and where values go are
//! traits with `#[inline(always)]` methods, so that they are compiled into the same copy.

use crate::simd::{self, Kernel};

/// Window radius: skimage uses `int(truncate * sigma + 0.5)` = `int(3.5 * 1.5 + 0.5)` = 5.
pub(crate) const RADIUS: usize = 5;
/// Window width, 2 * RADIUS + 1.
pub(crate) const WIN: usize = 2 * RADIUS + 1;
/// Gaussian sigma of the canonical window.
pub(crate) const SIGMA: f64 = 1.5;
/// (K1 * L)^2 with K1 = 0.01, L = 255.
const C1: f32 = 6.5025;
/// (K2 * L)^2 with K2 = 0.03, L = 255.
const C2: f32 = 58.5225;
/// Number of moment maps filtered: a, b, a*a + b*b, (a - b)^2.
const MAPS: usize = 4;

/// Where a band's input rows come from: `load(y, a, b)` writes image row y of each image
/// (values in 0..=255, `width` of them).
pub(crate) trait Rows: Sync {
    fn load(&self, y: usize, a: &mut [f32], b: &mut [f32]);
}

/// Where a band's SSIM values go: `take(r, values)` gets map row r, top to bottom.
pub(crate) trait Sink {
    fn take(&mut self, r: usize, values: &[f32]);
}

/// Two row-major planes of `width` values a row.
pub(crate) struct Planes<'p> {
    pub a: &'p [f32],
    pub b: &'p [f32],
    pub width: usize,
}

impl Rows for Planes<'_> {
    #[inline(always)]
    fn load(&self, y: usize, a: &mut [f32], b: &mut [f32]) {
        a.copy_from_slice(&self.a[y * self.width..][..self.width]);
        b.copy_from_slice(&self.b[y * self.width..][..self.width]);
    }
}

/// Channel `C` (0, 1, 2: R, G, B) of two RGBA8 images `width` pixels wide, converted as rows
/// are needed: no plane copies. A constant channel index lets the compiler drop the bounds
/// check and vectorise the strided load.
pub(crate) struct Channel<'p, const C: usize> {
    pub a: &'p [u8],
    pub b: &'p [u8],
    pub width: usize,
}

impl<const C: usize> Rows for Channel<'_, C> {
    #[inline(always)]
    fn load(&self, y: usize, a: &mut [f32], b: &mut [f32]) {
        let row = 4 * self.width * y..4 * self.width * (y + 1);
        for (out, src) in [(a, &self.a[row.clone()]), (b, &self.b[row])] {
            channel_row::<C>(out, src);
        }
    }
}

/// Channel `C` of a row of RGBA8 pixels as f32 (exact: integers below 256). Each pixel is
/// read as one little-endian u32 and the channel shifted out, so the loads are contiguous and
/// the loop vectorises (a byte-strided load did not).
#[inline(always)]
pub(crate) fn channel_row<const C: usize>(out: &mut [f32], src: &[u8]) {
    let (pixels, _) = src.as_chunks::<4>();
    for (o, px) in out.iter_mut().zip(pixels) {
        *o = ((u32::from_le_bytes(*px) >> (8 * C)) & 0xff) as f32;
    }
}

/// One band of the filter as a [`Kernel`]: map rows `first..first + count`.
pub(crate) struct Band<'a, R, S> {
    pub work: &'a mut Workspace,
    pub width: usize,
    pub first: usize,
    pub count: usize,
    pub shift: f32,
    pub rows: &'a R,
    pub sink: S,
}

impl<R: Rows, S: Sink> Kernel for Band<'_, R, S> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        filter_band(self);
    }
}

/// The row's sum and its sum over the entries whose mask is true, in f64, eight lanes at a
/// time without a branch (a masked-out value adds 0.0): independent accumulators, so it
/// vectorises and is not bound by one serial add chain. Sums of 1.0s stay exact integers.
/// Without a mask the second sum is 0.
#[inline(always)]
pub(crate) fn row_sums(row: &[f32], mask: Option<&[bool]>) -> (f64, f64) {
    let Some(mask) = mask else {
        return (fast_sum(row), 0.0);
    };
    let mask = &mask[..row.len()];
    let (mut total, mut inside) = ([0.0f64; 8], [0.0f64; 8]);
    let ((values, row_tail), (masks, mask_tail)) = (row.as_chunks::<8>(), mask.as_chunks::<8>());
    let (mut tail_total, mut tail_inside) = (0.0f64, 0.0f64);
    for (&v, &m) in row_tail.iter().zip(mask_tail) {
        tail_total += f64::from(v);
        tail_inside += if m { f64::from(v) } else { 0.0 };
    }
    // Fixed-size chunks, one loop per sum, and the masked-out value as a bitwise AND (v's
    // bits or +0.0's, the same values as `if m { v } else { 0.0 }`), so that the loops
    // vectorise: with a branch per entry, and both sums in one loop, they stayed scalar.
    for v in values {
        for (t, &v) in total.iter_mut().zip(v) {
            *t += f64::from(v);
        }
    }
    for (v, m) in values.iter().zip(masks) {
        for ((s, &v), &m) in inside.iter_mut().zip(v).zip(m) {
            *s += f64::from_bits(f64::from(v).to_bits() & 0u64.wrapping_sub(u64::from(m)));
        }
    }
    (
        total.iter().sum::<f64>() + tail_total,
        inside.iter().sum::<f64>() + tail_inside,
    )
}

/// [`row_sums`] without a mask.
#[inline(always)]
pub(crate) fn fast_sum(row: &[f32]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (chunks, tail) = row.as_chunks::<8>();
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
pub(crate) struct Workspace {
    /// One input row of each moment map (shifted a, b, a*a + b*b, (a - b)^2), `MAPS * width`.
    products: Vec<f32>,
    /// Horizontally filtered rows, a ring of SLOTS slots, each `MAPS * ow`.
    ring: Vec<f32>,
    /// SSIM of the current group of output rows, `GROUP * ow`.
    out: Vec<f32>,
}

/// The normalised 11-tap Gaussian, folded by symmetry: `w[k]` multiplies the two samples at
/// distance `RADIUS - k` from the centre, `w[RADIUS]` the centre. Weights are computed in
/// f64 exactly as scipy.ndimage does (exp(-x^2 / (2 sigma^2)), divided by the sum), then
/// rounded to f32.
pub(crate) fn half_kernel() -> [f32; RADIUS + 1] {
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

/// Ring slots: the window and the rest of a group ([`GROUP`] map rows filtered together).
const SLOTS: usize = WIN + GROUP - 1;

/// Most threads one SSIM uses.
const MAX_THREADS: usize = 8;
/// Output pixels per channel below which a band is not worth a thread of its own (spawning
/// and joining one costs tens of microseconds; filtering 2^14 pixels of three channels, about
/// half a millisecond). A 256x256 scene gets two bands.
const MIN_BAND_PIXELS: usize = 1 << 14;

thread_local! {
    /// [`crate::ssim::with_threads`]'s limit for SSIMs computed on this thread.
    pub(crate) static THREADS: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
    /// One workspace per band, kept between calls on this thread (the batch path then
    /// allocates no scratch per image); spawned band threads borrow theirs from here.
    static POOL: std::cell::RefCell<Vec<Workspace>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// How many row bands (threads) to split an `ow` x `oh` map into: [`crate::ssim::with_threads`]'s number
/// where one is set, else the cores available (at most [`MAX_THREADS`]), none smaller than
/// [`MIN_BAND_PIXELS`].
pub(crate) fn threads_for(ow: usize, oh: usize) -> usize {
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
/// scoped threads (which take the vector path this thread would: [`simd::path`]). Every row's
/// values are computed the same way whatever band it falls in.
pub(crate) fn run_bands<T: Send>(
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
        let (f, path) = (&f, simd::path());
        std::thread::scope(|scope| {
            let (mut rest, mut first) = (out, 0);
            let mut own = None;
            for (b, work) in pool.iter_mut().take(threads).enumerate() {
                let end = (b + 1) * oh / threads;
                let (band, tail) = std::mem::take(&mut rest).split_at_mut((end - first) * per_row);
                if b == 0 {
                    own = Some((work, band));
                } else {
                    scope.spawn(move || simd::inherit(path, || f(work, first, band)));
                }
                (rest, first) = (tail, end);
            }
            if let Some((work, band)) = own {
                f(work, 0, band);
            }
        });
    });
}

/// Runs the separable filter for map rows `first..first + count` and gives each map row's SSIM
/// values to the sink, top to bottom; the band reads image rows `first..first + count + 10`.
/// `shift` is subtracted from both images before forming moments. The caller has validated
/// sizes.
#[inline(always)]
fn filter_band<R: Rows, S: Sink>(band: Band<'_, R, S>) {
    let Band {
        work,
        width,
        first,
        count,
        shift,
        rows: load,
        mut sink,
    } = band;
    let ow = width - 2 * RADIUS;
    let w = half_kernel();
    // Offset of map m of input row y in the ring.
    let at = |y: usize, m: usize| ((y % SLOTS) * MAPS + m) * ow;

    work.products.resize(MAPS * width, 0.0);
    // CHUNK more: the vertical pass's last chunk of a row reads past it.
    work.ring.resize(SLOTS * MAPS * ow + CHUNK, 0.0);
    work.out.resize(GROUP * ow, 0.0);

    for y in first..first + count + 2 * RADIUS {
        // Moment maps of input row y, shifted.
        {
            let (pa, rest) = work.products.split_at_mut(width);
            let (pb, rest) = rest.split_at_mut(width);
            let (pss, pdd) = rest.split_at_mut(width);
            load.load(y, pa, pb);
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
        // in groups of GROUP (o - 3 ..= o) once o + 1 is a multiple of GROUP, and the last
        // count % GROUP rows together at the end. A group computes each row exactly as a
        // single row would, so bands may start anywhere.
        let Some(o) = (y + 1).checked_sub(WIN + first) else {
            continue;
        };
        let rows = if (o + 1) % GROUP == 0 {
            GROUP
        } else if o + 1 == count {
            count % GROUP
        } else {
            continue;
        };
        let top = first + o + 1 - rows;
        let out = &mut work.out[..GROUP * ow];
        match rows {
            4 => vertical_and_ssim::<4>(out, &work.ring, top, ow, shift, &w),
            3 => vertical_and_ssim::<3>(out, &work.ring, top, ow, shift, &w),
            2 => vertical_and_ssim::<2>(out, &work.ring, top, ow, shift, &w),
            _ => vertical_and_ssim::<1>(out, &work.ring, top, ow, shift, &w),
        }
        for (i, values) in out.chunks_exact(ow).take(rows).enumerate() {
            sink.take(top + i, values);
        }
    }
}

/// Map rows filtered vertically at once: a group of GROUP shares 10 of its 14 input rows, so
/// it loads 3.5 ring rows per map row instead of 11.
const GROUP: usize = 4;

/// Map columns whose moments are filtered, then turned into SSIM, before the next: the
/// moments of a chunk (MAPS x GROUP x CHUNK) stay in L1.
const CHUNK: usize = 64;

/// The vertical pass and the SSIM formula for `N` map rows `top..top + N` (N <= GROUP): for
/// each chunk of CHUNK columns, the 11-tap vertical pass over each moment map's ring rows
/// `top..top + N + 10`, then each row's SSIM values into `out` (`N` rows of `ow`). Every
/// chunk is a whole CHUNK wide, so that its loops have a fixed length (no bounds checks, full
/// vectors); the last one reads past the row into the next (or the ring's padding) and only
/// its first `ow - c0` values are kept.
#[inline(always)]
fn vertical_and_ssim<const N: usize>(
    out: &mut [f32],
    ring: &[f32],
    top: usize,
    ow: usize,
    shift: f32,
    w: &[f32; RADIUS + 1],
) {
    let at = |y: usize, m: usize| ((y % SLOTS) * MAPS + m) * ow;
    let mut moments = [[[0.0f32; CHUNK]; N]; MAPS];
    let mut values = [0.0f32; CHUNK];
    let mut c0 = 0;
    while c0 < ow {
        let n = CHUNK.min(ow - c0);
        for (m, dst) in moments.iter_mut().enumerate() {
            let s: [&[f32; CHUNK]; SLOTS] = std::array::from_fn(|k| {
                let start = at(top + k, m) + c0;
                ring[start..start + CHUNK].try_into().expect("CHUNK values")
            });
            for (j, o) in dst.iter_mut().enumerate() {
                taps11_fixed(o, std::array::from_fn(|k| s[j + k]), w);
            }
        }
        for (j, row) in out.chunks_exact_mut(ow).take(N).enumerate() {
            let [mx, my, mss, mdd] = [0, 1, 2, 3].map(|m| &moments[m][j]);
            for x in 0..CHUNK {
                values[x] = ssim_pixel(mx[x], my[x], mss[x], mdd[x], shift);
            }
            row[c0..c0 + n].copy_from_slice(&values[..n]);
        }
        c0 += n;
    }
}

/// [`taps11`] over CHUNK columns, the same operations in the same order, on arrays of fixed
/// length.
#[inline(always)]
fn taps11_fixed(out: &mut [f32; CHUNK], s: [&[f32; CHUNK]; WIN], w: &[f32; RADIUS + 1]) {
    let [s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10] = s;
    let [w0, w1, w2, w3, w4, w5] = *w;
    for x in 0..CHUNK {
        out[x] = w0 * (s0[x] + s10[x])
            + w1 * (s1[x] + s9[x])
            + w2 * (s2[x] + s8[x])
            + w3 * (s3[x] + s7[x])
            + w4 * (s4[x] + s6[x])
            + w5 * s5[x];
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
