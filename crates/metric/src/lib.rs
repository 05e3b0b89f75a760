//! Image metrics. Grading uses canonical SSIM ([`ssim`]) averaged over the drawn region
//! ([`region`]); image-compare's SSIM is not the same measure (8x8 tiles, an unnormalised
//! covariance) and is only shown beside it by `compare`. [`variants`] holds the cheaper or
//! different metrics `harness tradeoff` measures against canonical SSIM.

pub mod region;
pub mod ssim;
pub mod variants;
