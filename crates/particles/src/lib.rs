//! Exercise 5's CPU reference simulation and the policy that compares a GPU's particles with
//! it.
//!
//! # The reference
//! A scene lists its effects by name (`integrate`, `bounce`, `gravity`, `drag`, `attractor`;
//! [`EffectSet::parse`] refuses anything else with a clear message). [`Simulation`] composes
//! exactly those, one type per effect ([`effects`]), in a fixed order: velocity effects
//! (gravity, drag, attractor), then integrate, then bounce. Each effect's doc comment holds the
//! WGSL the solution must compute, operation for operation. The composition is monomorphic
//! ([`stepper`]): an unlisted effect is absent from the compiled loop, and a test build
//! counts evaluations to prove it (`an_unlisted_effect_is_never_evaluated`).
//!
//! Every effect is generic over its arithmetic ([`arith`]): [`arith::Unfused`] (plain f32,
//! bit-identical to lavapipe, which lowers every fma to mul+add), [`arith::Fused`] (`a * b +
//! c` in one rounding wherever the WGSL has that shape, bit-identical to an NVIDIA H100 on
//! `p + v * dt`), [`arith::FlushSubnormals`] over either (the H100 flushes subnormals), and
//! f64 for the trade-off report ([`stability`]).
//!
//! # The comparison policy ([`policy`])
//! Facts it rests on (DESIGN.md, "Facts measured here", and [`stability`]'s measurements):
//! 1. A correct GPU may fuse multiply-adds and flush subnormals: it then differs from the
//!    unfused reference in 3-47% of particles by about 1e-7 per step. An exact comparison
//!    would fail correct solutions on the H100.
//! 2. The bounce clamps to exactly ±1, so the drift between two roundings is erased at every
//!    bounce both take: measured, unfused and fused stay within 0.5 ulp (of 1) per step in
//!    positions, 1 ulp in velocities, over intervals of 1 to 100 steps.
//! 3. A bounce decided one step apart (a coordinate that lands within rounding of a wall)
//!    shifts the particle by |v| dt for the rest of the run. Rare (none in 2e7 lockstep
//!    particle-steps measured), but over a long run it defeats any per-particle tolerance
//!    that is not |v| dt wide: 0 to 2 particles in 10,000 after 10,000 steps.
//! 4. The attractor without drag is chaotic: two roundings of the same run part in 1 of
//!    10,000 particles after 100 steps, 16% after 1,000, half after 10,000. With drag, every
//!    set converges and stays within 3e-7.
//!
//! Rules, and why:
//! - **Any of the variants, within a tolerance.** A particle passes if some variant
//!   ([`Policy::variants`], all four by default) is within [`policy::ULPS_PER_STEP`] = 4
//!   ulps of `max(1, |value|)` per step on every component (positions also scale with |v dt|,
//!   whose rounding they inherit). The variants make the check exact wherever the GPU does
//!   what one of them does (the report counts bit-exact matches per variant: which
//!   arithmetic the adapter used); the tolerance alone (tested with unfused as the only
//!   variant) absorbs what a GPU may do beyond them: fuse a different subset, or compute
//!   WGSL's `sqrt`, `length` and `/` a few ulps off (WGSL allows 2.5 ulps for division). 4
//!   per step is 8 times the measured drift.
//! - **Lockstep** ([`Mode::Lockstep`] every k steps) compares at every checkpoint, each
//!   interval started from the GPU's own state at the previous one, so errors cannot
//!   accumulate: tolerance 4 ulps × k, nothing allowed out of it. The one exception is fact
//!   3: the reference's traced run ([`policy::Trace`]) marks each bounce decision whose
//!   coordinate was within the interval's tolerance of a wall; such an axis may be |v| dt off
//!   in position (plus 2 a dt² k with velocity effects of acceleration bound a) and of
//!   either sign in velocity, its speed within 2 a dt. Scenes with the attractor and no drag
//!   should keep k <= 10 (fact 4).
//! - **End of run** ([`Mode::EndOfRun`]) compares once, after all steps from the initial
//!   state. Per-particle tolerances cannot hold (facts 3 and 4), so the verdict rests on:
//!   (a) *invariants*, bit-exact whatever the rounding: finite values; with bounce, every
//!   position within [-1, 1]; without velocity effects, |vx| and |vy| unchanged (a subnormal
//!   may become 0 on a flush-to-zero device); under drag alone, |v| never grows; (b) the
//!   same per-particle tolerance (4 ulps × steps), which up to
//!   [`policy::END_OF_RUN_ALLOWED_FRACTION`] = 1% of the particles may miss (100 times the
//!   measured rate); (c) population statistics (mean and mean square of each component)
//!   within [`policy::STATISTIC_SIGMAS`] = 8 standard errors. For a chaotic set (attractor
//!   without drag) past [`policy::CHAOTIC_TRAJECTORY_STEPS`] = 100 steps, (b) is skipped: (a)
//!   and (c) remain. So a one-particle mistake (the missing guard below) is the lockstep
//!   scenes' to catch.
//!
//! A NaN or an infinity is never in tolerance: it is counted, and the first index reported.
//!
//! # Likely causes ([`causes`])
//! When a comparison fails, the pattern of (start, expected, actual) names the likely
//! mistake, each proven by a test that builds the wrong output with a deliberately wrong CPU
//! step (`tests.rs`, `WrongStep`): dt ignored (particles bit-identical to their start), dt
//! applied twice or dt missing (the median displacement ratio of particles that bounced
//! nowhere: 2, or 1/dt), no clamp or no bounce (positions outside [-1, 1], velocity negated
//! or not), velocity not negated, x and y swapped, both components negated, velocities
//! negated without a wall (sign patterns on particles that bounced once), a listed effect
//! not applied (the reference without it matches), too few workgroups (a tail of untouched
//! particles), a wrong particle count, NaN.
//!
//! The missing `arrayLength` guard: wgpu 24 compiles storage-buffer indexing with
//! `BoundsCheckPolicy::Restrict` (out-of-range indices clamp to the last element) unless the
//! adapter has `robustBufferAccess2`, in which case out-of-bounds reads return 0 and writes
//! are dropped. Lavapipe (Mesa 22.3.6) has robustBufferAccess2, so there the 48 idle
//! invocations of 10,000 particles change nothing and the mistake is invisible in the
//! output: the WGSL check must find it in the source. On an adapter without it, they alias
//! the last particle and may step it again: the detector reports "only the last particle is
//! wrong".

pub mod arith;
pub mod cause;
pub mod causes;
pub mod comparison;
pub mod effects;
pub mod initial;
pub mod policy;
pub mod reference;
pub mod stability;
pub mod stepper;
pub mod tolerance;

pub use arith::Variant;
pub use causes::Cause;
pub use effects::{EffectError, EffectName, EffectSet};
pub use initial::HardCase;
pub use policy::{
    check_run, check_run_prepared, compare, prepare_references, Comparison, Mode, Policy,
    Reference, RunVerdict,
};
pub use stepper::Simulation;

#[cfg(test)]
mod tests;
