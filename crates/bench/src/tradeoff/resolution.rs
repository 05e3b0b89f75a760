//! The render-resolution knob: every labelled submission's scenes rendered again at a quarter,
//! half, one and two times their size, graded against the solution rendered at the same size
//! (as hidden variants are), to see what a smaller render saves and which verdicts it flips.

use super::samples::{render, ssim_scenes, Built};
use crate::compare::picture::graded_ssim;
use crate::course::{Course, SceneSpec};
use crate::grade::CheckOptions;
use crate::workspace::Workspace;
use std::time::Instant;

/// The scales measured.
pub const SCALES: [f64; 4] = [0.25, 0.5, 1.0, 2.0];

/// One row of the resolution table.
#[derive(Debug, Clone)]
pub struct ResolutionRow {
    /// Relative to the scenes' own sizes.
    pub scale: f64,
    /// Mean seconds per submission run (the child: set-up and every scene rendered and read
    /// back), over every labelled submission.
    pub render_s: f64,
    /// Mean milliseconds of canonical SSIM per image.
    pub metric_ms: f64,
    /// Labelled images graded as their label says, of all.
    pub right: (usize, usize),
    /// The ones graded otherwise, `ex3/ignores_time/t1 0.97`.
    pub flipped: Vec<String>,
}

/// A scene at `scale` of its size, width and height rounded to multiples of 64 (the runner's
/// row alignment), at least 64.
fn scaled(scene: &SceneSpec, scale: f64) -> SceneSpec {
    let round = |v: u32| (((f64::from(v) * scale / 64.0).round() as u32).max(1)) * 64;
    SceneSpec {
        width: round(scene.width),
        height: round(scene.height),
        ..scene.clone()
    }
}

/// Renders every labelled scene of every built submission at each scale.
pub fn measure(
    workspace: &Workspace,
    course: &Course,
    built: &[Built],
    options: &CheckOptions,
    progress: &dyn Fn(&str),
) -> anyhow::Result<Vec<ResolutionRow>> {
    let mut rows = Vec::new();
    for scale in SCALES {
        progress(&format!("rendering every labelled submission at {scale}x"));
        let mut row = ResolutionRow {
            scale,
            render_s: 0.0,
            metric_ms: 0.0,
            right: (0, 0),
            flipped: Vec::new(),
        };
        let (mut runs, mut images) = (0usize, 0usize);
        for exercise in &course.exercises {
            let scenes: Vec<SceneSpec> = ssim_scenes(exercise)
                .iter()
                .map(|s| scaled(s, scale))
                .collect();
            let Some(solution) = built
                .iter()
                .find(|b| b.exercise == exercise.id && b.source == "solution")
            else {
                continue;
            };
            let (expected, seconds) = render(workspace, course, solution, &scenes, options)?;
            row.render_s += seconds;
            runs += 1;
            for b in built
                .iter()
                .filter(|b| b.exercise == exercise.id && !b.copies_references)
            {
                let wanted: Vec<SceneSpec> = scenes
                    .iter()
                    .filter(|s| b.labels.iter().any(|(n, _)| *n == s.name))
                    .cloned()
                    .collect();
                let (actual, seconds) = if b.source == "solution" {
                    (expected.clone(), 0.0)
                } else {
                    render(workspace, course, b, &wanted, options)?
                };
                row.render_s += seconds;
                runs += usize::from(b.source != "solution");
                for (name, image) in &actual {
                    let Some((_, want)) = expected.iter().find(|(n, _)| n == name) else {
                        continue;
                    };
                    let scene = wanted.iter().find(|s| s.name == *name).expect("scene");
                    let must_pass = b.labels.iter().any(|(n, p)| n == name && *p);
                    let t = Instant::now();
                    let score = graded_ssim(image, want)
                        .map(|s| s.score())
                        .unwrap_or(f64::NAN);
                    row.metric_ms += t.elapsed().as_secs_f64() * 1e3;
                    images += 1;
                    let right = (score >= scene.pass_mark()) == must_pass;
                    row.right.1 += 1;
                    row.right.0 += usize::from(right);
                    if !right {
                        row.flipped
                            .push(format!("{}/{}/{name} {score:.3}", b.exercise, b.source));
                    }
                }
            }
        }
        row.render_s /= runs.max(1) as f64;
        row.metric_ms /= images.max(1) as f64;
        rows.push(row);
    }
    Ok(rows)
}
