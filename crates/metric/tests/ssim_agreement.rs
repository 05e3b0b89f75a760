//! Checks our SSIM against scikit-image's, per channel, on the committed fixture pairs.
//!
//! The expected values were produced by `tests/fixtures/ssim/make_expected.py` (float64
//! scikit-image `structural_similarity` with the canonical Gaussian settings); no Python is
//! needed here. Run with `--nocapture` to see the largest difference, which is the figure to
//! quote for how closely the f32 implementation tracks the float64 reference.

use std::path::{Path, PathBuf};

use kata_metric::ssim::{ssim_rgb, ColourSsim};
use serde::Deserialize;

/// Largest allowed |ours - skimage| per channel. Our arithmetic is f32, skimage's float64.
const TOLERANCE: f64 = 1e-5;

#[derive(Deserialize)]
struct Expected {
    skimage_version: String,
    pairs: Vec<Pair>,
}

#[derive(Deserialize)]
struct Pair {
    name: String,
    a: String,
    b: String,
    width: u32,
    height: u32,
    ssim: ColourSsim,
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ssim")
}

fn load(dir: &Path, file: &str) -> image::RgbaImage {
    let path = dir.join(file);
    image::open(&path)
        .unwrap_or_else(|e| panic!("cannot read fixture {}: {e}", path.display()))
        .to_rgba8()
}

#[test]
fn agrees_with_scikit_image() {
    let dir = fixtures();
    let json_path = dir.join("expected.json");
    let json = std::fs::read_to_string(&json_path).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}); regenerate it with make_expected.py",
            json_path.display()
        )
    });
    let expected: Expected = serde_json::from_str(&json).expect("expected.json is malformed");
    assert!(!expected.pairs.is_empty(), "expected.json lists no pairs");

    let mut worst = (0.0f64, String::new());
    let mut failures = Vec::new();
    for pair in &expected.pairs {
        let a = load(&dir, &pair.a);
        let b = load(&dir, &pair.b);
        assert_eq!(a.dimensions(), (pair.width, pair.height), "{}", pair.name);
        let ours = ssim_rgb(&a, &b).unwrap_or_else(|e| panic!("{}: {e}", pair.name));
        let channels = [
            ("red", ours.red, pair.ssim.red),
            ("green", ours.green, pair.ssim.green),
            ("blue", ours.blue, pair.ssim.blue),
        ];
        for (channel, got, want) in channels {
            let diff = (got - want).abs();
            println!(
                "{:24} {channel:5} ours {got:.9} skimage {want:.9} diff {diff:.2e}",
                pair.name
            );
            if diff > worst.0 {
                worst = (diff, format!("{} {channel}", pair.name));
            }
            if diff.is_nan() || diff > TOLERANCE {
                failures.push(format!(
                    "{} {channel}: ours {got} vs skimage {want} (diff {diff:.3e})",
                    pair.name
                ));
            }
        }
        // Identical scores in skimage must be identical (exactly 1.0) in ours too.
        if pair.ssim
            == (ColourSsim {
                red: 1.0,
                green: 1.0,
                blue: 1.0,
            })
        {
            assert_eq!(ours.score(), 1.0, "{}", pair.name);
        }
    }
    println!(
        "largest |ours - skimage {}| = {:.3e} ({}) over {} pairs x 3 channels",
        expected.skimage_version,
        worst.0,
        worst.1,
        expected.pairs.len()
    );
    assert!(
        failures.is_empty(),
        "SSIM disagrees with scikit-image by more than {TOLERANCE:e}:\n{}",
        failures.join("\n")
    );
}
