//! The comparison policy: the reference's variants against a GPU's particles, under the
//! rules the module documentation derives ([`super`]).

use super::arith::Variant;
use super::causes::{self, Cause};
use super::effects::{EffectName, EffectSet, WallObserver};
use super::stepper::Simulation;
use kata_protocol::Particle;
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

    fn lockstep_mode(&self) -> bool {
        matches!(self.mode, Mode::Lockstep { .. })
    }

    /// Tolerance for a component of magnitude about `scale` after `steps` steps.
    #[inline(always)]
    fn tolerance(&self, steps: u32, scale: f32) -> f32 {
        self.ulps_per_step * steps as f32 * f32::EPSILON * scale.abs().max(1.0)
    }
}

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
    fn variant_state(&self, v: usize, i: usize) -> Particle {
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
    const ALL: [Component; 4] = [Component::X, Component::Y, Component::Vx, Component::Vy];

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
    /// (in [`Reference::variants`] order) it matches exactly: which arithmetic the GPU used.
    /// A GPU that fuses shows its particles under `Unfused` where fusing changed nothing and
    /// under `Fused` elsewhere; none are counted when particles are not checked one by one.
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

/// Compares a GPU's particles after an interval with the reference.
pub fn compare(reference: &Reference, actual: &[Particle], policy: &Policy) -> Comparison {
    let expected = reference.expected();
    let set = reference.simulation.effects();
    let steps = reference.steps;
    let chaotic = is_chaotic(set);
    let per_particle = policy.lockstep_mode() || !chaotic || steps <= CHAOTIC_TRAJECTORY_STEPS;
    let mut c = Comparison {
        from_step: reference.from_step,
        to_step: reference.from_step + steps,
        expected_count: expected.len(),
        actual_count: actual.len(),
        per_particle,
        out_of_tolerance: 0,
        allowed: 0,
        first_bad: None,
        largest: None,
        nan: None,
        infinite: None,
        violations: Vec::new(),
        statistics: Vec::new(),
        wall_ambiguous: 0,
        exact: reference.variants.iter().map(|(v, _)| (*v, 0)).collect(),
        causes: Vec::new(),
        passed: false,
        out_of_tolerance_indices: Vec::new(),
    };
    if actual.len() != expected.len() {
        c.causes.push(Cause::WrongCount {
            expected: expected.len(),
            actual: actual.len(),
        });
        return c;
    }
    c.allowed = (expected.len() as f64 * policy.allowed_fraction).floor() as usize;
    let a_max = acceleration_bound(reference);
    let mut largest_ratio = -1.0f32;
    for (i, a) in actual.iter().enumerate() {
        if !finite(a) {
            let has_nan = Component::ALL.iter().any(|k| k.of(a).is_nan());
            let slot = if has_nan { &mut c.nan } else { &mut c.infinite };
            let s = slot.get_or_insert(NonFinite { count: 0, first: i });
            s.count += 1;
            c.out_of_tolerance += 1;
            c.out_of_tolerance_indices.push(i);
            c.first_bad.get_or_insert(Mismatch {
                index: i,
                expected: expected[i],
                actual: *a,
                component: Component::ALL
                    .into_iter()
                    .find(|k| !k.of(a).is_finite())
                    .unwrap_or(Component::X),
                error: f32::INFINITY,
                tolerance: 0.0,
            });
            continue;
        }
        if !per_particle {
            continue;
        }
        let (mut worst, mut ratio) = closest(reference, i, a, policy, &mut c.exact);
        if ratio > 1.0 && policy.lockstep_mode() {
            if let Some(t) = reference.traces.get(i).filter(|t| t.near_wall != [0, 0]) {
                let r = with_wall_slack(reference, i, a, policy, t, a_max);
                if r <= 1.0 {
                    c.wall_ambiguous += 1;
                    ratio = r;
                }
            }
        }
        if ratio > 1.0 {
            c.out_of_tolerance += 1;
            c.out_of_tolerance_indices.push(i);
            c.first_bad.get_or_insert(worst);
        }
        if ratio > largest_ratio {
            largest_ratio = ratio;
            worst.index = i;
            c.largest = Some(worst);
        }
    }
    c.violations = invariants(reference, actual);
    if !policy.lockstep_mode() {
        c.statistics = statistics(expected, actual);
    }
    c.passed = c.out_of_tolerance <= c.allowed
        && c.nan.is_none()
        && c.infinite.is_none()
        && c.violations.is_empty()
        && c.statistics.is_empty();
    if !c.passed {
        c.causes = causes::diagnose(reference, actual, &c);
    }
    c
}

/// The variant closest to `a` for particle `i`: its worst component, and the ratio of that
/// component's error to its tolerance. Variants are tried in order and the first bit-exact
/// one ends the search (counted in `exact`), so the on-demand variants are computed only for
/// particles the unfused one does not match exactly.
fn closest(
    reference: &Reference,
    i: usize,
    a: &Particle,
    policy: &Policy,
    exact: &mut [(Variant, usize)],
) -> (Mismatch, f32) {
    let unit = policy.ulps_per_step * reference.steps as f32 * f32::EPSILON;
    let mut best = (f32::INFINITY, 0usize, reference.variants[0].1[i]);
    for (v, slot) in exact.iter_mut().enumerate() {
        let e = reference.variant_state(v, i);
        let (ratio, component) = ratio(&e, a, unit, reference.dt);
        if ratio < best.0 {
            best = (ratio, component, e);
            if ratio == 0.0 {
                slot.1 += 1;
                break;
            }
        }
    }
    let (ratio, component, e) = best;
    let k = Component::ALL[component];
    let scale = tolerance_scale(&e, component, reference.dt);
    let mismatch = Mismatch {
        index: i,
        expected: reference.expected()[i],
        actual: *a,
        component: k,
        error: (k.of(a) - k.of(&e)).abs(),
        tolerance: unit * scale,
    };
    (mismatch, ratio)
}

/// The magnitude a component's tolerance scales with: at least 1 (positions live in
/// [-1, 1], so an ulp of 1 is the unit), the value itself, and for positions the step's
/// displacement |v dt| (whose rounding the position inherits when it is the larger).
#[inline(always)]
fn tolerance_scale(e: &Particle, component: usize, dt: f32) -> f32 {
    let s = match component {
        0 => e.position[0].abs().max((e.velocity[0] * dt).abs()),
        1 => e.position[1].abs().max((e.velocity[1] * dt).abs()),
        2 => e.velocity[0].abs(),
        _ => e.velocity[1].abs(),
    };
    s.max(1.0)
}

/// The largest error-to-tolerance ratio over the components of `a` against `e`, and its
/// component (0..4: x, y, vx, vy). Written without closures or iterators: it runs once per
/// particle and variant, and the tests run it in debug builds.
#[inline(always)]
fn ratio(e: &Particle, a: &Particle, unit: f32, dt: f32) -> (f32, usize) {
    if a.position == e.position && a.velocity == e.velocity {
        return (0.0, 0);
    }
    let errors = [
        (a.position[0] - e.position[0]).abs(),
        (a.position[1] - e.position[1]).abs(),
        (a.velocity[0] - e.velocity[0]).abs(),
        (a.velocity[1] - e.velocity[1]).abs(),
    ];
    let mut worst = (0.0f32, 0usize);
    let mut component = 0;
    while component < 4 {
        let error = errors[component];
        if error != 0.0 {
            let r = error / (unit * tolerance_scale(e, component, dt));
            // NaN errors come from non-finite values, counted before this is called.
            if r > worst.0 {
                worst = (r, component);
            }
        }
        component += 1;
    }
    worst
}

/// The largest |dv/dt| the listed velocity effects can cause.
fn acceleration_bound(reference: &Reference) -> f32 {
    let set = reference.simulation.effects();
    let parts = reference.simulation.parts();
    let mut a = 0.0f32;
    if set.contains(EffectName::Gravity) {
        a += parts.gravity.g.abs();
    }
    if set.contains(EffectName::Attractor) {
        a += parts.attractor.strength.abs();
    }
    if set.contains(EffectName::Drag) {
        let speed = reference
            .start
            .iter()
            .flat_map(|p| p.velocity)
            .fold(0.0f32, |m, v| m.max(v.abs()));
        a += parts.drag.drag.abs() * (speed + a * reference.dt * reference.steps as f32);
    }
    a
}

/// The error ratio of a particle whose bounce decision on some axis was within rounding of a
/// wall: that axis may have bounced a step earlier or later than the reference, which shifts
/// the position by |v| dt, leaves the velocity's sign open, and (with velocity effects) lets
/// the speed differ by 2 a dt.
fn with_wall_slack(
    reference: &Reference,
    i: usize,
    a: &Particle,
    policy: &Policy,
    t: &Trace,
    a_max: f32,
) -> f32 {
    let e = &reference.expected()[i];
    let (dt, k) = (reference.dt, reference.steps as f32);
    let mut ratio = 0.0f32;
    for axis in 0..2 {
        let n = f32::from(t.near_wall[axis]);
        let pos_tol = policy.tolerance(reference.steps, e.velocity[axis] * dt)
            + n * (t.near_wall_speed[axis] * dt * 1.01 + 2.0 * a_max * dt * dt * k);
        let vel_tol = policy.tolerance(reference.steps, e.velocity[axis]) + n * 2.0 * a_max * dt;
        let dp = (a.position[axis] - e.position[axis]).abs();
        let dv = if n > 0.0 {
            (a.velocity[axis].abs() - e.velocity[axis].abs()).abs()
        } else {
            (a.velocity[axis] - e.velocity[axis]).abs()
        };
        ratio = ratio.max(dp / pos_tol).max(dv / vel_tol);
    }
    ratio
}

/// Whether every component is finite.
#[inline(always)]
fn finite(p: &Particle) -> bool {
    p.position[0].is_finite()
        && p.position[1].is_finite()
        && p.velocity[0].is_finite()
        && p.velocity[1].is_finite()
}

/// The invariants an effect set has: they hold bit-exactly whatever a correct GPU's rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Invariant {
    /// With bounce: the clamp yields exactly ±1, so no position ever leaves [-1, 1].
    InBox,
    /// Without velocity effects: bounces only negate, so |vx| and |vy| never change (a
    /// flush-to-zero device may turn a subnormal speed into 0).
    SameSpeed,
    /// With drag and no other velocity effect, 0 <= drag dt <= 1: a correctly rounded product
    /// with a factor <= 1 cannot grow, so |vx| and |vy| never grow.
    NoFasterUnderDrag,
}

impl Invariant {
    fn rule(self) -> &'static str {
        match self {
            Invariant::InBox => "positions stay within [-1, 1] (the bounce clamps them)",
            Invariant::SameSpeed => {
                "|velocity.x| and |velocity.y| never change (bounces only negate them)"
            }
            Invariant::NoFasterUnderDrag => {
                "|velocity.x| and |velocity.y| never grow under drag alone"
            }
        }
    }

    #[inline(always)]
    fn holds(self, s: &Particle, a: &Particle) -> bool {
        match self {
            Invariant::InBox => a.position[0].abs() <= 1.0 && a.position[1].abs() <= 1.0,
            Invariant::SameSpeed => {
                same_speed(s.velocity[0], a.velocity[0]) && same_speed(s.velocity[1], a.velocity[1])
            }
            Invariant::NoFasterUnderDrag => {
                a.velocity[0].abs() <= s.velocity[0].abs()
                    && a.velocity[1].abs() <= s.velocity[1].abs()
            }
        }
    }
}

/// The invariants of the effect set, checked bit-exactly on every finite particle.
fn invariants(reference: &Reference, actual: &[Particle]) -> Vec<Violation> {
    let set = reference.simulation.effects();
    let mut rules = Vec::new();
    if set.contains(EffectName::Bounce) {
        rules.push(Invariant::InBox);
    }
    if !set.changes_speed() {
        rules.push(Invariant::SameSpeed);
    }
    let drag_only = set.contains(EffectName::Drag)
        && !set.contains(EffectName::Gravity)
        && !set.contains(EffectName::Attractor);
    let drag_dt = reference.simulation.parts().drag.drag * reference.dt;
    if drag_only && (0.0..=1.0).contains(&drag_dt) {
        rules.push(Invariant::NoFasterUnderDrag);
    }
    let mut out = Vec::new();
    for rule in rules {
        let (mut count, mut first) = (0, 0);
        for (i, (s, a)) in reference.start.iter().zip(actual).enumerate() {
            if finite(a) && !rule.holds(s, a) {
                if count == 0 {
                    first = i;
                }
                count += 1;
            }
        }
        if count > 0 {
            out.push(Violation {
                rule: rule.rule(),
                count,
                first,
            });
        }
    }
    out
}

/// |a| == |s| exactly, or a flush-to-zero device turned a subnormal `s` into zero.
#[inline(always)]
fn same_speed(s: f32, a: f32) -> bool {
    a.abs() == s.abs() || (s.is_subnormal() && a == 0.0)
}

/// Sums of x, x^2 and x^4 per component (x, y, vx, vy) over the finite particles.
fn moments(ps: &[Particle]) -> [[f64; 3]; 4] {
    let mut m = [[0.0f64; 3]; 4];
    for p in ps {
        if !finite(p) {
            continue;
        }
        let values = [p.position[0], p.position[1], p.velocity[0], p.velocity[1]];
        let mut k = 0;
        while k < 4 {
            let x = f64::from(values[k]);
            let x2 = x * x;
            m[k][0] += x;
            m[k][1] += x2;
            m[k][2] += x2 * x2;
            k += 1;
        }
    }
    m
}

/// Means and mean squares of each component whose difference exceeds
/// [`STATISTIC_SIGMAS`] standard errors (with a floor of 1e-5 for populations that agree).
fn statistics(expected: &[Particle], actual: &[Particle]) -> Vec<Statistic> {
    if expected.is_empty() {
        return Vec::new();
    }
    let n = expected.len() as f64;
    let (e, a) = (moments(expected), moments(actual));
    let mut out = Vec::new();
    for (k, component) in Component::ALL.into_iter().enumerate() {
        let (mean, square, fourth) = (e[k][0] / n, e[k][1] / n, e[k][2] / n);
        // The spread of x, and of x^2, in the reference population.
        let sigmas = [
            (square - mean * mean).max(0.0).sqrt(),
            (fourth - square * square).max(0.0).sqrt(),
        ];
        for (j, what) in ["mean", "mean square"].into_iter().enumerate() {
            let (expected, actual) = (e[k][j] / n, a[k][j] / n);
            let tolerance =
                STATISTIC_SIGMAS * sigmas[j] / n.sqrt() + 1e-5 * expected.abs().max(1.0);
            if (actual - expected).abs() > tolerance {
                out.push(Statistic {
                    name: format!("{what} {}", component.name()),
                    expected,
                    actual,
                    tolerance,
                });
            }
        }
    }
    out
}

/// A whole run's verdict: one comparison per checkpoint (lockstep) or one (end of run).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunVerdict {
    /// The comparisons, in step order.
    pub comparisons: Vec<Comparison>,
    /// Whether all passed.
    pub passed: bool,
}

impl RunVerdict {
    /// The first failing comparison, the one to report.
    pub fn first_failure(&self) -> Option<&Comparison> {
        self.comparisons.iter().find(|c| !c.passed)
    }
}

/// Checks a GPU run: `checkpoints` are the states the runner read back, `(step, particles)` in
/// ascending step order. In lockstep mode each interval starts the reference from the GPU's
/// previous checkpoint (the initial state for the first); at the end of a run, the last
/// checkpoint is compared with the reference run from the initial state.
pub fn check_run(
    simulation: &Simulation,
    dt: f32,
    initial: &[Particle],
    checkpoints: &[(u32, &[Particle])],
    policy: &Policy,
) -> RunVerdict {
    check_run_prepared(simulation, dt, initial, checkpoints, policy, Vec::new())
}

/// The references [`check_run`] would compute for a GPU that matches the unfused variant
/// bit for bit (lavapipe does), computed before the GPU's checkpoints exist: in lockstep mode
/// each interval starts from the previous one's unfused result, at the end of a run one
/// reference runs from the initial state to the last checkpoint. The grader computes them
/// while the submission runs, and [`check_run_prepared`] uses each only where its start is
/// the GPU's state bit for bit, so the verdict is [`check_run`]'s whatever the GPU did.
pub fn prepare_references(
    simulation: &Simulation,
    dt: f32,
    initial: &[Particle],
    checkpoint_steps: &[u32],
    policy: &Policy,
) -> Vec<Reference> {
    match policy.mode {
        Mode::Lockstep { .. } => {
            let mut references: Vec<Reference> = Vec::new();
            let mut from = 0u32;
            for &step in checkpoint_steps {
                let start = references.last().map_or(initial, Reference::expected);
                let steps = step.saturating_sub(from);
                let reference = Reference::compute(simulation, start, dt, from, steps, policy);
                references.push(reference);
                from = step;
            }
            references
        }
        Mode::EndOfRun => checkpoint_steps
            .last()
            .map(|&step| vec![Reference::compute(simulation, initial, dt, 0, step, policy)])
            .unwrap_or_default(),
    }
}

/// [`check_run`], taking an interval's reference from `prepared` (made by
/// [`prepare_references`] with the same simulation and policy) where one has the same `dt`,
/// steps and a start equal bit for bit to the interval's: [`Reference::compute`] is a
/// function of those, so the verdict is the one [`check_run`] gives.
pub fn check_run_prepared(
    simulation: &Simulation,
    dt: f32,
    initial: &[Particle],
    checkpoints: &[(u32, &[Particle])],
    policy: &Policy,
    mut prepared: Vec<Reference>,
) -> RunVerdict {
    let same_simulation = format!("{simulation:?}");
    let mut reference = |start: &[Particle], from: u32, steps: u32| {
        let found = prepared.iter().position(|r| {
            r.from_step == from
                && r.steps == steps
                && r.dt.to_bits() == dt.to_bits()
                && same_bits(&r.start, start)
                && format!("{:?}", r.simulation) == same_simulation
        });
        match found {
            Some(i) => prepared.swap_remove(i),
            None => Reference::compute(simulation, start, dt, from, steps, policy),
        }
    };
    let mut comparisons = Vec::new();
    match policy.mode {
        Mode::Lockstep { .. } => {
            let (mut from, mut start) = (0u32, initial);
            for &(step, state) in checkpoints {
                let steps = step.saturating_sub(from);
                let reference = reference(start, from, steps);
                comparisons.push(compare(&reference, state, policy));
                (from, start) = (step, state);
            }
        }
        Mode::EndOfRun => {
            if let Some(&(step, state)) = checkpoints.last() {
                let reference = reference(initial, 0, step);
                comparisons.push(compare(&reference, state, policy));
            }
        }
    }
    let passed = !comparisons.is_empty() && comparisons.iter().all(|c| c.passed);
    RunVerdict {
        comparisons,
        passed,
    }
}

/// Whether two states hold the same bits (NaNs included, and 0.0 is not -0.0).
fn same_bits(a: &[Particle], b: &[Particle]) -> bool {
    let bits = |p: &Particle| {
        [p.position[0], p.position[1], p.velocity[0], p.velocity[1]].map(f32::to_bits)
    };
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| bits(x) == bits(y))
}

/// Whether an effect set is chaotic (the attractor without drag): end-of-run comparisons of
/// such a set past [`CHAOTIC_TRAJECTORY_STEPS`] check invariants and statistics only, and its
/// lockstep scenes should keep k at 10 or below.
pub fn is_chaotic(set: EffectSet) -> bool {
    set.contains(EffectName::Attractor) && !set.contains(EffectName::Drag)
}
