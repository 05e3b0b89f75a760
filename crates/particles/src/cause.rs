//! A likely cause of a failed comparison ([`Cause`]) and how feedback says it. Below the
//! detectors that find causes (`causes.rs`) and the comparison that lists them
//! (`comparison.rs`), which each name the type.

use super::effects::EffectName;
use serde::Serialize;
use std::fmt;

/// A likely cause of a failure.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "cause", rename_all = "kebab-case")]
pub enum Cause {
    /// The GPU returned another number of particles.
    WrongCount {
        /// The scene's.
        expected: usize,
        /// The GPU's.
        actual: usize,
    },
    /// NaN or infinity in the output.
    NonFinite {
        /// The first particle holding one.
        first: usize,
        /// Whether it is a NaN (else an infinity).
        nan: bool,
    },
    /// The particles did not move at all: `delta_time` is zero in the shader, or the compute
    /// pass never ran.
    NotMoved {
        /// Particles that should have moved and are bit-identical to their start.
        count: usize,
    },
    /// Particles away from the walls moved `factor` times as far as they should (2: dt
    /// applied twice).
    DtScaled {
        /// Median of actual / expected displacement.
        factor: f32,
        /// 1 / dt, to recognise "as if delta_time were 1".
        inverse_dt: f32,
    },
    /// Every particle from `from` on is untouched while those before it match: the dispatch
    /// covers only `from` invocations.
    TailUntouched {
        /// The first untouched index.
        from: usize,
        /// Particles untouched.
        count: usize,
    },
    /// Only the last particle is wrong: invocations past the end were not stopped by an
    /// `arrayLength` guard and, with bounds checks that clamp indices, wrote it again.
    LastParticleOnly {
        /// Its index.
        index: usize,
    },
    /// Positions outside [-1, 1] on an axis.
    LeavesBox {
        /// 'x' or 'y'.
        axis: char,
        /// Particles outside.
        count: usize,
        /// Whether their velocity was negated as the bounce should (so only the clamp is
        /// missing).
        velocity_negated: bool,
    },
    /// Particles that hit a wall kept their velocity's sign (not negated, or negated twice).
    NotNegated {
        /// Particles showing it.
        count: usize,
    },
    /// Hitting a wall negated the other axis's velocity: x and y swapped in the bounce.
    SwappedAxes {
        /// Particles showing it.
        count: usize,
    },
    /// Hitting one wall negated both velocity components.
    NegatesBoth {
        /// Particles showing it.
        count: usize,
    },
    /// Velocities negated on particles that hit no wall (the bounce test inverted?).
    NegatedWithoutWall {
        /// Particles showing it.
        count: usize,
    },
    /// The output matches the simulation without this listed effect.
    EffectMissing {
        /// The effect.
        effect: EffectName,
    },
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cause::WrongCount { expected, actual } => write!(
                f,
                "the particle buffer holds {actual} particles instead of {expected}"
            ),
            Cause::NonFinite { first, nan } => write!(
                f,
                "particle {first} holds {}: a division by zero or an overflow \
                 (a normalize of a zero vector?)",
                if *nan { "NaN" } else { "an infinity" }
            ),
            Cause::NotMoved { count } => write!(
                f,
                "{count} particles did not move at all: is `delta_time` written to its uniform \
                 buffer (and bound at @binding(1)), and is the compute pass dispatched?"
            ),
            Cause::DtScaled { factor, inverse_dt } => {
                write!(
                    f,
                    "particles away from the walls moved {factor:.3} times as far as expected"
                )?;
                if (factor - 2.0).abs() < 0.05 {
                    write!(
                        f,
                        ": delta_time applied twice (two dispatches per step, or `* 2`?)"
                    )
                } else if (factor / inverse_dt - 1.0).abs() < 0.05 {
                    write!(
                        f,
                        ": as if delta_time were 1 (the velocity added without `* delta_time`?)"
                    )
                } else if (factor + 1.0).abs() < 0.05 {
                    write!(f, ": backwards (`p.position - p.velocity * delta_time`?)")
                } else {
                    write!(f, ": is delta_time in seconds?")
                }
            }
            Cause::TailUntouched { from: 0, count } => write!(
                f,
                "none of the {count} particles moved: with fewer particles than the workgroup \
                 size (64), a dispatch of count / 64 workgroups runs no workgroup at all; round \
                 the workgroup count up, (count + 63) / 64"
            ),
            Cause::TailUntouched { from, count } => write!(
                f,
                "the last {count} particles (from index {from}) never moved while the others \
                 did: the dispatch covers only {from} invocations; round the workgroup count \
                 up, (count + 63) / 64"
            ),
            Cause::LastParticleOnly { index } => write!(
                f,
                "only the last particle ({index}) is wrong: invocations past the end of the \
                 array ran, and wgpu's bounds checks clamp their index to the last element \
                 (BoundsCheckPolicy::Restrict, on adapters without robustBufferAccess2), so \
                 they updated it again; return early when `i >= arrayLength(&particles)`"
            ),
            Cause::LeavesBox {
                axis,
                count,
                velocity_negated,
            } => {
                if *velocity_negated {
                    write!(
                        f,
                        "{count} particles are outside [-1, 1] on {axis} although their \
                         velocity was negated: clamp position.{axis} to [-1, 1] in the bounce"
                    )
                } else {
                    write!(
                        f,
                        "{count} particles left the box on {axis}: the bounce on {axis} is \
                         missing (or tests the other axis)"
                    )
                }
            }
            Cause::NotNegated { count } => write!(
                f,
                "{count} particles that hit a wall kept moving outwards: the velocity is not \
                 negated at the wall (or negated twice)"
            ),
            Cause::SwappedAxes { count } => write!(
                f,
                "{count} particles that hit a wall had the other velocity component negated: \
                 x and y are swapped in the bounce"
            ),
            Cause::NegatesBoth { count } => write!(
                f,
                "{count} particles that hit one wall had both velocity components negated: \
                 negate only the component of the wall's axis"
            ),
            Cause::NegatedWithoutWall { count } => write!(
                f,
                "{count} particles that hit no wall had a velocity component negated: is the \
                 bounce test inverted?"
            ),
            Cause::EffectMissing { effect } => write!(
                f,
                "the output matches the simulation without `{effect}`: the scene lists it, \
                 the shader does not apply it (or reads its parameter from the wrong place: the \
                 effects' parameters are the uniform at @group(0) @binding(2), written from \
                 `new`'s `effects`)"
            ),
        }
    }
}
