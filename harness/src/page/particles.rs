//! Exercise 5's pictures: where the CPU reference has the particles, and which of the student's
//! particles the particle check found out of tolerance, marked. The marks come from the
//! grader's own comparison ([`crate::particles::policy::check_run`] on the same checkpoints,
//! the same policy), so the page marks exactly the particles the report counts.

use crate::course::{SceneSpec, SimulationMode};
use crate::particles::policy::{check_run, Policy, Reference};
use crate::particles::stepper::Simulation;
use crate::particles::Variant;
use headless::Particle;
use image::{Rgba, RgbaImage};
use std::collections::BTreeMap;

/// Marks drawn at most: past this many the picture says so instead of drowning in rings.
const MARKED: usize = 2000;

/// Exercise 5's extra pictures for one scene.
pub struct ParticleView {
    /// The CPU reference's particles at the checkpoint shown, as white points on black.
    pub expected: RgbaImage,
    /// The student's particles there (grey), the ones out of tolerance ringed in red, the
    /// reference's place of each as a green point.
    pub marked: RgbaImage,
    /// The checkpoint shown (the first that fails, else the last).
    pub step: u32,
    /// Particles out of tolerance there.
    pub disagree: usize,
    /// Particles compared.
    pub count: usize,
}

/// The pixel a particle's point covers, as the points check maps it (clip space to pixels, y
/// up); `None` outside the target.
fn pixel(p: &Particle, width: u32, height: u32) -> Option<(u32, u32)> {
    let (x, y) = (f64::from(p.position[0]), f64::from(p.position[1]));
    if !(-1.0..=1.0).contains(&x) || !(-1.0..=1.0).contains(&y) {
        return None;
    }
    let px = ((x + 1.0) * 0.5 * f64::from(width))
        .floor()
        .min(f64::from(width) - 1.0);
    let py = ((1.0 - y) * 0.5 * f64::from(height))
        .floor()
        .min(f64::from(height) - 1.0);
    Some((px as u32, py as u32))
}

fn put(image: &mut RgbaImage, x: i64, y: i64, colour: [u8; 4]) {
    if x >= 0 && y >= 0 && (x as u32) < image.width() && (y as u32) < image.height() {
        image.put_pixel(x as u32, y as u32, Rgba(colour));
    }
}

/// A square ring of radius 3 around a pixel.
fn ring(image: &mut RgbaImage, (x, y): (u32, u32), colour: [u8; 4]) {
    let (x, y) = (i64::from(x), i64::from(y));
    for d in -3..=3 {
        for (dx, dy) in [(d, -3), (d, 3), (-3, d), (3, d)] {
            put(image, x + dx, y + dy, colour);
        }
    }
}

/// The pictures of a particle scene from its checkpoints (`stepN` outputs), or why there are
/// none. When the report's particle check `passed`, nothing is out of tolerance and only the
/// last interval's reference is computed (the unfused variant: what lavapipe gives); otherwise
/// the grader's comparison runs again to find the first failing checkpoint and its particles.
pub fn view(
    scene: &SceneSpec,
    outputs: &BTreeMap<String, Vec<u8>>,
    passed: bool,
) -> Result<ParticleView, String> {
    let sim = scene
        .simulation
        .as_ref()
        .ok_or_else(|| "not a particle scene".to_string())?;
    let initial = crate::simulation::initial_state(sim).map_err(|e| format!("{e:#}"))?;
    let simulation =
        Simulation::from_names(&sim.effects, &sim.effect_params()).map_err(|e| e.to_string())?;
    let size = std::mem::size_of::<Particle>();
    let mut states: Vec<(u32, Vec<Particle>)> = Vec::new();
    for step in sim.checkpoints() {
        let bytes = outputs
            .get(&format!("step{step}"))
            .ok_or_else(|| format!("the particle buffer after step {step} did not come back"))?;
        if bytes.len() % size != 0 {
            return Err(format!(
                "the particle buffer after step {step} is not whole particles"
            ));
        }
        states.push((step, bytemuck::pod_collect_to_vec(bytes)));
    }
    let state_at = |step: u32| -> &[Particle] {
        if step == 0 {
            return &initial;
        }
        states
            .iter()
            .find(|(s, _)| *s == step)
            .map(|(_, p)| p.as_slice())
            .unwrap_or(&[])
    };
    let last = states.last().map(|(s, _)| *s).unwrap_or(0);
    // The checkpoint shown, the reference there, and the particles out of tolerance.
    let (to, expected, out_of_tolerance, disagree) = if passed {
        let from = match sim.mode {
            SimulationMode::EndOfRun => 0,
            SimulationMode::Lockstep => states.iter().rev().nth(1).map(|(s, _)| *s).unwrap_or(0),
        };
        let mut expected = state_at(from).to_vec();
        simulation.run_variant(Variant::Unfused, &mut expected, sim.dt, last - from);
        (last, expected, Vec::new(), 0)
    } else {
        let borrowed: Vec<(u32, &[Particle])> =
            states.iter().map(|(s, p)| (*s, p.as_slice())).collect();
        let policy = crate::simulation::policy(sim);
        let verdict = check_run(&simulation, sim.dt, &initial, &borrowed, &policy);
        let comparison = verdict
            .first_failure()
            .or(verdict.comparisons.last())
            .ok_or_else(|| "no checkpoint to compare".to_string())?;
        let start = match sim.mode {
            SimulationMode::EndOfRun => &initial[..],
            SimulationMode::Lockstep => state_at(comparison.from_step),
        };
        let only_unfused = Policy {
            variants: &[Variant::Unfused],
            ..Policy::end_of_run()
        };
        let reference = Reference::compute(
            &simulation,
            start,
            sim.dt,
            comparison.from_step,
            comparison.to_step - comparison.from_step,
            &only_unfused,
        );
        (
            comparison.to_step,
            reference.expected().to_vec(),
            comparison.out_of_tolerance_indices.clone(),
            comparison.out_of_tolerance,
        )
    };
    let actual = state_at(to);
    let count = expected.len();
    let (w, h) = (scene.width, scene.height);
    let black = Rgba([0, 0, 0, 255]);
    let mut expected_image = RgbaImage::from_pixel(w, h, black);
    for p in &expected {
        if let Some((x, y)) = pixel(p, w, h) {
            expected_image.put_pixel(x, y, Rgba([255, 255, 255, 255]));
        }
    }
    let mut marked = RgbaImage::from_pixel(w, h, black);
    for p in actual {
        if let Some((x, y)) = pixel(p, w, h) {
            marked.put_pixel(x, y, Rgba([110, 110, 110, 255]));
        }
    }
    for &i in out_of_tolerance.iter().take(MARKED) {
        if let Some(at) = actual.get(i).and_then(|p| pixel(p, w, h)) {
            ring(&mut marked, at, [255, 40, 60, 255]);
        }
        if let Some((x, y)) = expected.get(i).and_then(|p| pixel(p, w, h)) {
            marked.put_pixel(x, y, Rgba([60, 230, 90, 255]));
        }
    }
    Ok(ParticleView {
        expected: expected_image,
        marked,
        step: to,
        disagree,
        count,
    })
}
