//! The comparison policy: the reference's variants against a GPU's particles, under the
//! rules the module documentation derives ([`super`]).

use super::arith::Variant;
use super::cause::Cause;
use super::causes;
use super::effects::{EffectName, EffectSet};
use super::stepper::Simulation;
use kata_protocol::Particle;
use serde::Serialize;

// The tolerances, the reference run and the comparison's types live below this module and the
// causes that read them (`tolerance.rs`, `reference.rs`, `comparison.rs`); re-exported so
// `policy::Policy`, `policy::Reference` and `policy::Comparison` are what they were.
pub use super::comparison::{Comparison, Component, Mismatch, NonFinite, Statistic, Violation};
pub use super::reference::{Reference, Trace};
pub use super::tolerance::{
    Mode, Policy, CHAOTIC_TRAJECTORY_STEPS, END_OF_RUN_ALLOWED_FRACTION, STATISTIC_SIGMAS,
    ULPS_PER_STEP,
};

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
