//! What a checkpoint comparison allows: the mode (lockstep or end of run) and the tolerances,
//! each with the measurement it comes from. The lowest layer of Exercise 5's policy: the
//! reference run (`reference.rs`) traces bounce decisions against these tolerances, and the
//! comparison itself (`policy.rs`) applies them; `policy::Policy` and the constants are
//! re-exported there under their old paths.

use super::arith::Variant;
use serde::Serialize;

/// Ulps (of `max(1, |value|)`) per step that a correct GPU may drift from every CPU variant,
/// on a position or a velocity component. Measured: at most 0.5 (positions) and 1.0
/// (velocities, with the attractor) per step over 20 checkpoints of 10,000 particles, k = 1,
/// 10 and 100, so 4 leaves a margin of 4 to 8 for GPU `sqrt` and `/`, which WGSL lets be up
/// to 2.5 ulps off.
pub const ULPS_PER_STEP: f32 = 4.0;

/// Fraction of particles an end-of-run comparison lets miss the trajectory tolerance (bounces
/// decided a step apart). Measured: at most 1 in 10,000 (0.01%) for 10,000 steps at dt 1/30,
/// 1/60 and 1/240, with and without gravity and drag; 1% is 100 times that.
pub const END_OF_RUN_ALLOWED_FRACTION: f64 = 0.01;

/// Steps up to which an end-of-run comparison of a chaotic effect set (the attractor without
/// drag) still checks particles one by one. Measured: at 100 steps at most 6 in 10,000
/// particles left the tolerance; at 1,000 steps up to 16%; at 10,000 half of them.
pub const CHAOTIC_TRAJECTORY_STEPS: u32 = 100;

/// Standard errors that a population statistic (mean, mean square) may differ by at the end
/// of a run: the check that remains for chaotic sets. Divergent particles are at worst
/// independent samples of one distribution, so the difference of two means has a standard
/// error of at most sqrt(2) sigma / sqrt(n); 8 sigma / sqrt(n) is 5.7 of those.
pub const STATISTIC_SIGMAS: f64 = 8.0;

/// How a scene compares its GPU run with the reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "mode")]
pub enum Mode {
    /// Read back every `every` steps; each interval starts the CPU from the GPU's own state at
    /// the previous checkpoint, so errors cannot accumulate.
    Lockstep {
        /// Steps per interval (k).
        every: u32,
    },
    /// One comparison after all the steps, from the initial state.
    EndOfRun,
}

impl Mode {
    /// The steps after which the runner must read the particles back (the protocol's
    /// `checkpoints`), for a run of `steps` steps.
    pub fn checkpoints(self, steps: u32) -> Vec<u32> {
        match self {
            Mode::Lockstep { every } => {
                let every = every.max(1);
                let mut at: Vec<u32> = (1..=steps / every).map(|i| i * every).collect();
                if !steps.is_multiple_of(every) {
                    at.push(steps);
                }
                at
            }
            Mode::EndOfRun => vec![steps],
        }
    }
}

/// The thresholds of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Policy {
    /// Lockstep or end of run.
    pub mode: Mode,
    /// See [`ULPS_PER_STEP`].
    pub ulps_per_step: f32,
    /// See [`END_OF_RUN_ALLOWED_FRACTION`].
    pub allowed_fraction: f64,
    /// The arithmetic variants a particle may match (within tolerance). All four by default;
    /// the tests pass only [`Variant::Unfused`] to prove the tolerances alone absorb what the
    /// others differ by, as they must for a GPU that fuses some operations and not others.
    pub variants: &'static [Variant],
}

impl Policy {
    /// Lockstep every `every` steps, default thresholds.
    pub fn lockstep(every: u32) -> Policy {
        Policy {
            mode: Mode::Lockstep { every },
            ulps_per_step: ULPS_PER_STEP,
            allowed_fraction: 0.0,
            variants: &Variant::ALL,
        }
    }

    /// End of run, default thresholds.
    pub fn end_of_run() -> Policy {
        Policy {
            mode: Mode::EndOfRun,
            ulps_per_step: ULPS_PER_STEP,
            allowed_fraction: END_OF_RUN_ALLOWED_FRACTION,
            variants: &Variant::ALL,
        }
    }

    pub(crate) fn lockstep_mode(&self) -> bool {
        matches!(self.mode, Mode::Lockstep { .. })
    }

    /// Tolerance for a component of magnitude about `scale` after `steps` steps.
    #[inline(always)]
    pub(crate) fn tolerance(&self, steps: u32, scale: f32) -> f32 {
        self.ulps_per_step * steps as f32 * f32::EPSILON * scale.abs().max(1.0)
    }
}
