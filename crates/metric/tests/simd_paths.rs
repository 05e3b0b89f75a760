//! The AVX-512 and AVX2 copies of the kernels and the baseline (SSE2) one give the same bits for every
//! entry point, on one thread and on several: a grade does not depend on the CPU that
//! computed it (src/simd.rs says why no fused multiply-add). On a CPU without the wide paths
//! the runs take the baseline and the test still checks the thread counts.

use image::{Rgba, RgbaImage};
use kata_metric::region::{drawn_either_grown, graded_and_whole, region_and_whole_ssim};
use kata_metric::simd::{self, with_path, Path};
use kata_metric::ssim::{ssim_map, ssim_plane, ssim_rgb, with_threads};

/// xorshift64, so the test needs no extra crates.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

/// A shaded disc on a grey background, moved by `dx`, with `noise` levels of noise.
fn scene(w: u32, h: u32, dx: f32, noise: u64, rng: &mut Rng) -> RgbaImage {
    RgbaImage::from_fn(w, h, |x, y| {
        let (fx, fy) = ((x as f32 - dx) / w as f32, y as f32 / h as f32);
        let (cx, cy) = (fx - 0.5, fy - 0.5);
        let base = if cx * cx + cy * cy < 0.08 {
            [
                (250.0 * fx) as i64,
                (128.0 + 90.0 * (fx * 17.0).sin()) as i64,
                30,
            ]
        } else {
            [89, 89, 89]
        };
        let px = base.map(|c| {
            let d = if noise == 0 {
                0
            } else {
                (rng.next() % (2 * noise + 1)) as i64 - noise as i64
            };
            (c + d).clamp(0, 255) as u8
        });
        Rgba([px[0], px[1], px[2], 255])
    })
}

#[test]
fn the_vector_paths_and_the_threads_change_no_bit() {
    println!("vector path here: {}", simd::detected().name());
    let mut rng = Rng(0xa5a5_1234_5678_9abc);
    // Widths around multiples of 4 and 8 lanes (the map is 10 narrower), odd heights.
    for (w, h) in [
        (11, 11),
        (19, 13),
        (26, 40),
        (27, 31),
        (64, 64),
        (203, 117),
        (300, 257),
    ] {
        let expected = scene(w, h, 0.0, 0, &mut rng);
        let actual = scene(w, h, 1.5, 3, &mut rng);
        let (pa, pb): (Vec<f32>, Vec<f32>) = actual
            .as_raw()
            .chunks_exact(4)
            .zip(expected.as_raw().chunks_exact(4))
            .map(|(p, q)| (f32::from(p[1]), f32::from(q[1])))
            .unzip();
        let (wu, hu) = (w as usize, h as usize);
        let all = || {
            let region = drawn_either_grown(&actual, &expected, [89, 89, 89], 8, 5);
            (
                ssim_rgb(&actual, &expected).unwrap(),
                region_and_whole_ssim(&actual, &expected, &region).unwrap(),
                graded_and_whole(&actual, &expected).unwrap(),
                ssim_map(&pa, &pb, wu, hu).unwrap(),
                ssim_plane(&pa, &pb, wu, hu).unwrap(),
                region,
            )
        };
        let best = with_threads(1, all);
        for threads in [1, 2, 3] {
            for limit in [Path::Baseline, Path::Avx2] {
                let limited = with_path(limit, || with_threads(threads, all));
                assert_eq!(limited, best, "{w}x{h}, {limit:?} on {threads} threads");
            }
            assert_eq!(
                with_threads(threads, all),
                best,
                "{w}x{h} on {threads} threads"
            );
        }
    }
}
