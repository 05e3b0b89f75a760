//! The vector width the metric's hot loops run at, chosen once at run time.
//!
//! The loops are written as plain Rust over contiguous slices, so the compiler vectorises them
//! for whatever the build targets: SSE2 (4 f32 lanes) on a baseline x86-64 build. On x86-64 the
//! same code is compiled twice more, inside `#[target_feature]` functions for AVX2 (8 lanes)
//! and AVX-512 (16), and the widest copy the CPU supports runs. Every copy performs the same
//! IEEE operations in the same order on every lane (no fused multiply-add, no reassociation),
//! so they give the same bits: a grade does not depend on the CPU that computed it, and the
//! tests that pin exact values hold on any path (tests/simd_paths.rs). FMA was left out for
//! that reason: it would round differently on machines with and without it.
//!
//! A loop takes part by being a [`Kernel`] whose `run` is `#[inline(always)]`, with every
//! helper it calls `#[inline(always)]` too: inlined into a wide copy, they are compiled for
//! it. Calling a `target_feature` function is the crate's one `unsafe` operation ([`run_on`];
//! ARCHITECTURE.md, "The image metric").

/// Work whose loops should run at the best vector width. `run` must be `#[inline(always)]`
/// (and so must what it calls), or its body is compiled for the baseline only.
pub trait Kernel {
    /// What the work computes.
    type Output;
    /// Does the work.
    fn run(self) -> Self::Output;
}

/// The vector instructions the metric's loops use, narrowest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Path {
    /// What the build targets: SSE2 (4 f32 lanes) on x86-64, the target's own vectors elsewhere.
    Baseline,
    /// x86-64 with AVX2: 8 lanes.
    Avx2,
    /// x86-64 with AVX-512 (F, BW, VL): 16 lanes.
    Avx512,
}

impl Path {
    /// `"avx512"`, `"avx2"`, or `"sse2"` (`"baseline"` off x86-64), as the bench prints it.
    pub fn name(self) -> &'static str {
        match self {
            Path::Avx512 => "avx512",
            Path::Avx2 => "avx2",
            Path::Baseline if cfg!(target_arch = "x86_64") => "sse2",
            Path::Baseline => "baseline",
        }
    }
}

thread_local! {
    /// [`with_path`]'s limit for work run on this thread.
    static LIMIT: std::cell::Cell<Option<Path>> = const { std::cell::Cell::new(None) };
}

/// The path [`run`] takes on this thread now: the best detected, or [`with_path`]'s limit.
pub fn path() -> Path {
    let best = detected();
    LIMIT
        .with(|l| l.get())
        .map_or(best, |limit| limit.min(best))
}

/// The best path this CPU supports (detected once).
pub fn detected() -> Path {
    #[cfg(target_arch = "x86_64")]
    {
        static BEST: std::sync::OnceLock<Path> = std::sync::OnceLock::new();
        *BEST.get_or_init(|| {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx512f") && has!("avx512bw") && has!("avx512vl") {
                Path::Avx512
            } else if has!("avx2") {
                Path::Avx2
            } else {
                Path::Baseline
            }
        })
    }
    #[cfg(not(target_arch = "x86_64"))]
    Path::Baseline
}

/// Runs `f` with every kernel run on this thread taking at most `limit`, whatever the CPU
/// has: tests use it to check that the paths give the same bits, the bench to show each.
/// The SSIM band threads take their caller's path.
pub fn with_path<R>(limit: Path, f: impl FnOnce() -> R) -> R {
    let before = LIMIT.with(|l| l.replace(Some(limit)));
    let out = f();
    LIMIT.with(|l| l.set(before));
    out
}

/// [`with_path`] with the baseline.
pub fn with_baseline<R>(f: impl FnOnce() -> R) -> R {
    with_path(Path::Baseline, f)
}

/// Runs `f` on this thread with [`path`] at most `path`: a band thread takes its caller's.
pub(crate) fn inherit<R>(path: Path, f: impl FnOnce() -> R) -> R {
    with_path(path, f)
}

/// Runs `kernel` on `path` (what [`path`] said on the thread that chose it, so that band
/// threads follow their caller), never on one the CPU lacks.
#[allow(unsafe_code)]
pub fn run_on<K: Kernel>(path: Path, kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    match path.min(detected()) {
        // SAFETY: `avx512` and `avx2` only require the CPU to support the target features
        // they enable, and `detected()` confirmed those with `is_x86_feature_detected!`
        // (a path is never above what it detected).
        Path::Avx512 => return unsafe { avx512(kernel) },
        Path::Avx2 => return unsafe { avx2(kernel) },
        Path::Baseline => {}
    }
    let _ = path;
    kernel.run()
}

/// Runs `kernel` on this thread's [`path`].
pub fn run<K: Kernel>(kernel: K) -> K::Output {
    run_on(path(), kernel)
}

/// The kernel compiled with AVX2: `run` and everything it inlines get 8-lane vectors.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

/// The kernel compiled with AVX-512: 16 lanes (AVX-512 implies FMA, but Rust never fuses a
/// multiply and an add it was not told to, so the bits stay the baseline's).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512bw,avx512vl")]
fn avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Sum<'a>(&'a [f32]);
    impl Kernel for Sum<'_> {
        type Output = f32;
        #[inline(always)]
        fn run(self) -> f32 {
            self.0.iter().fold(0.0, |s, &v| s * 0.5 + v)
        }
    }

    #[test]
    fn both_paths_give_the_same_bits() {
        let values: Vec<f32> = (0..1000).map(|i| (i as f32).sqrt() * 1.7).collect();
        let best = run(Sum(&values));
        for limit in [Path::Baseline, Path::Avx2, Path::Avx512] {
            let limited = with_path(limit, || {
                assert_eq!(path(), limit.min(detected()));
                run(Sum(&values))
            });
            assert_eq!(best.to_bits(), limited.to_bits(), "{limit:?}");
        }
        assert_eq!(path(), detected());
        assert!(["avx512", "avx2", "sse2", "baseline"].contains(&path().name()));
    }
}
