//! The outcome of comparing one checkpoint ([`Comparison`]) and its parts: the particles out of
//! tolerance, the non-finite ones, the broken invariants, the population statistics. Below
//! the causes (`causes.rs`), which read a comparison to say why it failed, and the comparison
//! itself (`policy.rs`), which fills it in; re-exported there under the old paths.

use super::arith::Variant;
use super::cause::Cause;
use kata_protocol::Particle;
use serde::Serialize;

/// A component of a particle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Component {
    /// position.x
    X,
    /// position.y
    Y,
    /// velocity.x
    Vx,
    /// velocity.y
    Vy,
}

impl Component {
    pub(crate) const ALL: [Component; 4] =
        [Component::X, Component::Y, Component::Vx, Component::Vy];

    /// Its value in `p`.
    pub fn of(self, p: &Particle) -> f32 {
        match self {
            Component::X => p.position[0],
            Component::Y => p.position[1],
            Component::Vx => p.velocity[0],
            Component::Vy => p.velocity[1],
        }
    }

    /// Its name in WGSL.
    pub fn name(self) -> &'static str {
        match self {
            Component::X => "position.x",
            Component::Y => "position.y",
            Component::Vx => "velocity.x",
            Component::Vy => "velocity.y",
        }
    }
}

/// One particle out of tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mismatch {
    /// Its index.
    pub index: usize,
    /// The reference's (unfused) value.
    pub expected: Particle,
    /// The GPU's.
    pub actual: Particle,
    /// The component furthest out of tolerance.
    pub component: Component,
    /// |actual - expected| on it (against the closest variant).
    pub error: f32,
    /// Its tolerance.
    pub tolerance: f32,
}

/// Particles holding NaN or infinity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct NonFinite {
    /// How many.
    pub count: usize,
    /// The first one's index.
    pub first: usize,
}

/// A broken invariant: something that holds bit-exactly whatever a correct GPU's rounding.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// What should hold.
    pub rule: &'static str,
    /// Particles breaking it.
    pub count: usize,
    /// The first one.
    pub first: usize,
}

/// A population statistic at the end of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Statistic {
    /// `mean position.x`, `mean square velocity.y`, ...
    pub name: String,
    /// The reference's.
    pub expected: f64,
    /// The GPU's.
    pub actual: f64,
    /// Allowed difference.
    pub tolerance: f64,
}

/// The outcome of comparing one checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The step the interval starts after (0 for the initial state).
    pub from_step: u32,
    /// The checkpoint's step.
    pub to_step: u32,
    /// Particles the reference has.
    pub expected_count: usize,
    /// Particles the GPU returned.
    pub actual_count: usize,
    /// Whether particles were checked one by one (not for a chaotic end-of-run).
    pub per_particle: bool,
    /// Particles out of tolerance (NaN and infinity included).
    pub out_of_tolerance: usize,
    /// How many may be.
    pub allowed: usize,
    /// The first one.
    pub first_bad: Option<Mismatch>,
    /// The one furthest out of (or, when none is out, closest to) its tolerance.
    pub largest: Option<Mismatch>,
    /// Particles with a NaN.
    pub nan: Option<NonFinite>,
    /// Particles with an infinity (and no NaN).
    pub infinite: Option<NonFinite>,
    /// Broken invariants.
    pub violations: Vec<Violation>,
    /// Population statistics out of tolerance (end of run only).
    pub statistics: Vec<Statistic>,
    /// Particles accepted only because a bounce decision was within rounding of a wall.
    pub wall_ambiguous: usize,
    /// Particles bit-identical to each variant's result, each counted under the first variant
    /// (in [`crate::reference::Reference::variants`] order) it matches exactly: which
    /// arithmetic the GPU used. A GPU that fuses shows its particles under `Unfused` where
    /// fusing changed nothing and under `Fused` elsewhere; none are counted when particles are
    /// not checked one by one.
    pub exact: Vec<(Variant, usize)>,
    /// Likely causes of a failure, most specific first.
    pub causes: Vec<Cause>,
    /// The verdict.
    pub passed: bool,
    /// Which particles are out of tolerance (non-finite ones included), in index order: what
    /// the student's page marks (the harness's `page`).
    #[serde(skip)]
    pub out_of_tolerance_indices: Vec<usize>,
}
