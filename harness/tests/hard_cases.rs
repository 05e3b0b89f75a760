//! Numerically hard cases stay finite and documented: SSIM of constant and all-black images,
//! images smaller than the 11x11 window, extreme values, every metric variant the trade-off
//! report measures, and the particle hard cases over 10,000 steps.

use harness::compare::picture::graded_ssim;
use harness::metric::ssim::{ssim_map, ssim_plane, ssim_rgb, SsimError};
use harness::metric::variants::MetricVariant;
use harness::particles::initial::HardCase;
use harness::particles::stability::{spread, SURVEY_DT, SURVEY_EFFECTS};
use harness::particles::EffectSet;
use image::{Rgba, RgbaImage};

fn constant(w: u32, h: u32, v: u8) -> RgbaImage {
    RgbaImage::from_pixel(w, h, Rgba([v, v, v, 255]))
}

/// Alternating 0 and 255 pixels: the largest variance an 8-bit image can have.
fn checker(w: u32, h: u32, phase: u32) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let v = if (x + y + phase).is_multiple_of(2) {
            0
        } else {
            255
        };
        Rgba([v, v, v, 255])
    })
}

#[test]
fn identical_constant_and_black_images_score_exactly_one() {
    for v in [0u8, 1, 127, 254, 255] {
        for (w, h) in [(11, 11), (12, 40), (256, 256)] {
            let img = constant(w, h, v);
            let s = ssim_rgb(&img, &img).unwrap();
            assert_eq!((s.red, s.green, s.blue), (1.0, 1.0, 1.0), "{v} at {w}x{h}");
            assert_eq!(
                graded_ssim(&img, &img).unwrap().score(),
                1.0,
                "{v} at {w}x{h}"
            );
        }
    }
    // Transparent black, the untouched target: alpha is ignored, still exactly 1.
    let empty = RgbaImage::new(64, 64);
    assert_eq!(ssim_rgb(&empty, &empty).unwrap().score(), 1.0);
    for v in MetricVariant::ALL {
        let s = v.score(&empty, &empty).unwrap();
        assert!((s - 1.0).abs() < 1e-12, "{}: {s}", v.name());
    }
}

#[test]
fn black_against_white_is_the_luminance_term_and_finite() {
    // No variance anywhere: SSIM is (2 ux uy + C1) / (ux^2 + uy^2 + C1) = C1 / (255^2 + C1).
    let (black, white) = (constant(64, 64, 0), constant(64, 64, 255));
    let expected = 6.5025 / (255.0f64 * 255.0 + 6.5025);
    let s = ssim_rgb(&black, &white).unwrap();
    assert!((s.score() - expected).abs() < 1e-9, "{s:?}");
    assert_eq!(ssim_rgb(&white, &black).unwrap(), s, "symmetric");
    for v in MetricVariant::ALL {
        let s = v.score(&black, &white).unwrap();
        assert!(
            s.is_finite() && (-1.0..0.05).contains(&s),
            "{}: {s}",
            v.name()
        );
    }
}

#[test]
fn extreme_values_stay_within_minus_one_and_one() {
    // 0/255 checkerboards: against itself exactly 1; against its inverse (perfectly
    // anti-correlated) close to -1 but never below; against flat grey, near 0.
    let (a, inverse, grey) = (
        checker(48, 44, 0),
        checker(48, 44, 1),
        constant(48, 44, 128),
    );
    assert_eq!(ssim_rgb(&a, &a).unwrap().score(), 1.0);
    let anti = ssim_rgb(&a, &inverse).unwrap().score();
    assert!((-1.0..-0.9).contains(&anti), "{anti}");
    let flat = ssim_rgb(&a, &grey).unwrap().score();
    assert!(flat.is_finite() && flat.abs() < 0.01, "{flat}");
    let map = ssim_map(&vec![0.0; 40 * 30], &vec![255.0; 40 * 30], 40, 30).unwrap();
    assert!(map
        .values
        .iter()
        .all(|v| v.is_finite() && (-1.0..=1.0).contains(v)));
    for v in MetricVariant::ALL {
        for (x, y) in [(&a, &inverse), (&a, &grey), (&grey, &a)] {
            let s = v.score(x, y).unwrap();
            assert!(
                s.is_finite() && (-1.0..=1.0).contains(&s),
                "{}: {s}",
                v.name()
            );
        }
    }
}

#[test]
fn images_smaller_than_the_window_are_an_error_not_a_nan() {
    for (w, h) in [(0, 0), (1, 1), (10, 10), (10, 64), (64, 10)] {
        let img = constant(w, h, 100);
        assert_eq!(
            ssim_rgb(&img, &img),
            Err(SsimError::TooSmall {
                width: w as usize,
                height: h as usize
            })
        );
        let message = graded_ssim(&img, &img).unwrap_err().to_string();
        assert!(message.contains("render at least 11x11"), "{message}");
        for v in MetricVariant::ALL {
            let e = v.score(&img, &img).unwrap_err();
            assert!(e.contains("11x11"), "{}: {e}", v.name());
        }
    }
    // Exactly one window: a single SSIM value, still exactly 1 for identical images.
    let one = checker(11, 11, 0);
    assert_eq!(ssim_rgb(&one, &one).unwrap().score(), 1.0);
    assert_eq!(
        ssim_map(&[7.0; 121], &[7.0; 121], 11, 11).unwrap().values,
        vec![1.0]
    );
    assert!(ssim_plane(&[0.0; 121], &[255.0; 121], 11, 11)
        .unwrap()
        .is_finite());
    // The downscaled variants need a window after shrinking: an error with the size.
    let small = checker(20, 20, 0);
    let e = MetricVariant::Downscaled(2)
        .score(&small, &small)
        .unwrap_err();
    assert!(e.contains("10x10"), "{e}");
}

#[test]
fn the_particle_hard_cases_stay_finite_and_accepted_for_ten_thousand_steps() {
    // Every small hard case, the course's effects and all five, 10,000 steps, each arithmetic
    // variant against the unfused reference by tolerances alone (no variant to hide behind),
    // lockstep every 10 steps over the first 1,000 and at the end of the run.
    for case in HardCase::ALL {
        if matches!(case, HardCase::Large | HardCase::TenThousand) {
            continue; // below: the course's 10,000 particles; 1,000,003 only in the bench
        }
        for set in [EffectSet::COURSE, EffectSet::ALL] {
            let s = spread(case, set, &SURVEY_EFFECTS, SURVEY_DT, 10_000, (10, 1_000));
            assert!(s.finite, "{s:?}");
            assert!(s.lockstep_accepts && s.end_of_run_accepts, "{s:?}");
            assert!(s.max_f32_vs_f64.is_finite(), "{s:?}");
        }
    }
}

#[test]
fn ten_thousand_particles_stay_finite_for_ten_thousand_steps_with_the_course_effects() {
    let s = spread(
        HardCase::TenThousand,
        EffectSet::COURSE,
        &SURVEY_EFFECTS,
        SURVEY_DT,
        10_000,
        (10, 1_000),
    );
    assert!(
        s.finite && s.lockstep_accepts && s.end_of_run_accepts,
        "{s:?}"
    );
    // Measured: at most 2 particles beyond the trajectory tolerance; 1% (100) allowed.
    assert!(s.end_of_run_outliers <= 10, "{s:?}");
}
