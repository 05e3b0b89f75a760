//! Hidden variants: scenes derived from a seed that the student has never seen, graded against
//! the solution rendered on the fly. A submission that copies the committed reference images
//! or hard-codes the public frames passes the public scenes and fails these.
//!
//! The seed comes from `--hidden-seed S` or `KATA_HIDDEN_SEED`; the same seed always derives
//! the same scenes, so a class graded in several CI jobs is graded alike.

use crate::course::{ExerciseSpec, SceneSpec};
use crate::engine;
use crate::particles::initial::SplitMix64;
use crate::run::CheckOptions;
use crate::submission::Submission;
use crate::workspace::Workspace;
use anyhow::bail;
use image::RgbaImage;
use std::collections::HashMap;
use std::sync::Mutex;

/// The environment variable CI sets instead of passing `--hidden-seed`.
pub const SEED_ENV: &str = "KATA_HIDDEN_SEED";

/// Draws from the course's one seeded generator ([`SplitMix64`], shared with the particle
/// states): stable across platforms and Rust versions, so a seed always means the same scenes.
trait Draw {
    /// A value in `0..n`.
    fn below(&mut self, n: usize) -> usize;
    /// A value in `lo..hi`, rounded to 0.01 s so that the report shows it exactly.
    fn time_in(&mut self, range: (f32, f32)) -> f32;
}

impl Draw for SplitMix64 {
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    fn time_in(&mut self, (lo, hi): (f32, f32)) -> f32 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        ((lo as f64 + unit * (hi - lo) as f64) * 100.0).round() as f32 / 100.0
    }
}

/// The hidden scenes a seed derives for an exercise: sizes (and times) from its `[hidden]` rules,
/// comparison settings from its first scene.
pub fn scenes(exercise: &ExerciseSpec, seed: u64) -> Vec<SceneSpec> {
    let rules = &exercise.hidden;
    // Mix the exercise id in, so one seed gives each exercise its own variants.
    let mut rng = SplitMix64(
        exercise
            .id
            .bytes()
            .fold(seed, |h, b| h.rotate_left(8) ^ b as u64),
    );
    let template = &exercise.scenes[0];
    let mut sizes = rules.sizes.clone();
    (1..=rules.count)
        .map(|i| {
            // Draw sizes without repeats while there are any left.
            let (width, height) = if sizes.is_empty() {
                rules.sizes[rng.below(rules.sizes.len())]
            } else {
                sizes.remove(rng.below(sizes.len()))
            };
            let time = match (exercise.animated, rules.times) {
                (true, Some(range)) => rng.time_in(range),
                _ => template.time,
            };
            SceneSpec {
                name: format!("hidden-{i}"),
                width,
                height,
                time,
                points: rules.points,
                compare: template.compare,
                tolerance: template.tolerance,
                min_ssim: template.min_ssim,
                outputs: template.outputs.clone(),
                variant: template.variant.clone(),
                chain: template.chain.clone(),
                stage_points: 0.0,
                // The checkerboard does not depend on the target: a hidden scene repeats the
                // public fact, so it is worth nothing more.
                output_points: 0.0,
                chained_only: true,
                bonus: false,
                // A particle scene keeps its physics and gets a new initial state.
                simulation: template.simulation.clone().map(|mut sim| {
                    sim.seed = rng.next_u64();
                    sim
                }),
                hidden: true,
            }
        })
        .collect()
}

/// Expected images already rendered in this process, by exercise, seed and adapter: a batch
/// renders the solution once, not once per submission.
type Rendered = HashMap<(String, u64, String), Vec<RgbaImage>>;
static RENDERED: Mutex<Option<Rendered>> = Mutex::new(None);

/// The expected images of the hidden scenes a seed derives: the solution rendered on them.
pub fn expected(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    seed: u64,
    scenes: &[SceneSpec],
    options: &CheckOptions,
) -> anyhow::Result<Vec<RgbaImage>> {
    // Particle scenes are graded from the submission's own buffer: nothing to render.
    if scenes
        .iter()
        .all(|s| s.compare == crate::course::CompareMode::Points)
    {
        return Ok(vec![RgbaImage::new(1, 1); scenes.len()]);
    }
    let key = (exercise.id.clone(), seed, options.adapter.to_string());
    if let Some(images) = RENDERED
        .lock()
        .expect("cache")
        .get_or_insert_with(HashMap::new)
        .get(&key)
    {
        return Ok(images.clone());
    }
    let images = render_solution(workspace, exercise, scenes, options)?;
    RENDERED
        .lock()
        .expect("cache")
        .get_or_insert_with(HashMap::new)
        .insert(key, images.clone());
    Ok(images)
}

fn render_solution(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    scenes: &[SceneSpec],
    options: &CheckOptions,
) -> anyhow::Result<Vec<RgbaImage>> {
    if !workspace.solutions().join(&exercise.id).is_dir() {
        bail!(
            "hidden variants are graded by the instructor's autograder: this copy of the course \
             has no solutions/{} to render them from (grade without --hidden-seed or \
             KATA_HIDDEN_SEED here)",
            exercise.id
        );
    }
    let solution = Submission::at(workspace, &workspace.solutions().join(&exercise.id));
    // The solution's build is the grader's business, not the student's: no progress lines.
    let quiet = CheckOptions {
        quiet: true,
        ..options.clone()
    };
    let why = |what: &dyn std::fmt::Display| {
        anyhow::anyhow!(
            "hidden variants are rendered by the solution, and solutions/{} failed: {what}",
            exercise.id
        )
    };
    let rendered = engine::render(workspace, exercise, &solution, scenes, &quiet)?
        .map_err(|stopped| why(&stopped))?;
    let outputs = rendered
        .every_scene(scenes)
        .map_err(|failed| why(&failed))?;
    Ok(outputs.into_iter().map(|o| o.image).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::Course;

    #[test]
    fn a_seed_always_derives_the_same_scenes_and_seeds_differ() {
        let course = Course::load().unwrap();
        let ex3 = course.exercise("ex3").unwrap();
        let a = scenes(ex3, 7);
        let b = scenes(ex3, 7);
        let c = scenes(ex3, 8);
        let key = |s: &[SceneSpec]| -> Vec<(u32, u32, u32)> {
            s.iter()
                .map(|s| (s.width, s.height, s.time.to_bits()))
                .collect()
        };
        assert_eq!(key(&a), key(&b));
        assert_ne!(key(&a), key(&c));
        assert_eq!(a.len(), ex3.hidden.count);
        for scene in &a {
            assert!(scene.hidden);
            assert!((0.2..9.0).contains(&scene.time), "{}", scene.time);
            assert!(
                !ex3.scenes
                    .iter()
                    .any(|p| (p.width, p.height) == (scene.width, scene.height)),
                "a hidden scene must not have a public size"
            );
        }
    }
}
