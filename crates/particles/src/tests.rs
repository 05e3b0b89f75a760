//! The policy against deliberately wrong steps (it must fail them and name the cause) and
//! against every arithmetic variant on every hard case (it must accept them).

use super::arith::Variant;
use super::causes::Cause;
use super::effects::{EffectName, EffectSet};
use super::initial::{seeded, HardCase};
use super::policy::{
    check_run, check_run_prepared, compare, prepare_references, Comparison, Mode, Policy, Reference,
};
use super::stability::{spread, SURVEY_DT, SURVEY_EFFECTS};
use super::stepper::Simulation;
use kata_protocol::{Effects, Particle};

/// Mistakes students make, written out independently of the effect types (so the tests do
/// not grade the reference with itself).
#[derive(Debug, Clone, Copy, PartialEq)]
enum WrongStep {
    /// `p.position + p.velocity` scaled by zero: the uniform never written.
    IgnoreDt,
    /// Two dispatches per step.
    DoubleDt,
    /// `p.position + p.velocity`: dt missing.
    DtAsOne,
    /// Negated, never clamped.
    NoClamp,
    /// No bounce at all.
    NoBounce,
    /// The x wall negates velocity.y and the y wall velocity.x.
    SwappedAxes,
    /// Clamped, never negated.
    NotNegated,
    /// `p.velocity = -p.velocity` at any wall.
    NegatesBoth,
    /// No `arrayLength` guard under Restrict bounds checks: the idle invocations of the last
    /// workgroup clamp to the last particle, and one of them steps it again.
    NoGuardRestrict,
    /// `count / 64` workgroups: the last `count % 64` particles never move.
    DispatchRoundsDown,
    /// The scene lists gravity; the shader does not apply it.
    NoGravity,
    /// `normalize(d)` with no guard: NaN on the attractor.
    UnguardedAttractor,
}

fn correct_velocity(p: &mut Particle, set: EffectSet, e: &Effects, dt: f32, guard: bool) {
    if set.contains(EffectName::Gravity) {
        p.velocity[1] -= e.gravity * dt;
    }
    if set.contains(EffectName::Drag) {
        let t = e.drag * dt;
        p.velocity = [
            p.velocity[0] - p.velocity[0] * t,
            p.velocity[1] - p.velocity[1] * t,
        ];
    }
    if set.contains(EffectName::Attractor) {
        let d = [
            e.attractor[0] - p.position[0],
            e.attractor[1] - p.position[1],
        ];
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if !guard || (e.attractor_strength != 0.0 && r > 0.0) {
            let k = e.attractor_strength * dt;
            for (v, d) in p.velocity.iter_mut().zip(d) {
                *v += d / r * k;
            }
        }
    }
}

fn wrong_step(w: WrongStep, ps: &mut [Particle], set: EffectSet, e: &Effects, dt: f32) {
    let n = ps.len();
    let stepped = if w == WrongStep::DispatchRoundsDown {
        n / 64 * 64
    } else {
        n
    };
    let one = |p: &mut Particle| {
        let dt = match w {
            WrongStep::IgnoreDt => 0.0,
            WrongStep::DoubleDt => 2.0 * dt,
            _ => dt,
        };
        let mut vset = set;
        if w == WrongStep::NoGravity {
            vset = set.without(EffectName::Gravity);
        }
        correct_velocity(p, vset, e, dt, w != WrongStep::UnguardedAttractor);
        let step = if w == WrongStep::DtAsOne { 1.0 } else { dt };
        for k in 0..2 {
            p.position[k] += p.velocity[k] * step;
        }
        if w == WrongStep::NoBounce {
            return;
        }
        let hit = [0, 1].map(|k| p.position[k] < -1.0 || p.position[k] > 1.0);
        for (k, &hit) in hit.iter().enumerate() {
            if !hit {
                continue;
            }
            match w {
                WrongStep::SwappedAxes => p.velocity[1 - k] = -p.velocity[1 - k],
                WrongStep::NotNegated => {}
                WrongStep::NegatesBoth => p.velocity = [-p.velocity[0], -p.velocity[1]],
                _ => p.velocity[k] = -p.velocity[k],
            }
            if w != WrongStep::NoClamp {
                p.position[k] = p.position[k].clamp(-1.0, 1.0);
            }
        }
    };
    for p in &mut ps[..stepped] {
        one(p);
    }
    if w == WrongStep::NoGuardRestrict && !n.is_multiple_of(64) {
        one(&mut ps[n - 1]);
    }
}

/// 10,000 particles after 200 correct steps (walls reached, velocities mixed).
fn mid_run(set: EffectSet, e: &Effects) -> Vec<Particle> {
    let mut ps = seeded(10_000, 11);
    Simulation::new(set, e).run(&mut ps, SURVEY_DT, 200);
    ps
}

fn judge(w: WrongStep, set: EffectSet, k: u32, start: Vec<Particle>) -> Comparison {
    let e = SURVEY_EFFECTS;
    let mut actual = start.clone();
    for _ in 0..k {
        wrong_step(w, &mut actual, set, &e, SURVEY_DT);
    }
    let policy = Policy::lockstep(k);
    let simulation = Simulation::new(set, &e);
    let reference = Reference::compute(&simulation, &start, SURVEY_DT, 200, k, &policy);
    compare(&reference, &actual, &policy)
}

#[test]
fn the_wrong_step_helper_is_right_when_nothing_is_wrong() {
    // Its correct path is the reference, bit for bit: so what the cases below change is
    // only the mistake.
    let e = SURVEY_EFFECTS;
    for set in [EffectSet::COURSE, EffectSet::ALL] {
        let start = mid_run(set, &e);
        let mut a = start.clone();
        let mut b = start.clone();
        // A mistake that changes nothing on 10,000 particles mid-run: none of them is on
        // the attractor, so the guard never matters.
        wrong_step(WrongStep::UnguardedAttractor, &mut a, set, &e, SURVEY_DT);
        Simulation::new(set, &e).step(&mut b, SURVEY_DT);
        assert_eq!(a, b, "{set}");
    }
}

/// A mistake, the scene's effects, the lockstep interval, and the cause it must be given.
type WrongCase = (WrongStep, EffectSet, u32, fn(&Cause) -> bool);

#[test]
fn each_wrong_step_fails_with_its_cause() {
    let ib = EffectSet::COURSE;
    let cases: [WrongCase; 11] = [
        (WrongStep::IgnoreDt, ib, 10, |c| {
            matches!(c, Cause::NotMoved { .. })
        }),
        (
            WrongStep::DoubleDt,
            ib,
            10,
            |c| matches!(c, Cause::DtScaled { factor, .. } if (factor - 2.0).abs() < 0.05),
        ),
        (
            WrongStep::DtAsOne,
            ib,
            1,
            |c| matches!(c, Cause::DtScaled { factor, .. } if (factor - 60.0).abs() < 1.0),
        ),
        (WrongStep::NoClamp, ib, 10, |c| {
            matches!(
                c,
                Cause::LeavesBox {
                    velocity_negated: true,
                    ..
                }
            )
        }),
        (WrongStep::NoBounce, ib, 10, |c| {
            matches!(
                c,
                Cause::LeavesBox {
                    velocity_negated: false,
                    ..
                }
            )
        }),
        (WrongStep::SwappedAxes, ib, 10, |c| {
            matches!(c, Cause::SwappedAxes { .. })
        }),
        (WrongStep::NotNegated, ib, 10, |c| {
            matches!(c, Cause::NotNegated { .. })
        }),
        (WrongStep::NegatesBoth, ib, 10, |c| {
            matches!(c, Cause::NegatesBoth { .. })
        }),
        (WrongStep::NoGuardRestrict, ib, 1, |c| {
            matches!(c, Cause::LastParticleOnly { index: 9_999 })
        }),
        (WrongStep::DispatchRoundsDown, ib, 1, |c| {
            matches!(
                c,
                Cause::TailUntouched {
                    from: 9_984,
                    count: 16
                }
            )
        }),
        (
            WrongStep::NoGravity,
            ib.with(EffectName::Gravity),
            10,
            |c| {
                matches!(
                    c,
                    Cause::EffectMissing {
                        effect: EffectName::Gravity
                    }
                )
            },
        ),
    ];
    for (wrong, set, k, expected) in cases {
        let c = judge(wrong, set, k, mid_run(set, &SURVEY_EFFECTS));
        assert!(!c.passed, "{wrong:?} passed");
        assert!(
            c.causes.iter().any(expected),
            "{wrong:?}: causes {:?}",
            c.causes
        );
        let bad = c.first_bad.expect("a first bad particle");
        assert!(bad.error > bad.tolerance || !bad.error.is_finite());
        // Every cause reads as a sentence.
        for cause in &c.causes {
            assert!(cause.to_string().len() > 20);
        }
    }
}

#[test]
fn a_nan_is_reported_as_such_with_its_first_index() {
    let set = EffectSet::COURSE.with(EffectName::Attractor);
    let mut start = mid_run(set, &SURVEY_EFFECTS);
    start[1234] = Particle {
        position: SURVEY_EFFECTS.attractor,
        velocity: [0.1, 0.0],
    };
    let c = judge(WrongStep::UnguardedAttractor, set, 1, start);
    assert!(!c.passed);
    let nan = c.nan.expect("a NaN");
    assert_eq!((nan.count, nan.first), (1, 1234));
    assert_eq!(c.first_bad.map(|b| b.index), Some(1234));
    assert!(c.causes.contains(&Cause::NonFinite {
        first: 1234,
        nan: true
    }));
}

#[test]
fn a_wrong_count_is_reported() {
    let start = mid_run(EffectSet::COURSE, &SURVEY_EFFECTS);
    let policy = Policy::lockstep(1);
    let sim = Simulation::new(EffectSet::COURSE, &SURVEY_EFFECTS);
    let reference = Reference::compute(&sim, &start, SURVEY_DT, 0, 1, &policy);
    let c = compare(&reference, &start[..9_000], &policy);
    assert!(!c.passed);
    assert_eq!(
        c.causes,
        [Cause::WrongCount {
            expected: 10_000,
            actual: 9_000
        }]
    );
}

#[test]
fn a_correct_run_passes_in_both_modes_and_reports_the_gpus_arithmetic() {
    let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
    let initial = seeded(10_000, 5);
    let mode = Mode::Lockstep { every: 25 };
    let mut fused = initial.clone();
    let mut states = Vec::new();
    let mut done = 0;
    for at in mode.checkpoints(100) {
        sim.run_variant(Variant::Fused, &mut fused, SURVEY_DT, at - done);
        done = at;
        states.push((at, fused.clone()));
    }
    let read: Vec<(u32, &[Particle])> = states.iter().map(|(s, p)| (*s, p.as_slice())).collect();
    let lock = check_run(&sim, SURVEY_DT, &initial, &read, &Policy::lockstep(25));
    assert!(lock.passed);
    assert_eq!(lock.comparisons.len(), 4);
    // The GPU state is bit-identical to the fused variant: the report says which arithmetic
    // the adapter used. Each particle counts under the first variant it matches exactly, so
    // the ones fusing changed nothing count as unfused; the fused variant was computed (on
    // demand) only for the others, and matches every one of them.
    let exact = &lock.comparisons[3].exact;
    assert_eq!(exact[0].0, Variant::Unfused);
    assert_eq!(exact[1].0, Variant::Fused);
    assert_eq!(exact[0].1 + exact[1].1, 10_000);
    assert!(exact[0].1 < 10_000 && exact[1].1 > 0);
    assert!(exact[2..].iter().all(|(_, n)| *n == 0));
    let end = check_run(&sim, SURVEY_DT, &initial, &read, &Policy::end_of_run());
    assert!(end.passed && end.comparisons.len() == 1);
    assert_eq!(Mode::EndOfRun.checkpoints(100), [100]);
    assert_eq!(mode.checkpoints(60), [25, 50, 60]);
}

#[test]
fn a_bounce_decided_a_step_apart_is_accepted_in_lockstep() {
    // A particle landing one ulp past the wall in the reference, exactly on it on a GPU
    // whose rounding differs: the GPU does not bounce this step, bounces the next one and is
    // |v| dt behind from then on.
    let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
    let dt = 0.25f32;
    let start = vec![Particle {
        position: [1.0 - 0.125 + f32::EPSILON, 0.0],
        velocity: [0.5, 0.0],
    }];
    let policy = Policy {
        variants: &[Variant::Unfused],
        ..Policy::lockstep(3)
    };
    let reference = Reference::compute(&sim, &start, dt, 0, 3, &policy);
    assert_eq!(reference.traces[0].near_wall[0], 1);
    // The GPU: step 1 lands exactly on 1.0 (no bounce), step 2 bounces, step 3 moves in.
    let gpu = vec![Particle {
        position: [1.0 - 0.125, 0.0],
        velocity: [-0.5, 0.0],
    }];
    let c = compare(&reference, &gpu, &policy);
    assert!(c.passed, "{c:?}");
    assert_eq!(c.wall_ambiguous, 1);
}

#[test]
fn every_variant_is_accepted_on_every_hard_case() {
    // Tolerances alone (unfused as the only reference): each variant, each hard case, the
    // course's effects, all five, and gravity alone; lockstep every 10 steps and at the end.
    let ib = EffectSet::COURSE;
    for case in HardCase::ALL {
        if matches!(case, HardCase::Large | HardCase::TenThousand) {
            continue; // below, with their own step counts
        }
        for set in [ib, ib.with(EffectName::Gravity), EffectSet::ALL] {
            let s = spread(case, set, &SURVEY_EFFECTS, SURVEY_DT, 300, (10, 300));
            assert!(s.finite, "{s:?}");
            assert!(s.lockstep_accepts && s.end_of_run_accepts, "{s:?}");
        }
    }
}

#[test]
fn ten_thousand_particles_stay_stable() {
    // The course's scene, 10,000 particles: 500 steps with the course's effects and 100
    // with all five in the debug-built test (about 8 s on 2 cores); the ignored test below
    // and the bench's survey run 10,000 steps.
    for (set, steps) in [(EffectSet::COURSE, 500), (EffectSet::ALL, 100)] {
        let s = spread(
            HardCase::TenThousand,
            set,
            &SURVEY_EFFECTS,
            SURVEY_DT,
            steps,
            (10, 100),
        );
        assert!(
            s.finite && s.lockstep_accepts && s.end_of_run_accepts,
            "{s:?}"
        );
        assert_eq!(s.end_of_run_outliers, 0, "{s:?}");
    }
}

/// 10,000 particles for 10,000 steps, four variants and f64: about a minute in a debug
/// build, 3 s in release. Run with `cargo test -p harness --release -- --ignored`; the
/// bench's survey (`particles::stability::survey`) covers it too.
#[test]
#[ignore = "a minute in debug builds; run with --release -- --ignored"]
fn ten_thousand_particles_stay_stable_for_ten_thousand_steps() {
    for set in [EffectSet::COURSE, EffectSet::ALL] {
        let s = spread(
            HardCase::TenThousand,
            set,
            &SURVEY_EFFECTS,
            SURVEY_DT,
            10_000,
            (10, 1_000),
        );
        eprintln!("{s:?}");
        assert!(
            s.finite && s.lockstep_accepts && s.end_of_run_accepts,
            "{s:?}"
        );
        // Measured: at most 2 particles beyond the trajectory tolerance; 1% (100) allowed.
        assert!(s.end_of_run_outliers <= 10, "{s:?}");
    }
}

#[test]
fn a_million_particles_stay_stable_for_a_few_steps() {
    // 1,000,003 particles, 3 steps of the course's effects in debug, one lockstep interval
    // (the bench's survey runs 100 steps of both effect sets in release).
    let s = spread(
        HardCase::Large,
        EffectSet::COURSE,
        &SURVEY_EFFECTS,
        SURVEY_DT,
        3,
        (3, 3),
    );
    assert!(
        s.finite && s.lockstep_accepts && s.end_of_run_accepts,
        "{s:?}"
    );
    assert_eq!(s.particles, 1_000_003);
}

#[test]
fn end_of_run_invariants_catch_what_the_allowance_would_hide() {
    // One particle whose speed changed breaks the bit-exact |v| invariant even though one
    // particle is within the 1% a long run may leave the trajectory tolerance.
    let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
    let initial = seeded(1_000, 3);
    let mut gpu = initial.clone();
    sim.run(&mut gpu, SURVEY_DT, 500);
    gpu[17].velocity[0] *= 1.0 + f32::EPSILON;
    gpu[18].position[1] = 1.0 + f32::EPSILON;
    let v = check_run(
        &sim,
        SURVEY_DT,
        &initial,
        &[(500, &gpu)],
        &Policy::end_of_run(),
    );
    let c = &v.comparisons[0];
    assert!(!v.passed);
    assert_eq!(c.violations.len(), 2, "{:?}", c.violations);
    assert_eq!(c.violations[0].first, 18);
    assert_eq!(c.violations[1].first, 17);
}

#[test]
fn chaotic_sets_are_checked_by_statistics_at_the_end_of_long_runs() {
    let set = EffectSet::COURSE.with(EffectName::Attractor);
    let sim = Simulation::new(set, &SURVEY_EFFECTS);
    let initial = seeded(2_000, 9);
    let mut fused = initial.clone();
    sim.run_variant(Variant::Fused, &mut fused, SURVEY_DT, 1_000);
    let policy = Policy {
        variants: &[Variant::Unfused],
        ..Policy::end_of_run()
    };
    let ok = check_run(&sim, SURVEY_DT, &initial, &[(1_000, &fused)], &policy);
    assert!(ok.passed, "{:?}", ok.comparisons[0]);
    assert!(!ok.comparisons[0].per_particle);
    // An attractor that repels instead ends elsewhere on average.
    let repelling = Effects {
        attractor_strength: -SURVEY_EFFECTS.attractor_strength,
        ..SURVEY_EFFECTS
    };
    let mut wrong = initial.clone();
    Simulation::new(set, &repelling).run(&mut wrong, SURVEY_DT, 1_000);
    let bad = check_run(&sim, SURVEY_DT, &initial, &[(1_000, &wrong)], &policy);
    assert!(!bad.passed);
    assert!(!bad.comparisons[0].statistics.is_empty());
}

#[test]
fn prepared_references_give_the_verdict_of_computed_ones_whatever_the_gpu_did() {
    // The grader computes the references for a GPU that matches unfused while the submission
    // runs; a GPU that fuses, or is wrong after some step, starts later intervals elsewhere,
    // and those are computed from its own state as before. Either way the verdict is equal.
    let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
    let initial = seeded(2_000, 11);
    let lockstep = Policy::lockstep(25);
    let end = Policy::end_of_run();
    for (variant, broken_after) in [
        (Variant::Unfused, None),
        (Variant::Fused, None),
        (Variant::Unfused, Some(50)),
    ] {
        let mut gpu = initial.clone();
        let mut states = Vec::new();
        let mut done = 0;
        for at in [1, 25, 50, 75, 100] {
            sim.run_variant(variant, &mut gpu, SURVEY_DT, at - done);
            done = at;
            if broken_after.is_some_and(|b| at >= b) {
                gpu[7].position[0] = 5.0;
            }
            states.push((at, gpu.clone()));
        }
        let read: Vec<(u32, &[Particle])> =
            states.iter().map(|(s, p)| (*s, p.as_slice())).collect();
        let steps: Vec<u32> = read.iter().map(|(s, _)| *s).collect();
        for policy in [lockstep, end] {
            let prepared = prepare_references(&sim, SURVEY_DT, &initial, &steps, &policy);
            let with = check_run_prepared(&sim, SURVEY_DT, &initial, &read, &policy, prepared);
            let without = check_run(&sim, SURVEY_DT, &initial, &read, &policy);
            assert_eq!(with, without, "{variant:?} broken after {broken_after:?}");
            assert_eq!(with.passed, broken_after.is_none());
        }
    }
}
