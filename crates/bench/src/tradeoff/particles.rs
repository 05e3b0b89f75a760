//! The particle-check knob: lockstep every k steps against one comparison at the end of the
//! run, and an f32 reference (the unfused arithmetic lavapipe uses) against an f64 one. Each
//! setting checks every arithmetic a correct GPU may use (the four f32 variants) on the hard
//! cases, with the reference as the only variant (tolerances alone, as for a GPU whose exact
//! arithmetic no variant models); a rejection is a false alarm.

use crate::particles::effects::Particle64;
use crate::particles::initial::HardCase;
use crate::particles::policy::{compare, Mode, Policy, Reference};
use crate::particles::stability::{SURVEY_DT, SURVEY_EFFECTS};
use crate::particles::{EffectSet, Simulation, Variant};
use headless::Particle;
use std::time::Instant;

/// One row of the particle table.
#[derive(Debug, Clone)]
pub struct ParticleRow {
    /// `lockstep k=10`, `end of run`.
    pub mode: String,
    /// `f32` or `f64`.
    pub reference: &'static str,
    /// Steps run.
    pub steps: u32,
    /// Readbacks the GPU run needs (checkpoints).
    pub readbacks: usize,
    /// CPU milliseconds to check the course's 10,000-particle scene (reference and
    /// comparisons), integrate+bounce.
    pub ms_ten_thousand: f64,
    /// Largest |GPU - reference| on a position, over every case, set and GPU variant.
    pub max_error: f64,
    /// (case, set, variant) runs rejected, of all.
    pub false_alarms: (usize, usize),
    /// Which ones.
    pub alarms: Vec<String>,
}

/// The reference's state after `steps` steps from `start`, in f32 or rounded from f64.
fn reference_state(sim: &Simulation, start: &[Particle], steps: u32, wide: bool) -> Vec<Particle> {
    if wide {
        let mut s: Vec<Particle64> = start.iter().map(|&p| p.into()).collect();
        sim.run_f64(&mut s, SURVEY_DT, steps);
        s.iter()
            .map(|p| Particle {
                position: p.position.map(|v| v as f32),
                velocity: p.velocity.map(|v| v as f32),
            })
            .collect()
    } else {
        let mut s = start.to_vec();
        sim.run_variant(Variant::Unfused, &mut s, SURVEY_DT, steps);
        s
    }
}

/// Checks one GPU variant's run of `steps` steps under `mode`; (passed, largest error).
fn check(
    sim: &Simulation,
    initial: &[Particle],
    gpu: Variant,
    mode: Mode,
    steps: u32,
    wide: bool,
) -> (bool, f64) {
    let policy = Policy {
        variants: &[Variant::Unfused],
        ..match mode {
            Mode::Lockstep { every } => Policy::lockstep(every),
            Mode::EndOfRun => Policy::end_of_run(),
        }
    };
    let (mut state, mut done, mut passed, mut worst) = (initial.to_vec(), 0, true, 0.0f64);
    for at in mode.checkpoints(steps) {
        let from = state.clone();
        sim.run_variant(gpu, &mut state, SURVEY_DT, at - done);
        // The policy's own reference machinery (traces, wall decisions), with the reference
        // state swapped for the f64 one when that is the setting.
        let mut reference = Reference::compute(sim, &from, SURVEY_DT, done, at - done, &policy);
        if wide {
            reference.variants = vec![(
                Variant::Unfused,
                reference_state(sim, &from, at - done, true),
            )];
        }
        passed &= compare(&reference, &state, &policy).passed;
        for (a, e) in state.iter().zip(&reference.variants[0].1) {
            for axis in 0..2 {
                let d = f64::from((a.position[axis] - e.position[axis]).abs());
                if d.is_finite() {
                    worst = worst.max(d);
                }
            }
        }
        done = at;
    }
    (passed, worst)
}

/// The settings measured: lockstep k = 1, 10, 100 over 1,000 steps, end of run after 1,000
/// and after 10,000, each with an f32 and an f64 reference.
pub fn measure(progress: &dyn Fn(&str)) -> Vec<ParticleRow> {
    let settings = [
        (Mode::Lockstep { every: 1 }, 1_000),
        (Mode::Lockstep { every: 10 }, 1_000),
        (Mode::Lockstep { every: 100 }, 1_000),
        (Mode::EndOfRun, 1_000),
        (Mode::EndOfRun, 10_000),
    ];
    let cases: Vec<HardCase> = HardCase::ALL
        .into_iter()
        .filter(|c| *c != HardCase::Large)
        .collect();
    let mut rows = Vec::new();
    for (mode, steps) in settings {
        for wide in [false, true] {
            let name = match mode {
                Mode::Lockstep { every } => format!("lockstep k={every}"),
                Mode::EndOfRun => "end of run".to_string(),
            };
            let reference = if wide { "f64" } else { "f32" };
            progress(&format!(
                "particles: {name}, {steps} steps, {reference} reference"
            ));
            let mut row = ParticleRow {
                mode: name,
                reference,
                steps,
                readbacks: mode.checkpoints(steps).len(),
                ms_ten_thousand: 0.0,
                max_error: 0.0,
                false_alarms: (0, 0),
                alarms: Vec::new(),
            };
            // The check's own cost: reference and comparisons for the course's scene, the
            // GPU's run excluded (it is the GPU's time).
            let sim = Simulation::new(EffectSet::COURSE, &SURVEY_EFFECTS);
            let initial = HardCase::TenThousand.particles(SURVEY_DT, &SURVEY_EFFECTS, 1);
            let mut gpu_states = Vec::new();
            let mut state = initial.clone();
            let mut done = 0;
            for at in mode.checkpoints(steps) {
                let from = state.clone();
                sim.run_variant(Variant::Fused, &mut state, SURVEY_DT, at - done);
                gpu_states.push((from, state.clone(), done, at - done));
                done = at;
            }
            let policy = match mode {
                Mode::Lockstep { every } => Policy::lockstep(every),
                Mode::EndOfRun => Policy::end_of_run(),
            };
            let t = Instant::now();
            for (from, after, from_step, n) in &gpu_states {
                let mut r = Reference::compute(&sim, from, SURVEY_DT, *from_step, *n, &policy);
                if wide {
                    r.variants = vec![(Variant::Unfused, reference_state(&sim, from, *n, true))];
                }
                std::hint::black_box(compare(&r, after, &policy));
            }
            row.ms_ten_thousand = t.elapsed().as_secs_f64() * 1e3;
            for &case in &cases {
                for set in [EffectSet::COURSE, EffectSet::ALL] {
                    let sim = Simulation::new(set, &SURVEY_EFFECTS);
                    let initial = case.particles(SURVEY_DT, &SURVEY_EFFECTS, 1);
                    for gpu in Variant::ALL {
                        let (passed, err) = check(&sim, &initial, gpu, mode, steps, wide);
                        row.max_error = row.max_error.max(err);
                        row.false_alarms.1 += 1;
                        if !passed {
                            row.false_alarms.0 += 1;
                            row.alarms.push(format!("{}/{set}/{gpu:?}", case.name()));
                        }
                    }
                }
            }
            rows.push(row);
        }
    }
    rows
}
