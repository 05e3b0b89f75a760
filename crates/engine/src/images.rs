//! Image plumbing: raw runner outputs to images, PNG encoding, and the images written for
//! students (actual, expected, difference).

use anyhow::Context;
use image::{ImageEncoder, RgbaImage};
use std::path::Path;

/// Turns a runner's raw RGBA8 bytes into an image, refusing a byte count that does not match the
/// scene's size (a malformed output is a failure, never a panic).
pub fn from_raw(width: u32, height: u32, bytes: Vec<u8>) -> Result<RgbaImage, String> {
    let expected = width as usize * height as usize * 4;
    if bytes.len() != expected {
        return Err(format!(
            "the output has {} bytes, but a {width}x{height} RGBA8 image has {expected}",
            bytes.len()
        ));
    }
    Ok(RgbaImage::from_raw(width, height, bytes).expect("length checked"))
}

/// Encodes an image as PNG with fixed settings, so the same pixels always give the same bytes
/// (the manifest hashes them).
pub fn png_bytes(image: &RgbaImage) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(
        image.as_raw(),
        image.width(),
        image.height(),
        image::ExtendedColorType::Rgba8,
    )
    .context("encoding PNG")?;
    Ok(out)
}

/// Writes an image as PNG, creating folders as needed. The file appears whole or not at all
/// (written beside it, then renamed), so a concurrent reader never sees half an image.
pub fn write_png(path: &Path, image: &RgbaImage) -> anyhow::Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let partial = path.with_extension(format!("{}.partial", std::process::id()));
    std::fs::write(&partial, png_bytes(image)?)
        .with_context(|| format!("writing {}", partial.display()))?;
    std::fs::rename(&partial, path).with_context(|| format!("writing {}", path.display()))
}

/// The difference image: the largest channel difference per pixel, amplified 4x so that a
/// one-level difference is still visible, in red on black.
pub fn difference(actual: &RgbaImage, expected: &RgbaImage) -> RgbaImage {
    let (w, h) = (
        actual.width().min(expected.width()),
        actual.height().min(expected.height()),
    );
    RgbaImage::from_fn(w, h, |x, y| {
        let a = actual.get_pixel(x, y).0;
        let e = expected.get_pixel(x, y).0;
        let d = (0..3).map(|c| a[c].abs_diff(e[c])).max().unwrap_or(0);
        let v = (d as u32 * 4).min(255) as u8;
        image::Rgba([v, v / 4, v / 4, 255])
    })
}
