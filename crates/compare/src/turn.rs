//! How fast a drawn shape turns: exercise 3's speed and units.
//!
//! For an animated exercise the student's images of every scene (of the first scene's size) are
//! compared with their own first scene: the first scene's drawn mask, turned about the target's
//! centre, is matched against each later scene's mask, and the best angle is the turn between
//! the two. Angles are unwrapped in time order (assuming less than half a turn between two
//! neighbouring scenes) and a line through the origin fitted to them gives degrees per second.
//! The same measure on the reference's images gives the speed the course wants, so a submission
//! that turns at 1 degree per second (`radians(time)`, a time in degrees) is told so, and one
//! that turns too fast, too slowly or the wrong way hears by how much.

use super::diagnose::Mask;
use crate::report::Diagnosis;
use image::RgbaImage;

/// A shape turned this little (IoU with the next scene's, over the best angle) is not the same
/// shape: no speed is measured.
const SAME_SHAPE_IOU: f64 = 0.8;

/// The measured speed of a submission's shape and of the reference's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turning {
    /// The submission's, degrees per second, counter-clockwise positive.
    pub actual: f64,
    /// The reference's.
    pub expected: f64,
    /// The submission's angles lie on a steady turn (within [`STEADY_DEGREES`] of the fitted
    /// line). Off it, the speed is an alias: a shape that turns over half a turn between two
    /// scenes is seen turning by the remainder, in either direction.
    pub steady: bool,
}

/// How far (degrees) a measured angle may lie from the fitted steady turn.
const STEADY_DEGREES: f64 = 10.0;

/// The best turn (degrees, counter-clockwise, in (-180, 180]) taking `from` onto `to` about the
/// image centre, and its IoU.
pub fn best_turn(from: &Mask, to: &Mask, width: u32, height: u32) -> (f64, f64) {
    let (cx, cy) = ((width as f64 - 1.0) / 2.0, (height as f64 - 1.0) / 2.0);
    let points: Vec<(f64, f64)> = from
        .bits()
        .iter()
        .enumerate()
        .filter(|(_, b)| **b)
        .map(|(i, _)| {
            let (x, y) = ((i as u32 % width) as f64, (i as u32 / width) as f64);
            // y up, as clip space: counter-clockwise on screen is a positive angle.
            (x - cx, cy - y)
        })
        .collect();
    let to_count = to.count();
    let bits = to.bits();
    // The coarse search uses every 4th drawn pixel (it only has to find the right 2 degrees).
    let sparse: Vec<(f64, f64)> = points.iter().copied().step_by(4).collect();
    let overlap = |points: &[(f64, f64)], degrees: f64| {
        let (s, c) = degrees.to_radians().sin_cos();
        points
            .iter()
            .filter(|(u, v)| {
                let x = (u * c - v * s + cx).round();
                let y = (cy - (u * s + v * c)).round();
                x >= 0.0
                    && y >= 0.0
                    && (x as u32) < width
                    && (y as u32) < height
                    && bits[(y as u32 * width + x as u32) as usize]
            })
            .count()
    };
    let iou = |degrees: f64| {
        let hits = overlap(&points, degrees);
        let union = points.len() + to_count - hits;
        if union == 0 {
            0.0
        } else {
            hits as f64 / union as f64
        }
    };
    let mut coarse = (0.0, 0);
    for step in -89..=90 {
        let a = 2.0 * step as f64;
        let hits = overlap(&sparse, a);
        if hits > coarse.1 {
            coarse = (a, hits);
        }
    }
    let mut best = (coarse.0, iou(coarse.0));
    for tenth in -20..=20 {
        let a = coarse.0 + tenth as f64 / 10.0;
        let score = iou(a);
        if score > best.1 {
            best = (a, score);
        }
    }
    best
}

/// Degrees per second of the shape in `images` (time, image), measured against the first;
/// `None` when fewer than two images, no time passes, or a shape is not the first one turned.
pub fn speed(images: &[(f32, &RgbaImage)], background: [u8; 3]) -> Option<f64> {
    fit(images, background).map(|(speed, _)| speed)
}

/// [`speed`] and the largest distance (degrees) of a measured angle from that steady turn.
fn fit(images: &[(f32, &RgbaImage)], background: [u8; 3]) -> Option<(f64, f64)> {
    let (&(t0, first), rest) = images.split_first()?;
    let (width, height) = first.dimensions();
    let from = Mask::drawn(first, background);
    if from.count() == 0 || rest.is_empty() {
        return None;
    }
    let mut later: Vec<(f64, f64)> = Vec::new();
    for &(t, image) in rest {
        if image.dimensions() != (width, height) {
            return None;
        }
        let (angle, iou) = best_turn(&from, &Mask::drawn(image, background), width, height);
        if iou < SAME_SHAPE_IOU {
            return None;
        }
        later.push(((t - t0) as f64, angle));
    }
    later.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Unwrap: each angle is the nearest to the one before (plus whole turns).
    let (mut previous, mut unwrapped) = (0.0f64, Vec::new());
    for (dt, angle) in later {
        let turns = ((previous - angle) / 360.0).round();
        let a = angle + 360.0 * turns;
        unwrapped.push((dt, a));
        previous = a;
    }
    let (num, den) = unwrapped
        .iter()
        .fold((0.0, 0.0), |(n, d), (dt, a)| (n + dt * a, d + dt * dt));
    if den <= 0.0 {
        return None;
    }
    let speed = num / den;
    let off = unwrapped
        .iter()
        .map(|(dt, a)| (a - speed * dt).abs())
        .fold(0.0, f64::max);
    Some((speed, off))
}

/// The speed of the submission's shape and of the reference's, over the scenes given as
/// (time, actual, expected); `None` when either cannot be measured.
pub fn measure(scenes: &[(f32, &RgbaImage, &RgbaImage)]) -> Option<Turning> {
    let (_, _, first_expected) = scenes.first()?;
    let bg = first_expected.get_pixel(0, 0);
    let background = [bg[0], bg[1], bg[2]];
    let actual: Vec<(f32, &RgbaImage)> = scenes.iter().map(|(t, a, _)| (*t, *a)).collect();
    let expected: Vec<(f32, &RgbaImage)> = scenes.iter().map(|(t, _, e)| (*t, *e)).collect();
    let expected = speed(&expected, background)?;
    let (actual, off) = fit(&actual, background)?;
    Some(Turning {
        actual,
        expected,
        steady: off <= STEADY_DEGREES,
    })
}

/// A speed that is the reference's within this share counts as right (the fit is good to a
/// degree or two per second).
const SAME_SPEED: f64 = 0.1;

/// Slower than this (degrees per second) is standing still.
const FROZEN: f64 = 0.2;

/// The diagnosis a speed gives, if it is not the reference's: (code, why, hint).
pub fn diagnose(turning: &Turning) -> Option<(Diagnosis, String, String)> {
    let Turning {
        actual,
        expected,
        steady,
    } = *turning;
    if expected.abs() < 1.0 {
        return None;
    }
    if !steady {
        return Some((
            Diagnosis::RotationSpeed,
            format!(
                "Your triangle turns, but its angles at the scene times fit no steady turn: it \
                 turns by more than half a turn between two scenes (or not at a constant rate), \
                 so how fast and which way cannot be seen. The course's turns {} per second.",
                describe(expected)
            ),
            "Rotate by exactly `time` radians, and have the Rust write frame.time as it is \
             (seconds, not milliseconds) into the uniform: check for a factor on the time or \
             the angle."
                .to_string(),
        ));
    }
    let ratio = actual / expected;
    if (ratio - 1.0).abs() <= SAME_SPEED {
        return None;
    }
    let said = describe(expected);
    if actual.abs() < FROZEN {
        return Some((
            Diagnosis::IgnoresTime,
            format!(
                "Your triangle does not turn (about {actual:.2} degrees per second; the course's \
                 turns {said} per second): it does not move with time."
            ),
            "Write frame.time into the uniform buffer every frame and rotate by the time in \
             the vertex shader. Where the course writes start_time.elapsed().as_secs_f32(), \
             use frame.time: the grader chooses each scene's time."
                .to_string(),
        ));
    }
    let radians = expected.to_radians();
    let per_second = format!("turns about {} per second", describe(actual));
    if (actual - radians).abs() <= 0.5 * radians.abs() {
        return Some((
            Diagnosis::TurnsInDegrees,
            format!(
                "Your triangle {per_second}; the course's triangle turns 1 radian ({said}) per \
                 second: degrees where radians are wanted?"
            ),
            "WGSL's sin and cos take radians, and frame.time is in seconds: rotate by the time \
             itself, not by radians() of it (and do not convert the time to degrees on the Rust \
             side)."
                .to_string(),
        ));
    }
    if (ratio + 1.0).abs() <= SAME_SPEED {
        return Some((
            Diagnosis::RotatesWrongWay,
            format!(
                "Your triangle {per_second}, clockwise: it turns the wrong way (the course's \
                 turns {said} per second counter-clockwise)."
            ),
            "The course turns counter-clockwise: x' = x * cos(a) - y * sin(a), y' = x * sin(a) \
             + y * cos(a). Check the signs."
                .to_string(),
        ));
    }
    let how = if ratio < 0.0 {
        format!(
            "the wrong way and {:.1} times as fast as the course's triangle",
            -ratio
        )
    } else if ratio > 1.0 {
        format!("{ratio:.1} times as fast as the course's triangle")
    } else {
        format!("{:.1} times as slow as the course's triangle", 1.0 / ratio)
    };
    Some((
        Diagnosis::RotationSpeed,
        format!(
            "Your triangle {per_second}, {how} (1 radian, {said}, per second counter-clockwise)."
        ),
        "Rotate by exactly the time in radians: check for a factor on the angle in the vertex \
         shader and that the Rust writes frame.time (seconds) itself into the uniform."
            .to_string(),
    ))
}

/// "57 degrees", "1 degree", "0.5 degrees".
fn describe(degrees_per_second: f64) -> String {
    let d = degrees_per_second.abs();
    if d < 0.95 {
        format!("{d:.1} degrees")
    } else if d.round() == 1.0 {
        "1 degree".to_string()
    } else {
        format!("{:.0} degrees", d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    const BG: [u8; 3] = [25, 25, 25];

    /// The course's triangle turned `degrees` counter-clockwise, 128x128.
    fn triangle(degrees: f64) -> RgbaImage {
        let (s, c) = degrees.to_radians().sin_cos();
        let corners = [(0.0, 0.5), (-0.5, -0.5), (0.5, -0.5)]
            .map(|(x, y): (f64, f64)| (x * c - y * s, x * s + y * c));
        RgbaImage::from_fn(128, 128, |x, y| {
            let p = ((x as f64 + 0.5) / 64.0 - 1.0, 1.0 - (y as f64 + 0.5) / 64.0);
            let side = |a: (f64, f64), b: (f64, f64)| {
                (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
            };
            let inside = side(corners[0], corners[1]) >= 0.0
                && side(corners[1], corners[2]) >= 0.0
                && side(corners[2], corners[0]) >= 0.0;
            if inside {
                Rgba([200, 80, 80, 255])
            } else {
                Rgba([BG[0], BG[1], BG[2], 255])
            }
        })
    }

    fn speeds(rate: f64) -> f64 {
        let times = [0.0f32, 1.0, 2.5, 4.0];
        let images: Vec<RgbaImage> = times.iter().map(|t| triangle(rate * *t as f64)).collect();
        let pairs: Vec<(f32, &RgbaImage)> = times.iter().copied().zip(images.iter()).collect();
        speed(&pairs, BG).unwrap()
    }

    #[test]
    fn speeds_are_measured_in_degrees_per_second() {
        let course = 1f64.to_degrees();
        assert!((speeds(course) - course).abs() < 1.5, "{}", speeds(course));
        assert!((speeds(1.0) - 1.0).abs() < 0.3, "{}", speeds(1.0));
        assert!((speeds(-course) + course).abs() < 1.5);
        assert!((speeds(2.0 * course) - 2.0 * course).abs() < 3.0);
    }

    /// The largest distance (degrees) of the measured angles from their steady fit.
    fn off_steady(rate: f64) -> f64 {
        let times = [0.0f32, 1.0, 2.5, 4.0];
        let images: Vec<RgbaImage> = times.iter().map(|t| triangle(rate * *t as f64)).collect();
        let pairs: Vec<(f32, &RgbaImage)> = times.iter().copied().zip(images.iter()).collect();
        fit(&pairs, BG).unwrap().1
    }

    #[test]
    fn a_turn_faster_than_the_scenes_can_follow_is_not_steady() {
        // A time written in milliseconds: 1000 radians per second.
        let off = off_steady(1000f64.to_degrees());
        assert!(off > STEADY_DEGREES, "{off}");
        let off = off_steady(1f64.to_degrees());
        assert!(off <= STEADY_DEGREES, "{off}");
    }

    #[test]
    fn each_speed_mistake_is_named() {
        let course = 1f64.to_degrees();
        let code = |actual: f64| {
            diagnose(&Turning {
                steady: true,
                actual,
                expected: course,
            })
            .map(|d| d.0)
        };
        assert_eq!(code(course * 1.02), None);
        assert_eq!(code(1.0), Some(Diagnosis::TurnsInDegrees));
        assert_eq!(code(-course), Some(Diagnosis::RotatesWrongWay));
        assert_eq!(code(2.0 * course), Some(Diagnosis::RotationSpeed));
        assert_eq!(code(0.01), Some(Diagnosis::IgnoresTime));
        let (_, why, _) = diagnose(&Turning {
            steady: true,
            actual: 1.0,
            expected: course,
        })
        .unwrap();
        assert!(
            why.contains("turns about 1 degree per second")
                && why.contains("1 radian (57 degrees)"),
            "{why}"
        );
    }
}
