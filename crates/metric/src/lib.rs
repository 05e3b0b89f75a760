//! shader-kata's image metrics, a crate of their own (the harness re-exports it as
//! `harness::metric`). Grading uses canonical SSIM ([`ssim`]) averaged over the drawn region
//! ([`region`]); image-compare's SSIM is not the same measure (8x8 tiles, an unnormalised
//! covariance) and is only shown beside it by `compare`. [`variants`] holds the cheaper or
//! different metrics `harness tradeoff` measures against canonical SSIM; [`simd`] picks the
//! vector width the hot loops run at, and [`bench`] measures them.
//!
//! `variants` and `bench` call image-compare, so they are behind the `image-compare` feature,
//! off by default: the grader's crates (kata-compare, kata-engine) link the metric without it,
//! and only the benchmarks and the trade-off report (kata-bench, and so the CLI) turn it on.

#[cfg(feature = "image-compare")]
pub mod bench;
mod filter;
pub mod region;
pub mod simd;
pub mod ssim;
#[cfg(feature = "image-compare")]
pub mod variants;
