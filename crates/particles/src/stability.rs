//! Numerical stability: how far the arithmetic variants (and f64) drift apart on each hard
//! case, whether everything stays finite, and whether the policy's tolerances alone (with no
//! variant to hide behind) accept every variant's output.

use super::arith::Variant;
use super::effects::{EffectSet, Particle64};
use super::initial::HardCase;
use super::policy::{compare, Mode, Policy, Reference};
use super::stepper::Simulation;
use kata_protocol::{Effects, Particle};
use serde::Serialize;

/// The effect parameters the stability survey and the bench use for the bonus effects.
pub const SURVEY_EFFECTS: Effects = Effects {
    gravity: 9.8,
    drag: 0.3,
    attractor: [0.1, 0.2],
    attractor_strength: 2.0,
    _pad: [0.0; 3],
};

/// The course's dt.
pub const SURVEY_DT: f32 = 1.0 / 60.0;

/// How far the variants drifted apart on one hard case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spread {
    /// The case.
    pub case: HardCase,
    /// Its effects (`integrate+bounce`).
    pub effects: String,
    /// Particles.
    pub particles: usize,
    /// Steps run.
    pub steps: u32,
    /// Whether every variant's every component stayed finite.
    pub finite: bool,
    /// Largest |variant - unfused| on a position component, over the f32 variants.
    pub max_position: f32,
    /// The same on a velocity component.
    pub max_velocity: f32,
    /// The variant that drifted furthest.
    pub worst: Variant,
    /// Particles on which some variant differs from unfused at all.
    pub differing: usize,
    /// Largest |unfused f32 - f64| on a position component: what f32 itself costs.
    pub max_f32_vs_f64: f64,
    /// Whether an end-of-run comparison against unfused alone (tolerances only) accepted
    /// every variant.
    pub end_of_run_accepts: bool,
    /// Particles out of the end-of-run tolerance, worst variant (allowed: 1%).
    pub end_of_run_outliers: usize,
    /// Whether lockstep comparisons every `lockstep_every` steps against unfused alone
    /// accepted every variant's own run.
    pub lockstep_accepts: bool,
    /// k of that lockstep check.
    pub lockstep_every: u32,
}

/// Runs `case` for `steps` steps in every variant and in f64, and checks the policy against
/// each variant with unfused as the only reference: lockstep every `lockstep_every` steps
/// over the first `lockstep_steps` steps, and at the end of the run.
pub fn spread(
    case: HardCase,
    set: EffectSet,
    effects: &Effects,
    dt: f32,
    steps: u32,
    (lockstep_every, lockstep_steps): (u32, u32),
) -> Spread {
    let simulation = Simulation::new(set, effects);
    let initial = case.particles(dt, effects, 1);
    let strict = |p: Policy| Policy {
        variants: &[Variant::Unfused],
        ..p
    };
    let lockstep = strict(Policy::lockstep(lockstep_every));
    // Each variant on its own thread (2 cores: about twice as fast), lockstep-checked as it
    // goes so that no checkpoint is kept.
    let runs: Vec<(Variant, Vec<Particle>, bool)> = std::thread::scope(|scope| {
        let handles: Vec<_> = Variant::ALL
            .into_iter()
            .map(|v| {
                let initial = &initial;
                scope.spawn(move || {
                    let mut state = initial.clone();
                    let mut accepted = true;
                    let mut done = 0;
                    let mode = Mode::Lockstep {
                        every: lockstep_every,
                    };
                    for at in mode.checkpoints(lockstep_steps.min(steps)) {
                        let from = state.clone();
                        simulation.run_variant(v, &mut state, dt, at - done);
                        let reference =
                            Reference::compute(&simulation, &from, dt, done, at - done, &lockstep);
                        accepted &= compare(&reference, &state, &lockstep).passed;
                        done = at;
                    }
                    simulation.run_variant(v, &mut state, dt, steps - done);
                    (v, state, accepted)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("variant thread"))
            .collect()
    });
    let mut wide: Vec<Particle64> = initial.iter().map(|&p| p.into()).collect();
    simulation.run_f64(&mut wide, dt, steps);

    let unfused = &runs[0].1;
    let end = strict(Policy::end_of_run());
    let reference = Reference {
        simulation,
        dt,
        from_step: 0,
        steps,
        start: initial.clone(),
        variants: vec![(Variant::Unfused, unfused.clone())],
        traces: Vec::new(),
    };
    let mut out = Spread {
        case,
        effects: set.to_string(),
        particles: initial.len(),
        steps,
        finite: true,
        max_position: 0.0,
        max_velocity: 0.0,
        worst: Variant::Unfused,
        differing: 0,
        max_f32_vs_f64: 0.0,
        end_of_run_accepts: true,
        end_of_run_outliers: 0,
        lockstep_accepts: true,
        lockstep_every,
    };
    let mut differs = vec![false; initial.len()];
    for (v, last, lockstep_accepted) in &runs {
        for (i, (a, e)) in last.iter().zip(unfused).enumerate() {
            let finite = a.position.iter().chain(&a.velocity).all(|x| x.is_finite());
            out.finite &= finite;
            differs[i] |= a != e;
            for axis in 0..2 {
                let dp = (a.position[axis] - e.position[axis]).abs();
                let dv = (a.velocity[axis] - e.velocity[axis]).abs();
                if dp > out.max_position || dv > out.max_velocity {
                    out.worst = *v;
                }
                out.max_position = out.max_position.max(dp);
                out.max_velocity = out.max_velocity.max(dv);
            }
        }
        let c = compare(&reference, last, &end);
        out.end_of_run_accepts &= c.passed;
        out.end_of_run_outliers = out.end_of_run_outliers.max(c.out_of_tolerance);
        out.lockstep_accepts &= lockstep_accepted;
    }
    out.differing = differs.iter().filter(|&&d| d).count();
    for (p, q) in unfused.iter().zip(&wide) {
        for axis in 0..2 {
            let d = (f64::from(p.position[axis]) - q.position[axis]).abs();
            if d.is_finite() {
                out.max_f32_vs_f64 = out.max_f32_vs_f64.max(d);
            }
        }
    }
    out
}

/// The survey the bench and the closing note report: every hard case with the course's
/// effects and with all five, 10,000 steps (`large_steps` for the 1,000,003-particle case),
/// lockstep every 10 steps over the first 1,000.
pub fn survey(large_steps: u32) -> Vec<Spread> {
    let mut out = Vec::new();
    for case in HardCase::ALL {
        for set in [EffectSet::COURSE, EffectSet::ALL] {
            let steps = if case == HardCase::Large {
                large_steps
            } else {
                10_000
            };
            out.push(spread(
                case,
                set,
                &SURVEY_EFFECTS,
                SURVEY_DT,
                steps,
                (10, 1000),
            ));
        }
    }
    out
}
