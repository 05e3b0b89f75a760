//! The `points` comparison (Exercise 5's render): every final particle must show as a point at
//! its place in the target, and nothing else may be drawn. It is graded from the submission's
//! own particle buffer, so it needs no reference image and does not depend on how a GPU rounds
//! the simulation.

use crate::report::{CheckResult, Diagnosis};
use headless::Particle;
use image::RgbaImage;
use std::collections::HashMap;

/// Share of the (graded) particles that must show, and of drawn pixels that must have a
/// particle near: not 100%, so that a rasteriser's tie rules at pixel edges cannot fail a
/// correct render.
const REQUIRED: f64 = 0.99;

/// The pixel a particle's point covers, if inside the target: clip space -1..1 maps to the
/// target's width and height, y pointing up.
fn pixel(p: &Particle, width: u32, height: u32) -> Option<(u32, u32)> {
    let (x, y) = (p.position[0] as f64, p.position[1] as f64);
    if !(-1.0..=1.0).contains(&x) || !(-1.0..=1.0).contains(&y) {
        return None;
    }
    // A particle on the right or bottom wall maps to the pixel just past the edge; its point,
    // if drawn, lights the edge pixel.
    let px = ((x + 1.0) * 0.5 * width as f64)
        .floor()
        .min(width as f64 - 1.0);
    let py = ((1.0 - y) * 0.5 * height as f64)
        .floor()
        .min(height as f64 - 1.0);
    Some((px as u32, py as u32))
}

/// The background: the most common colour where no particle is, other than the ink (the
/// colour most particles' own pixels show): lines or shapes drawn between the particles can
/// cover more of the free pixels than the clear colour does. When every free pixel is the ink,
/// the image is one colour and that is the background; when particles cover every pixel
/// (a million of them on 256x256, as ex5's `large` scene once drew), the course's clear colour,
/// black.
fn background(image: &RgbaImage, occupied: &[bool], per_pixel: &[usize]) -> [u8; 3] {
    let colour = |p: &image::Rgba<u8>| [p[0], p[1], p[2]];
    let most = |counts: HashMap<[u8; 3], usize>, not: Option<[u8; 3]>| {
        counts
            .into_iter()
            .filter(|(c, _)| Some(*c) != not)
            .max_by_key(|(_, n)| *n)
            .map(|(c, _)| c)
    };
    let mut inks: HashMap<[u8; 3], usize> = HashMap::new();
    for (p, &n) in image.pixels().zip(per_pixel) {
        if n > 0 {
            *inks.entry(colour(p)).or_default() += n;
        }
    }
    let ink = most(inks, None);
    let mut counts: HashMap<[u8; 3], usize> = HashMap::new();
    for (p, taken) in image.pixels().zip(occupied) {
        if !taken {
            *counts.entry(colour(p)).or_default() += 1;
        }
    }
    let free = !counts.is_empty();
    match most(counts, ink) {
        Some(c) => c,
        None if free => ink.unwrap_or([0, 0, 0]),
        None => [0, 0, 0],
    }
}

/// What to try when pixels are lit where no particle is. The framework hands every scene a fresh
/// target, so a missing clear leaves the background transparent (alpha 0), never old pixels:
/// clearing is named only when the background shows it was not cleared.
fn stray_hint(image: &RgbaImage, bg: [u8; 3]) -> String {
    let uncleared = image
        .pixels()
        .any(|p| [p[0], p[1], p[2]] == bg && p[3] == 0);
    let draw_once = "Draw only the particle buffer your compute pass writes (the one \
                     particle_buffer returns), once, with PointList and vs_render writing \
                     vec4f(position, 0.0, 1.0): a second draw (another buffer, or the particles \
                     from before the last step), a shape of your own, or sprites larger than a \
                     pixel light pixels where no particle is.";
    if uncleared {
        format!(
            "Begin the render pass with LoadOp::Clear (the course clears to black). {draw_once}"
        )
    } else {
        draw_once.to_string()
    }
}

/// Grades the render of `particles` (the final state the submission's buffer held).
pub fn grade(check: CheckResult, image: &RgbaImage, particles: &[Particle]) -> CheckResult {
    let (w, h) = image.dimensions();
    // Where a point may show: a particle within a pixel outside the walls (one the bounce did
    // not clamp, or a start state outside) can still light the edge pixel, so it counts there;
    // its absence is never graded (below), and its presence is no stray.
    let (ex, ey) = (2.0 / w as f32, 2.0 / h as f32);
    let places: Vec<(u32, u32)> = particles
        .iter()
        .filter(|p| p.position[0].abs() <= 1.0 + ex && p.position[1].abs() <= 1.0 + ey)
        .filter_map(|p| {
            let clamped = Particle {
                position: [
                    p.position[0].clamp(-1.0, 1.0),
                    p.position[1].clamp(-1.0, 1.0),
                ],
                velocity: p.velocity,
            };
            pixel(&clamped, w, h)
        })
        .collect();
    // A point on the target's edge (a particle clamped to a wall) is drawn or clipped as the
    // rasteriser's tie rules decide: it may light its pixels, but only points at least a pixel
    // inside must show.
    let (mx, my) = (2.0 / w as f32, 2.0 / h as f32);
    let graded: Vec<(u32, u32)> = particles
        .iter()
        .filter(|p| p.position[0].abs() <= 1.0 - mx && p.position[1].abs() <= 1.0 - my)
        .filter_map(|p| pixel(p, w, h))
        .collect();
    // Pixels within one of a particle's: where a point may legitimately be drawn.
    let mut occupied = vec![false; (w * h) as usize];
    for &(x, y) in &places {
        for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                occupied[(ny * w + nx) as usize] = true;
            }
        }
    }
    // Graded particles per pixel: a million of them share 65,536 pixels.
    let mut per_pixel = vec![0usize; (w * h) as usize];
    for &(x, y) in &graded {
        per_pixel[(y * w + x) as usize] += 1;
    }
    let bg = background(image, &occupied, &per_pixel);
    let drawn = |x: u32, y: u32| {
        let p = image.get_pixel(x, y);
        [p[0], p[1], p[2]] != bg
    };
    let near_drawn = |x: u32, y: u32| {
        (x.saturating_sub(1)..=(x + 1).min(w - 1))
            .any(|nx| (y.saturating_sub(1)..=(y + 1).min(h - 1)).any(|ny| drawn(nx, ny)))
    };
    let shown: usize = per_pixel
        .iter()
        .enumerate()
        .filter(|&(i, &n)| n > 0 && near_drawn(i as u32 % w, i as u32 / w))
        .map(|(_, &n)| n)
        .sum();
    let lit: Vec<(u32, u32)> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| drawn(x, y))
        .collect();
    let strays: Vec<&(u32, u32)> = lit
        .iter()
        .filter(|&&(x, y)| !occupied[(y * w + x) as usize])
        .collect();
    let stray = strays.len();
    let shown_share = if graded.is_empty() {
        1.0
    } else {
        shown as f64 / graded.len() as f64
    };
    let clean_share = 1.0 - stray as f64 / lit.len().max(1) as f64;
    let check = check
        .metric("particles_shown", shown_share)
        .metric("drawn_pixels_on_particles", clean_share);
    if lit.is_empty() && !graded.is_empty() {
        return check
            .fail("Nothing was drawn: the target is one colour.")
            .diagnose(Diagnosis::NothingDrawn)
            .hint(
                "Draw with topology PointList, the particle buffer as the vertex buffer \
                 (set_vertex_buffer(0, ...)), and draw(0..count, 0..1).",
            );
    }
    if shown_share < REQUIRED {
        return check
            .fail(format!(
                "Only {:.1}% of the particles show where their positions say they are (needs \
                 {:.0}%).",
                shown_share * 100.0,
                REQUIRED * 100.0
            ))
            .diagnose(Diagnosis::ParticlesNotDrawn)
            .hint(
                "The vertex shader should output vec4f(position, 0.0, 1.0) for each particle; \
                 check the vertex layout (stride 16, Float32x2 at offset 0) and the draw count.",
            );
    }
    if clean_share < REQUIRED {
        // The first stray pixel, in reading order: somewhere to look in the actual image.
        let (sx, sy) = strays.first().map_or((0, 0), |&&p| p);
        return check
            .fail(format!(
                "Something besides the particles' points was drawn: {:.1}% of the drawn pixels \
                 have no particle within a pixel of them (at most {:.0}% may), the first at \
                 x {sx}, y {sy} (from the top left).",
                (1.0 - clean_share) * 100.0,
                (1.0 - REQUIRED) * 100.0
            ))
            .diagnose(Diagnosis::StrayPixels)
            .hint(stray_hint(image, bg));
    }
    check.pass(format!(
        "{:.1}% of the particles show at their positions; {:.1}% of drawn pixels are particles.",
        shown_share * 100.0,
        clean_share * 100.0
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    #[test]
    fn lines_over_most_of_the_free_pixels_are_strays_not_the_background() {
        let particles: Vec<Particle> = (0..50)
            .map(|i| Particle {
                position: [-0.9 + 0.036 * i as f32, 0.0],
                velocity: [0.0, 0.0],
            })
            .collect();
        let (w, h) = (64, 64);
        let green = Rgba([51, 204, 102, 255]);
        // Lit everywhere but a black border: more green than black where no particle is.
        let mut image = RgbaImage::from_pixel(w, h, green);
        for i in 0..w {
            for j in [0, 1, 2, h - 3, h - 2, h - 1] {
                image.put_pixel(i, j, Rgba([0, 0, 0, 255]));
            }
        }
        let check = grade(
            CheckResult::new("scene:bounce", "bounce", 1.0),
            &image,
            &particles,
        );
        assert_eq!(check.diagnosis, Some(Diagnosis::StrayPixels), "{check:?}");
        // Nothing drawn on a grey clear: still one colour, the background.
        let grey = RgbaImage::from_pixel(w, h, Rgba([89, 89, 89, 255]));
        let check = grade(CheckResult::new("scene:b", "b", 1.0), &grey, &particles);
        assert_eq!(check.diagnosis, Some(Diagnosis::NothingDrawn));
    }

    #[test]
    fn stray_pixels_on_a_cleared_target_do_not_blame_the_clear() {
        let particles: Vec<Particle> = (0..200)
            .map(|i| Particle {
                position: [-0.9 + 0.009 * i as f32, 0.0],
                velocity: [0.0, 0.0],
            })
            .collect();
        let (w, h) = (256, 256);
        let mut image = RgbaImage::from_pixel(w, h, Rgba([0, 0, 0, 255]));
        for p in &particles {
            let (x, y) = pixel(p, w, h).unwrap();
            image.put_pixel(x, y, Rgba([255, 255, 255, 255]));
        }
        // A second, stray shape: a block far from every particle.
        for y in 10..30 {
            for x in 10..30 {
                image.put_pixel(x, y, Rgba([255, 255, 255, 255]));
            }
        }
        let check = grade(
            CheckResult::new("scene:bounce", "bounce", 1.0),
            &image,
            &particles,
        );
        assert_eq!(check.diagnosis, Some(Diagnosis::StrayPixels));
        assert!(
            !check.hints.iter().any(|h| h.contains("Clear")),
            "{:?}",
            check.hints
        );
        // Not cleared: the background is transparent black.
        for p in image.pixels_mut() {
            if p.0 == [0, 0, 0, 255] {
                p.0 = [0, 0, 0, 0];
            }
        }
        let check = grade(
            CheckResult::new("scene:bounce", "bounce", 1.0),
            &image,
            &particles,
        );
        assert!(
            check.hints[0].contains("LoadOp::Clear"),
            "{:?}",
            check.hints
        );
    }
}
