//! The fast SSIM (separable, ring-buffered, banded over threads, region sums fused into one
//! pass) against a straightforward reference kept here: the textbook definition in f64, an
//! 11x11 Gaussian window evaluated directly at every interior pixel, covariance as
//! E[ab] - E[a]E[b]. Random and course-like images, odd sizes, the 11x11 minimum, constant
//! and all-black images (exactly 1.0), any number of threads (bitwise the same).

use harness::compare::picture::{graded_and_whole_ssim, graded_ssim};
use harness::metric::region::{region_and_whole_ssim, region_ssim};
use harness::metric::ssim::{ssim_map, ssim_plane, ssim_rgb, with_threads, ColourSsim};
use image::{Rgba, RgbaImage};

/// Largest allowed |fast - reference| for a mean. The fast one is f32 arithmetic: over the
/// whole image it stays within a few 1e-7 of f64, over a small region (the mean of fewer
/// pixels) up to about 1e-6, as the implementation before the banded one did too.
const MEAN_TOLERANCE: f64 = 5e-6;
/// Largest allowed |fast - reference| for one map pixel: about 5.5e-5 at worst here, where a
/// window holds a sharp edge in one image and flat background in the other (f32 second
/// moments of values up to 255 lose bits where the variance is small; the implementation
/// before the banded one gave the same values, bit for bit). Means average this out.
const PIXEL_TOLERANCE: f64 = 2e-4;

/// xorshift64, so the test needs no extra crates.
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

/// The reference SSIM map of one channel, straight from Wang et al. 2004 in f64.
fn reference_map(a: &RgbaImage, b: &RgbaImage, c: usize) -> Vec<f64> {
    let (w, h) = (a.width() as usize, a.height() as usize);
    let g: Vec<f64> = (0..11)
        .map(|i| (-((i as f64 - 5.0).powi(2)) / (2.0 * 1.5 * 1.5)).exp())
        .collect();
    let norm: f64 = g.iter().sum::<f64>().powi(2);
    let (c1, c2) = ((0.01f64 * 255.0).powi(2), (0.03f64 * 255.0).powi(2));
    let value =
        |img: &RgbaImage, x: usize, y: usize| f64::from(img.get_pixel(x as u32, y as u32)[c]);
    let mut out = Vec::with_capacity((w - 10) * (h - 10));
    for oy in 0..h - 10 {
        for ox in 0..w - 10 {
            let (mut ux, mut uy, mut uxx, mut uyy, mut uxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for j in 0..11 {
                for i in 0..11 {
                    let k = g[i] * g[j] / norm;
                    let (x, y) = (value(a, ox + i, oy + j), value(b, ox + i, oy + j));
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

/// The region grading uses, by brute force: a pixel counts if some pixel within 5 (in both
/// directions) differs from the reference's corner colour by more than 8 levels in a channel,
/// in either image.
fn reference_region(actual: &RgbaImage, expected: &RgbaImage) -> Vec<bool> {
    let (w, h) = (actual.width() as i64, actual.height() as i64);
    let bg = expected.get_pixel(0, 0);
    let drawn = |img: &RgbaImage, x: i64, y: i64| {
        let p = img.get_pixel(x as u32, y as u32);
        (0..3).any(|c| p[c].abs_diff(bg[c]) > 8)
    };
    let mut out = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let mut any = false;
            for yy in (y - 5).max(0)..=(y + 5).min(h - 1) {
                for xx in (x - 5).max(0)..=(x + 5).min(w - 1) {
                    any |= drawn(actual, xx, yy) || drawn(expected, xx, yy);
                }
            }
            out.push(any);
        }
    }
    out
}

/// Reference means per channel: whole map, and over the region (whole where it is empty).
fn reference_means(a: &RgbaImage, b: &RgbaImage, region: &[bool]) -> ([f64; 3], [f64; 3]) {
    let w = a.width() as usize;
    let ow = w - 10;
    let mut whole = [0.0; 3];
    let mut inside = [0.0; 3];
    for c in 0..3 {
        let map = reference_map(a, b, c);
        whole[c] = map.iter().sum::<f64>() / map.len() as f64;
        let (mut sum, mut n) = (0.0, 0usize);
        for (i, v) in map.iter().enumerate() {
            if region[(i / ow + 5) * w + i % ow + 5] {
                sum += v;
                n += 1;
            }
        }
        inside[c] = if n > 0 { sum / n as f64 } else { whole[c] };
    }
    (whole, inside)
}

fn channels(s: &ColourSsim) -> [f64; 3] {
    [s.red, s.green, s.blue]
}

fn noise(w: u32, h: u32, rng: &mut Rng) -> RgbaImage {
    RgbaImage::from_fn(w, h, |_, _| {
        let v = rng.next();
        Rgba([v as u8, (v >> 8) as u8, (v >> 16) as u8, 255])
    })
}

/// A rendered-looking scene: a grey background with a shaded triangle-ish shape and a disc,
/// like the course's exercises, offset by `dx` pixels.
fn scene(w: u32, h: u32, dx: f32) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let (fx, fy) = ((x as f32 - dx) / w as f32, y as f32 / h as f32);
        let (cx, cy) = (fx - 0.6, fy - 0.4);
        if cx * cx + cy * cy < 0.04 {
            Rgba([
                (255.0 * fx) as u8,
                (128.0 + 100.0 * (fx * 20.0).sin()) as u8,
                40,
                255,
            ])
        } else if fy > 0.3 && (fx - 0.3).abs() < (fy - 0.3) * 0.5 {
            Rgba([230, (255.0 * fy) as u8, (255.0 * (1.0 - fx)) as u8, 255])
        } else {
            Rgba([89, 89, 89, 255])
        }
    })
}

fn perturb(img: &RgbaImage, levels: u64, rng: &mut Rng) -> RgbaImage {
    let mut out = img.clone();
    for p in out.pixels_mut() {
        for c in &mut p.0[..3] {
            let d = rng.below(2 * levels + 1) as i32 - levels as i32;
            *c = (i32::from(*c) + d).clamp(0, 255) as u8;
        }
    }
    out
}

/// Every pair: (name, actual, expected).
fn pairs() -> Vec<(String, RgbaImage, RgbaImage)> {
    let mut rng = Rng(0x5eed_1234_abcd_9876);
    let mut out = Vec::new();
    for (w, h) in [
        (11, 11),
        (12, 11),
        (11, 14),
        (13, 17),
        (37, 23),
        (64, 64),
        (101, 37),
        (150, 131),
    ] {
        let a = noise(w, h, &mut rng);
        let b = noise(w, h, &mut rng);
        out.push((format!("noise {w}x{h} vs noise"), a.clone(), b));
        let near = perturb(&a, 20, &mut rng);
        out.push((format!("noise {w}x{h} vs +-20"), near, a));
    }
    for (w, h) in [(64, 64), (97, 61), (256, 129)] {
        let a = scene(w, h, 0.0);
        out.push((
            format!("scene {w}x{h} +-1"),
            perturb(&a, 1, &mut rng),
            a.clone(),
        ));
        out.push((
            format!("scene {w}x{h} moved 2 px"),
            scene(w, h, 2.0),
            a.clone(),
        ));
        let blank = RgbaImage::from_pixel(w, h, Rgba([89, 89, 89, 255]));
        out.push((format!("scene {w}x{h} nothing drawn"), blank, a.clone()));
        let mut swapped = a.clone();
        for p in swapped.pixels_mut() {
            p.0.swap(0, 2);
        }
        out.push((format!("scene {w}x{h} red/blue swapped"), swapped, a));
    }
    out
}

#[test]
fn fast_ssim_matches_the_reference_definition() {
    let mut worst = (0.0f64, String::new());
    let mut worst_pixel = (0.0f64, String::new());
    for (name, actual, expected) in pairs() {
        let region = reference_region(&actual, &expected);
        let (whole, inside) = reference_means(&actual, &expected, &region);
        let fast_whole = channels(&ssim_rgb(&actual, &expected).unwrap());
        let fast_graded = channels(&graded_ssim(&actual, &expected).unwrap());
        let (graded, also_whole) = graded_and_whole_ssim(&actual, &expected).unwrap();
        assert_eq!(
            channels(&graded),
            fast_graded,
            "{name}: one pass, same graded"
        );
        assert_eq!(
            channels(&also_whole),
            fast_whole,
            "{name}: one pass, same whole"
        );
        for c in 0..3 {
            for (what, got, want) in [
                ("whole", fast_whole[c], whole[c]),
                ("region", fast_graded[c], inside[c]),
            ] {
                let d = (got - want).abs();
                if d > worst.0 {
                    worst = (d, format!("{name} {what} channel {c}"));
                }
                assert!(
                    d <= MEAN_TOLERANCE,
                    "{name} {what} channel {c}: fast {got} vs reference {want} (|d| {d:.2e})"
                );
            }
        }
        // The map, per pixel, for one channel.
        let (w, h) = (actual.width() as usize, actual.height() as usize);
        let plane = |img: &RgbaImage| -> Vec<f32> {
            img.as_raw()
                .chunks_exact(4)
                .map(|p| f32::from(p[1]))
                .collect()
        };
        let map = ssim_map(&plane(&actual), &plane(&expected), w, h).unwrap();
        let want = reference_map(&actual, &expected, 1);
        assert_eq!(map.values.len(), want.len());
        for (i, (&got, &want)) in map.values.iter().zip(&want).enumerate() {
            let d = (f64::from(got) - want).abs();
            if d > worst_pixel.0 {
                worst_pixel = (d, format!("{name} map #{i}"));
            }
            assert!(d <= PIXEL_TOLERANCE, "{name} map #{i}: {got} vs {want}");
        }
        let mean = ssim_plane(&plane(&actual), &plane(&expected), w, h).unwrap();
        assert!((mean - whole[1]).abs() <= MEAN_TOLERANCE, "{name} plane");
    }
    println!(
        "largest |fast - reference| of a mean = {:.3e} ({})",
        worst.0, worst.1
    );
    println!(
        "largest |fast - reference| of a map pixel = {:.3e} ({})",
        worst_pixel.0, worst_pixel.1
    );
}

#[test]
fn the_number_of_threads_changes_no_bit() {
    let mut rng = Rng(99);
    for (w, h) in [(11, 11), (40, 300), (300, 40), (257, 255), (513, 200)] {
        let expected = scene(w, h, 0.0);
        let actual = perturb(&scene(w, h, 1.0), 3, &mut rng);
        let region = reference_region(&actual, &expected);
        let (pa, pb): (Vec<f32>, Vec<f32>) = actual
            .as_raw()
            .chunks_exact(4)
            .zip(expected.as_raw().chunks_exact(4))
            .map(|(p, q)| (f32::from(p[0]), f32::from(q[0])))
            .unzip();
        let (wu, hu) = (w as usize, h as usize);
        let all = |threads: usize| {
            with_threads(threads, || {
                (
                    ssim_rgb(&actual, &expected).unwrap(),
                    region_ssim(&actual, &expected, &region).unwrap(),
                    region_and_whole_ssim(&actual, &expected, &region).unwrap(),
                    ssim_map(&pa, &pb, wu, hu).unwrap(),
                    ssim_plane(&pa, &pb, wu, hu).unwrap(),
                )
            })
        };
        let one = all(1);
        for threads in [2, 3, 7, 64] {
            assert_eq!(all(threads), one, "{w}x{h} on {threads} threads");
        }
    }
}

#[test]
fn constant_and_black_images_score_exactly_one_on_any_threads() {
    for threads in [1, 2, 5] {
        with_threads(threads, || {
            for v in [0u8, 1, 89, 128, 254, 255] {
                for (w, h) in [(11, 11), (11, 12), (13, 11), (77, 301), (300, 300)] {
                    let img = RgbaImage::from_pixel(w, h, Rgba([v, v, v, 255]));
                    let s = ssim_rgb(&img, &img).unwrap();
                    assert_eq!(channels(&s), [1.0; 3], "{v} at {w}x{h}");
                    let (graded, whole) = graded_and_whole_ssim(&img, &img).unwrap();
                    assert_eq!(channels(&graded), [1.0; 3], "{v} at {w}x{h}");
                    assert_eq!(channels(&whole), [1.0; 3], "{v} at {w}x{h}");
                    let plane = vec![f32::from(v); (w * h) as usize];
                    let (wu, hu) = (w as usize, h as usize);
                    assert_eq!(ssim_plane(&plane, &plane, wu, hu), Ok(1.0));
                    let map = ssim_map(&plane, &plane, wu, hu).unwrap();
                    assert!(map.values.iter().all(|&x| x == 1.0));
                }
            }
            // All black, alpha 0 too: the untouched target.
            let empty = RgbaImage::new(64, 64);
            assert_eq!(ssim_rgb(&empty, &empty).unwrap().score(), 1.0);
            assert_eq!(graded_ssim(&empty, &empty).unwrap().score(), 1.0);
            // Identical non-constant images too.
            let img = scene(130, 90, 0.0);
            assert_eq!(channels(&ssim_rgb(&img, &img).unwrap()), [1.0; 3]);
            assert_eq!(channels(&graded_ssim(&img, &img).unwrap()), [1.0; 3]);
        });
    }
}

/// The metric's graded region (kata-metric, vectorised, banded) is the one the diagnoses use
/// (`compare::diagnose::Mask`, its union grown), and its tolerance is theirs.
#[test]
fn the_graded_region_is_the_diagnoses_mask_union_grown() {
    use harness::compare::diagnose::Mask;
    use harness::metric::region::{drawn_either_grown, DRAWN_LEVELS};
    let mut rng = Rng(0x2545_f491);
    for (w, h) in [(1, 1), (3, 17), (11, 11), (20, 9), (64, 48), (300, 257)] {
        for density in [1u64, 20, 200] {
            // Mostly the background (40, 50, 60) within a few levels, some drawn, some exactly
            // at the tolerance.
            let mut random = || {
                RgbaImage::from_fn(w, h, |_, _| {
                    let v = rng.next();
                    let d = if v % 1000 < density {
                        (v >> 10) as u8
                    } else {
                        ((v >> 10) % 17) as u8
                    };
                    let mut p = [40u8, 50, 60, 255];
                    let c = ((v >> 20) % 3) as usize;
                    p[c] = if v & (1 << 30) != 0 {
                        p[c].saturating_add(d)
                    } else {
                        p[c].saturating_sub(d)
                    };
                    Rgba(p)
                })
            };
            let (a, b) = (random(), random());
            let bg = [40, 50, 60];
            let (ma, mb) = (Mask::drawn(&a, bg), Mask::drawn(&b, bg));
            for radius in [0u32, 1, 5, 30] {
                let want = ma.union_grown(&mb, radius);
                for threads in [1, 2, 3] {
                    let got = with_threads(threads, || {
                        drawn_either_grown(&a, &b, bg, DRAWN_LEVELS, radius as usize)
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
