//! Likely causes of a failed comparison, read from the pattern of (start, expected, actual).
//!
//! Each detector looks for the signature one classic mistake leaves, on the particles where
//! that signature is unambiguous (no bounce in the interval for the displacement ratio,
//! exactly one bounce for the sign patterns), and reports only when most of those particles
//! show it. Causes are hints: the verdict comes from the policy alone.

use super::comparison::Comparison;
use super::effects::EffectName;
use super::reference::Reference;
use kata_protocol::Particle;

// The cause itself is a module below this one and the comparison that holds its causes
// (`cause.rs`); re-exported so `causes::Cause` is what it was.
pub use super::cause::Cause;

/// The course's workgroup size: a scene with fewer particles than this gets no workgroup at
/// all from a dispatch that rounds down.
const DISPATCH_GROUP: usize = 64;

/// The likely causes of a failed comparison, most specific first.
pub fn diagnose(reference: &Reference, actual: &[Particle], c: &Comparison) -> Vec<Cause> {
    let mut out = Vec::new();
    let start = &reference.start;
    let expected = reference.expected();
    let n = expected.len();
    if let Some(bad) = c.nan.or(c.infinite) {
        out.push(Cause::NonFinite {
            first: bad.first,
            nan: c.nan.is_some(),
        });
    }
    let moving: Vec<usize> = (0..n).filter(|&i| expected[i] != start[i]).collect();
    let untouched = moving.iter().filter(|&&i| actual[i] == start[i]).count();
    let not_moved = !moving.is_empty() && untouched * 10 >= moving.len() * 9;
    if not_moved {
        // Fewer particles than one workgroup, none moved: `count / 64` dispatches no group at
        // all, which is the likelier mistake (delta_time stays possible).
        if n < DISPATCH_GROUP && untouched == moving.len() {
            out.push(Cause::TailUntouched { from: 0, count: n });
        }
        out.push(Cause::NotMoved { count: untouched });
        return out;
    }
    if let Some(cause) = tail_untouched(start, expected, actual, c) {
        out.push(cause);
        return out;
    }
    if n > 1 && c.out_of_tolerance == 1 && c.first_bad.is_some_and(|b| b.index == n - 1) {
        out.push(Cause::LastParticleOnly { index: n - 1 });
        return out;
    }
    if let Some(cause) = missing_effect(reference, actual) {
        out.push(cause);
        return out;
    }
    let set = reference.simulation.effects();
    if set.contains(EffectName::Bounce) {
        out.extend(leaves_box(expected, actual));
    }
    if let Some(cause) = displacement_ratio(reference, actual) {
        out.push(cause);
    }
    if set.contains(EffectName::Bounce) && !reference.traces.is_empty() {
        out.extend(sign_patterns(reference, actual));
    }
    out
}

/// A run of untouched particles at the end, with the rest mostly right.
fn tail_untouched(
    start: &[Particle],
    expected: &[Particle],
    actual: &[Particle],
    c: &Comparison,
) -> Option<Cause> {
    let n = expected.len();
    let from = (0..n).rev().take_while(|&i| actual[i] == start[i]).last()?;
    let moved_in_tail = (from..n).filter(|&i| expected[i] != start[i]).count();
    let bad_in_tail = moved_in_tail;
    let bad_before = c.out_of_tolerance.saturating_sub(bad_in_tail);
    (from > 0 && moved_in_tail > 0 && bad_before * 100 <= from).then_some(Cause::TailUntouched {
        from,
        count: n - from,
    })
}

fn leaves_box(expected: &[Particle], actual: &[Particle]) -> Vec<Cause> {
    let mut out = Vec::new();
    for (axis, name) in [(0, 'x'), (1, 'y')] {
        let outside: Vec<usize> = (0..actual.len())
            .filter(|&i| actual[i].position[axis].abs() > 1.0)
            .collect();
        if outside.is_empty() {
            continue;
        }
        let negated = outside
            .iter()
            .filter(|&&i| {
                let (a, e) = (actual[i].velocity[axis], expected[i].velocity[axis]);
                a.signum() == e.signum()
            })
            .count();
        out.push(Cause::LeavesBox {
            axis: name,
            count: outside.len(),
            velocity_negated: negated * 2 > outside.len(),
        });
    }
    out
}

/// The median ratio of actual to expected displacement over particles that bounced in
/// neither run, when it is clearly not 1.
fn displacement_ratio(reference: &Reference, actual: &[Particle]) -> Option<Cause> {
    let (start, expected) = (&reference.start, reference.expected());
    let mut ratios = Vec::new();
    for i in 0..expected.len() {
        let bounced = reference.traces.get(i).is_some_and(|t| t.bounces != [0, 0]);
        if bounced || actual[i].position.iter().any(|x| x.abs() >= 1.0) {
            continue;
        }
        for axis in 0..2 {
            let de = expected[i].position[axis] - start[i].position[axis];
            let da = actual[i].position[axis] - start[i].position[axis];
            if de.abs() > 1e-5 && da.is_finite() {
                ratios.push(da / de);
            }
        }
    }
    if ratios.len() < 5 {
        return None;
    }
    ratios.sort_by(f32::total_cmp);
    let median = ratios[ratios.len() / 2];
    let close = ratios
        .iter()
        .filter(|r| (*r - median).abs() <= 0.05 * median.abs().max(0.05))
        .count();
    ((median - 1.0).abs() > 0.05 && close * 10 >= ratios.len() * 8).then_some(Cause::DtScaled {
        factor: median,
        inverse_dt: 1.0 / reference.dt,
    })
}

/// Velocity sign patterns on particles that bounced exactly once on one axis in the
/// reference, and on those that hit no wall.
fn sign_patterns(reference: &Reference, actual: &[Particle]) -> Vec<Cause> {
    let expected = reference.expected();
    let parts = reference.simulation.parts();
    let set = reference.simulation.effects();
    // Velocities smaller than this can change sign through the velocity effects alone.
    let mut accel = 0.0;
    if set.contains(EffectName::Gravity) {
        accel += parts.gravity.g.abs();
    }
    if set.contains(EffectName::Attractor) {
        accel += parts.attractor.strength.abs();
    }
    let settled = 2.0 * accel * reference.dt * reference.steps as f32 + 1e-6;
    let sign = |x: f32| x > 0.0;
    let (mut subset, mut not_negated, mut swapped, mut both) = (0, 0, 0, 0);
    let (mut quiet, mut negated_quiet) = (0, 0);
    for (i, t) in reference.traces.iter().enumerate() {
        let (e, a) = (&expected[i], &actual[i]);
        if a.position.iter().any(|x| x.abs() > 1.0)
            || e.velocity
                .iter()
                .chain(&a.velocity)
                .any(|v| v.abs() <= settled)
        {
            continue;
        }
        let opposite = [0, 1].map(|k| sign(a.velocity[k]) != sign(e.velocity[k]));
        match t.bounces {
            [0, 0] => {
                quiet += 1;
                negated_quiet += usize::from(opposite[0] || opposite[1]);
            }
            [1, 0] | [0, 1] => {
                let b = usize::from(t.bounces[1] == 1);
                subset += 1;
                match (opposite[b], opposite[1 - b]) {
                    (true, false) => not_negated += 1,
                    (true, true) => swapped += 1,
                    (false, true) => both += 1,
                    (false, false) => {}
                }
            }
            _ => {}
        }
    }
    let most = |count: usize, of: usize| count > 0 && count * 2 > of;
    let mut out = Vec::new();
    // The wall's own component kept its sign in both mistakes; what tells them apart is the
    // other component. Swapped axes negate it at the hit, and then at every later step too,
    // because the particle, still moving outwards, is clamped onto the wall and hits it
    // again: after k > 1 steps its sign is opposite in about half of these particles, and
    // in none when the velocity is merely not negated.
    let kept = not_negated + swapped;
    if most(kept, subset) {
        if swapped * 4 >= kept {
            out.push(Cause::SwappedAxes { count: kept });
        } else {
            out.push(Cause::NotNegated { count: kept });
        }
    }
    if most(both, subset) {
        out.push(Cause::NegatesBoth { count: both });
    }
    if most(negated_quiet, quiet) {
        out.push(Cause::NegatedWithoutWall {
            count: negated_quiet,
        });
    }
    out
}

/// A listed velocity effect without which the reference matches the output.
fn missing_effect(reference: &Reference, actual: &[Particle]) -> Option<Cause> {
    let set = reference.simulation.effects();
    let n = actual.len();
    if n == 0 {
        return None;
    }
    [EffectName::Gravity, EffectName::Drag, EffectName::Attractor]
        .into_iter()
        .filter(|&e| set.contains(e))
        .find(|&e| {
            let mut state = reference.start.clone();
            let without = reference.simulation.without(e);
            without.run(&mut state, reference.dt, reference.steps);
            let close = |x: f32, y: f32| (x - y).abs() <= 1e-4 * x.abs().max(1.0);
            let matching = state
                .iter()
                .zip(actual)
                .filter(|(s, a)| {
                    (0..2).all(|k| {
                        close(s.position[k], a.position[k]) && close(s.velocity[k], a.velocity[k])
                    })
                })
                .count();
            matching * 10 >= n * 9
        })
        .map(|effect| Cause::EffectMissing { effect })
}
