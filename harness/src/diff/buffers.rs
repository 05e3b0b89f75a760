//! Where two buffers differ, in words: a scene's named byte outputs (Exercise 4's
//! `checkerboard`) and particle checkpoints (Exercise 5's `stepN`), the submission's against
//! the solution's. The report prints these summaries; the grader's own verdict on the buffer
//! is shown beside them.

use headless::Particle;

/// One buffer compared.
#[derive(Debug, Clone, PartialEq)]
pub struct BufferSummary {
    /// The output's name (`checkerboard`, `step10`).
    pub name: String,
    /// One line: equal, or how much differs.
    pub headline: String,
    /// The first few differences, one per line.
    pub details: Vec<String>,
}

/// How many differences are listed.
const SHOWN: usize = 6;

/// Compares two byte outputs. A length that is a square number of RGBA8 pixels is described as
/// a square image (the checkerboard's shape), so offsets become pixel coordinates.
pub fn bytes(name: &str, submission: Option<&[u8]>, solution: Option<&[u8]>) -> BufferSummary {
    let (sub, sol) = match (submission, solution) {
        (Some(a), Some(b)) => (a, b),
        (a, b) => return missing(name, a.is_some(), b.is_some()),
    };
    let side = square_side(sol.len());
    let at = |offset: usize| match side {
        Some(side) => {
            let pixel = offset / 4;
            format!(
                "byte {offset} (pixel x {}, y {}, channel {})",
                pixel % side,
                pixel / side,
                ["R", "G", "B", "A"][offset % 4]
            )
        }
        None => format!("byte {offset}"),
    };
    let common = sub.len().min(sol.len());
    let differing: Vec<usize> = (0..common).filter(|&i| sub[i] != sol[i]).collect();
    let mut details: Vec<String> = differing
        .iter()
        .take(SHOWN)
        .map(|&i| format!("{}: submission {}, solution {}", at(i), sub[i], sol[i]))
        .collect();
    if sub.len() != sol.len() {
        details.insert(
            0,
            format!(
                "the submission has {} bytes, the solution {}{}",
                sub.len(),
                sol.len(),
                side.map(|s| format!(" ({s}x{s} RGBA8)"))
                    .unwrap_or_default()
            ),
        );
    }
    let headline = if differing.is_empty() && sub.len() == sol.len() {
        format!("equal ({} bytes)", sol.len())
    } else {
        let pixels = side.map(|_| {
            let mut p: Vec<usize> = differing.iter().map(|i| i / 4).collect();
            p.dedup();
            format!(", {} of {} pixels", p.len(), common / 4)
        });
        format!(
            "{} of {} compared bytes differ{}",
            differing.len(),
            common,
            pixels.unwrap_or_default()
        )
    };
    BufferSummary {
        name: name.to_string(),
        headline,
        details,
    }
}

/// Compares two particle buffers (16-byte [`Particle`]s) at the same checkpoint.
pub fn particles(name: &str, submission: Option<&[u8]>, solution: Option<&[u8]>) -> BufferSummary {
    let (sub, sol) = match (submission, solution) {
        (Some(a), Some(b)) => (a, b),
        (a, b) => return missing(name, a.is_some(), b.is_some()),
    };
    let size = std::mem::size_of::<Particle>();
    if !sub.len().is_multiple_of(size) || !sol.len().is_multiple_of(size) {
        return bytes(name, Some(sub), Some(sol));
    }
    let sub: Vec<Particle> = bytemuck::pod_collect_to_vec(sub);
    let sol: Vec<Particle> = bytemuck::pod_collect_to_vec(sol);
    let mut differing = 0usize;
    let (mut max_position, mut max_velocity) = (0.0f32, 0.0f32);
    let mut not_finite = 0usize;
    let mut details = Vec::new();
    if sub.len() != sol.len() {
        details.push(format!(
            "the submission has {} particles, the solution {}",
            sub.len(),
            sol.len()
        ));
    }
    for (i, (a, b)) in sub.iter().zip(&sol).enumerate() {
        if bytemuck::bytes_of(a) == bytemuck::bytes_of(b) {
            continue;
        }
        differing += 1;
        let finite = a.position.iter().chain(&a.velocity).all(|v| v.is_finite());
        if !finite {
            not_finite += 1;
        }
        let dp = (0..2)
            .map(|k| (a.position[k] - b.position[k]).abs())
            .fold(0.0, f32::max);
        let dv = (0..2)
            .map(|k| (a.velocity[k] - b.velocity[k]).abs())
            .fold(0.0, f32::max);
        if finite {
            max_position = max_position.max(dp);
            max_velocity = max_velocity.max(dv);
        }
        if details.len() < SHOWN {
            details.push(format!(
                "particle {i}: submission position ({}, {}) velocity ({}, {}); solution position \
                 ({}, {}) velocity ({}, {})",
                a.position[0],
                a.position[1],
                a.velocity[0],
                a.velocity[1],
                b.position[0],
                b.position[1],
                b.velocity[0],
                b.velocity[1]
            ));
        }
    }
    let common = sub.len().min(sol.len());
    let headline = if differing == 0 && sub.len() == sol.len() {
        format!("bit-identical ({} particles)", sol.len())
    } else {
        let mut line = format!(
            "{differing} of {common} particles differ; largest difference {max_position:e} in \
             position, {max_velocity:e} in velocity"
        );
        if not_finite > 0 {
            line.push_str(&format!(
                "; {not_finite} are NaN or infinite in the submission"
            ));
        }
        line
    };
    BufferSummary {
        name: name.to_string(),
        headline,
        details,
    }
}

fn missing(name: &str, submission: bool, solution: bool) -> BufferSummary {
    let who = match (submission, solution) {
        (false, false) => "neither the submission nor the solution produced it",
        (false, true) => "the submission did not produce it",
        _ => "the solution did not produce it",
    };
    BufferSummary {
        name: name.to_string(),
        headline: who.to_string(),
        details: Vec::new(),
    }
}

/// The side of a square RGBA8 image of `len` bytes, if there is one.
fn square_side(len: usize) -> Option<usize> {
    if len == 0 || !len.is_multiple_of(4) {
        return None;
    }
    let pixels = len / 4;
    let side = (pixels as f64).sqrt().round() as usize;
    (side * side == pixels).then_some(side)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_outputs_name_the_pixel_that_differs() {
        let sol = vec![0u8; 4 * 4 * 4];
        let mut sub = sol.clone();
        sub[4 * 5 + 2] = 255; // pixel 5 = (1, 1), blue
        let s = bytes("checkerboard", Some(&sub), Some(&sol));
        assert_eq!(s.headline, "1 of 64 compared bytes differ, 1 of 16 pixels");
        assert_eq!(
            s.details,
            ["byte 22 (pixel x 1, y 1, channel B): submission 255, solution 0"]
        );
        assert_eq!(
            bytes("c", Some(&sol), Some(&sol)).headline,
            "equal (64 bytes)"
        );
        let short = bytes("c", Some(&sol[..8]), Some(&sol));
        assert!(short.details[0].contains("8 bytes, the solution 64 (4x4 RGBA8)"));
        assert_eq!(
            bytes("c", None, Some(&sol)).headline,
            "the submission did not produce it"
        );
    }

    #[test]
    fn particle_buffers_give_counts_and_largest_differences() {
        let p = |x: f32| Particle {
            position: [x, 0.5],
            velocity: [0.1, -0.2],
        };
        let sol = [p(0.0), p(0.25), p(0.5)];
        let mut sub = sol;
        sub[1].position[0] = 0.375;
        sub[2].velocity[1] = f32::NAN;
        let s = particles(
            "step10",
            Some(bytemuck::cast_slice(&sub)),
            Some(bytemuck::cast_slice(&sol)),
        );
        assert!(
            s.headline
                .starts_with("2 of 3 particles differ; largest difference 1.25e-1 in position"),
            "{}",
            s.headline
        );
        assert!(s.headline.contains("1 are NaN"), "{}", s.headline);
        assert!(s.details[0].starts_with("particle 1: submission position (0.375, 0.5)"));
        let same = particles(
            "s",
            Some(bytemuck::cast_slice(&sol)),
            Some(bytemuck::cast_slice(&sol)),
        );
        assert_eq!(same.headline, "bit-identical (3 particles)");
    }
}
