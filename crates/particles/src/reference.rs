//! The CPU's reference run of one interval: each arithmetic variant's particles after it, and
//! the unfused run's bounce decisions near a wall ([`Trace`]). Below the causes
//! (`causes.rs`), which read the run, and the comparison (`policy.rs`), which compares a GPU's
//! particles with it; `policy::Reference` is re-exported there under its old path.

use super::arith::Variant;
use super::effects::{EffectName, WallObserver};
use super::stepper::Simulation;
use super::tolerance::Policy;
use kata_protocol::Particle;
use serde::Serialize;

/// A particle's bounce decisions in the reference run of an interval.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Trace {
    /// Bounces per axis.
    pub bounces: [u16; 2],
    /// Decisions per axis whose coordinate was within the interval's tolerance of a wall, so
    /// that a correct GPU's rounding could have decided them the other way.
    pub near_wall: [u16; 2],
    /// The largest |velocity| on that axis at such a decision.
    pub near_wall_speed: [f32; 2],
}

struct Tracer<'a> {
    trace: &'a mut Trace,
    step: u32,
    policy: &'a Policy,
    dt: f32,
}

impl WallObserver<f32> for Tracer<'_> {
    fn wall(&mut self, axis: usize, coordinate: f32, velocity: f32, bounced: bool) {
        if bounced {
            self.trace.bounces[axis] = self.trace.bounces[axis].saturating_add(1);
        }
        let margin = self.policy.tolerance(self.step + 1, velocity * self.dt);
        if (coordinate.abs() - 1.0).abs() <= margin {
            self.trace.near_wall[axis] = self.trace.near_wall[axis].saturating_add(1);
            let speed = &mut self.trace.near_wall_speed[axis];
            *speed = speed.max(velocity.abs());
        }
        if axis == 1 {
            self.step += 1;
        }
    }
}

/// What a correct GPU may produce for one interval: the reference's variants from the
/// interval's start, and the reference's bounce decisions.
///
/// Only the unfused variant (lavapipe's arithmetic) is computed for every particle, in the
/// same pass as the traces. The other variants of the policy are listed in `variants` with an
/// empty state: [`compare`] computes them for a particle only when no computed variant
/// matches it bit for bit, so a GPU that computes like lavapipe costs one run, and one that
/// fuses costs the other variants for the particles where fusing made a difference. The
/// verdict is the same as with every variant computed for every particle.
#[derive(Debug, Clone)]
pub struct Reference {
    /// The simulation.
    pub simulation: Simulation,
    /// Seconds per step.
    pub dt: f32,
    /// The step the interval starts after.
    pub from_step: u32,
    /// Steps in the interval.
    pub steps: u32,
    /// The interval's starting state (the initial state, or the GPU's at the previous
    /// checkpoint).
    pub start: Vec<Particle>,
    /// Each variant's state after the interval; [`Variant::Unfused`] first, always computed.
    /// An empty state (for a non-empty `start`) means "computed per particle on demand".
    pub variants: Vec<(Variant, Vec<Particle>)>,
    /// The unfused run's bounce decisions, per particle (lockstep only; empty otherwise).
    pub traces: Vec<Trace>,
}

/// Particle-steps below which an interval is computed on one thread: spawning costs more
/// than it saves on the small hard cases.
const PARALLEL_PARTICLE_STEPS: u64 = 200_000;

impl Reference {
    /// Runs the unfused variant `steps` steps from `start` (with its traces, in lockstep mode
    /// with bounce), and lists the policy's other variants for on-demand computation.
    pub fn compute(
        simulation: &Simulation,
        start: &[Particle],
        dt: f32,
        from_step: u32,
        steps: u32,
        policy: &Policy,
    ) -> Reference {
        let traced = policy.lockstep_mode() && simulation.effects().contains(EffectName::Bounce);
        let mut unfused = start.to_vec();
        let mut traces = if traced {
            vec![Trace::default(); start.len()]
        } else {
            Vec::new()
        };
        let run = |state: &mut [Particle], traces: &mut [Trace]| {
            if traced {
                for (p, trace) in state.iter_mut().zip(traces) {
                    let mut tracer = Tracer {
                        trace,
                        step: 0,
                        policy,
                        dt,
                    };
                    simulation.run_observed(p, dt, steps, &mut tracer);
                }
            } else {
                simulation.run_variant(Variant::Unfused, state, dt, steps);
            }
        };
        let threads = worker_threads(start.len() as u64 * u64::from(steps));
        if threads > 1 {
            let chunk = start.len().div_ceil(threads);
            let run = &run;
            std::thread::scope(|scope| {
                let mut trace_chunks = traces.chunks_mut(if traced { chunk } else { usize::MAX });
                for state in unfused.chunks_mut(chunk) {
                    let t = trace_chunks.next().unwrap_or_default();
                    scope.spawn(move || run(state, t));
                }
            });
        } else {
            run(&mut unfused, &mut traces);
        }
        let others = policy.variants.iter().copied();
        let variants = std::iter::once((Variant::Unfused, unfused))
            .chain(
                others
                    .filter(|&v| v != Variant::Unfused)
                    .map(|v| (v, Vec::new())),
            )
            .collect();
        Reference {
            simulation: *simulation,
            dt,
            from_step,
            steps,
            start: start.to_vec(),
            variants,
            traces,
        }
    }

    /// The unfused (lavapipe) result.
    pub fn expected(&self) -> &[Particle] {
        &self.variants[0].1
    }

    /// Variant `v`'s state of particle `i`: the computed one, or computed now from the
    /// interval's start.
    pub(crate) fn variant_state(&self, v: usize, i: usize) -> Particle {
        let (variant, state) = &self.variants[v];
        match state.get(i) {
            Some(p) => *p,
            None => {
                let mut p = [self.start[i]];
                self.simulation
                    .run_variant(*variant, &mut p, self.dt, self.steps);
                p[0]
            }
        }
    }
}

/// Threads worth using for `work` particle-steps: the machine's cores (at most 4), or one
/// below [`PARALLEL_PARTICLE_STEPS`].
fn worker_threads(work: u64) -> usize {
    if work < PARALLEL_PARTICLE_STEPS {
        return 1;
    }
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(4)
}
