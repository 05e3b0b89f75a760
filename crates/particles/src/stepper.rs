//! The CPU reference: a [`Simulation`] composes exactly the effects a scene lists.
//!
//! Composition is monomorphic: [`advance`] takes one const bool per effect, so each of the 32
//! effect sets (times each arithmetic variant) is its own compiled loop in which an unlisted
//! effect is not a skipped branch but absent code. [`Simulation::new`] picks the instance once
//! per call from the set. (The bench also times [`Simulation::run_dynamic`], a loop over the
//! effect list with a `match` per effect per particle, to show what the monomorphic form saves.)
//!
//! Particles are independent, so a run of N steps advances each particle N steps while it is
//! in registers, then moves to the next: the same results as N passes over the array, bit for
//! bit, without streaming the array through memory N times.

use super::arith::{Arith, FlushSubnormals, Fused, Unfused, Variant};
use super::effects::{Effect, EffectName, EffectSet, Particle64, Parts, State, WallObserver};
use kata_protocol::{Effects, Particle};

/// A scene's effects with their parameters: the reference simulation.
#[derive(Debug, Clone, Copy)]
pub struct Simulation {
    set: EffectSet,
    effects: Effects,
    parts: Parts,
}

/// One particle advanced `steps` steps, with `O` told of each bounce decision.
type AdvanceFn<S, O> = fn(&Parts, &mut S, <S as State>::F, u32, &mut O);

impl Simulation {
    /// The simulation of these effects with these parameters (only the listed effects' fields
    /// of `effects` are read).
    pub fn new(set: EffectSet, effects: &Effects) -> Simulation {
        Simulation {
            set,
            effects: *effects,
            parts: Parts::new(effects),
        }
    }

    /// From a scene's list of effect names.
    pub fn from_names<I, T>(names: I, effects: &Effects) -> Result<Simulation, super::EffectError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<str>,
    {
        Ok(Simulation::new(EffectSet::parse(names)?, effects))
    }

    /// The effects it composes.
    pub fn effects(&self) -> EffectSet {
        self.set
    }

    /// The effects' parameters.
    pub fn parts(&self) -> &Parts {
        &self.parts
    }

    /// The scene's `Effects` uniform.
    pub fn uniform(&self) -> &Effects {
        &self.effects
    }

    /// The same simulation without effect `e` (for diagnoses: "gravity is missing").
    pub fn without(&self, e: EffectName) -> Simulation {
        Simulation::new(self.set.without(e), &self.effects)
    }

    /// Advances every particle `steps` steps of `dt` in plain f32: the reference, bit-identical
    /// to lavapipe.
    pub fn run(&self, particles: &mut [Particle], dt: f32, steps: u32) {
        self.run_variant(Variant::Unfused, particles, dt, steps);
    }

    /// One step.
    pub fn step(&self, particles: &mut [Particle], dt: f32) {
        self.run(particles, dt, 1);
    }

    /// [`Simulation::run`] in another arithmetic variant.
    pub fn run_variant(&self, variant: Variant, particles: &mut [Particle], dt: f32, steps: u32) {
        let advance = match variant {
            Variant::Unfused => pick::<Particle, Unfused, ()>(self.set),
            Variant::Fused => pick::<Particle, Fused, ()>(self.set),
            Variant::FlushSubnormals => pick::<Particle, FlushSubnormals<Unfused>, ()>(self.set),
            Variant::FusedFlushSubnormals => pick::<Particle, FlushSubnormals<Fused>, ()>(self.set),
        };
        for p in particles {
            advance(&self.parts, p, dt, steps, &mut ());
        }
    }

    /// The run in f64 (parameters and dt converted exactly from f32).
    pub fn run_f64(&self, particles: &mut [Particle64], dt: f32, steps: u32) {
        let advance = pick::<Particle64, Unfused, ()>(self.set);
        for p in particles {
            advance(&self.parts, p, f64::from(dt), steps, &mut ());
        }
    }

    /// Advances one particle in plain f32, telling `observer` of each bounce decision.
    pub fn run_observed<O: WallObserver<f32>>(
        &self,
        particle: &mut Particle,
        dt: f32,
        steps: u32,
        observer: &mut O,
    ) {
        pick::<Particle, Unfused, O>(self.set)(&self.parts, particle, dt, steps, observer);
    }

    /// The same run as [`Simulation::run`] through a list of effects matched per particle and
    /// step, for the bench: what the monomorphic composition saves.
    pub fn run_dynamic(&self, particles: &mut [Particle], dt: f32, steps: u32) {
        let list: Vec<EffectName> = self.set.canonical().collect();
        let parts = &self.parts;
        for p in particles {
            for _ in 0..steps {
                for e in &list {
                    match e {
                        EffectName::Gravity => parts.gravity.apply::<_, Unfused>(p, dt),
                        EffectName::Drag => parts.drag.apply::<_, Unfused>(p, dt),
                        EffectName::Attractor => parts.attractor.apply::<_, Unfused>(p, dt),
                        EffectName::Integrate => parts.integrate.apply::<_, Unfused>(p, dt),
                        EffectName::Bounce => parts.bounce.apply::<_, Unfused>(p, dt),
                    }
                }
            }
        }
    }
}

/// One particle, `steps` steps, with exactly the effects whose flag is true, in canonical
/// order. The flags are constants: a false one's effect is not compiled into this instance.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn advance<
    S: State,
    A: Arith<S::F>,
    O: WallObserver<S::F>,
    const GRAVITY: bool,
    const DRAG: bool,
    const ATTRACTOR: bool,
    const INTEGRATE: bool,
    const BOUNCE: bool,
>(
    parts: &Parts,
    p: &mut S,
    dt: S::F,
    steps: u32,
    observer: &mut O,
) {
    let dt = A::load(dt);
    for _ in 0..steps {
        if GRAVITY {
            parts.gravity.apply::<S, A>(p, dt);
        }
        if DRAG {
            parts.drag.apply::<S, A>(p, dt);
        }
        if ATTRACTOR {
            parts.attractor.apply::<S, A>(p, dt);
        }
        if INTEGRATE {
            parts.integrate.apply::<S, A>(p, dt);
        }
        if BOUNCE {
            parts.bounce.apply_observed::<S, A, O>(p, observer);
        }
    }
}

/// Turns a run-time set into one of the 32 compiled [`advance`] instances, one flag at a time.
macro_rules! pick {
    ($set:ident, [$($done:expr),*], []) => {
        advance::<S, A, O, $($done),*> as AdvanceFn<S, O>
    };
    ($set:ident, [$($done:expr),*], [$head:ident $(, $rest:ident)*]) => {
        if $set.contains(EffectName::$head) {
            pick!($set, [$($done,)* true], [$($rest),*])
        } else {
            pick!($set, [$($done,)* false], [$($rest),*])
        }
    };
}

fn pick<S: State, A: Arith<S::F>, O: WallObserver<S::F>>(set: EffectSet) -> AdvanceFn<S, O> {
    pick!(set, [], [Gravity, Drag, Attractor, Integrate, Bounce])
}

#[cfg(test)]
mod tests {
    use super::super::effects::probe;
    use super::*;

    fn state(n: usize) -> Vec<Particle> {
        super::super::initial::seeded(n, 7)
    }

    #[test]
    fn an_unlisted_effect_is_never_evaluated() {
        let effects = Effects {
            gravity: 9.8,
            drag: 0.5,
            attractor: [0.2, -0.3],
            attractor_strength: 1.5,
            _pad: [0.0; 3],
        };
        let (n, steps) = (100usize, 20u32);
        for variant in Variant::ALL {
            let sim = Simulation::from_names(["integrate", "bounce"], &effects).unwrap();
            probe::take();
            sim.run_variant(variant, &mut state(n), 1.0 / 60.0, steps);
            let counts = probe::take();
            let evaluations = (n as u64) * u64::from(steps);
            for (effect, count) in counts {
                let wanted = if sim.effects().contains(effect) {
                    evaluations
                } else {
                    0
                };
                assert_eq!(count, wanted, "{effect} under {variant}");
            }
        }
        // And each effect, once listed, is evaluated exactly once per particle and step.
        for effect in EffectName::CANONICAL {
            let sim = Simulation::new(EffectSet::of(&[effect]), &effects);
            probe::take();
            sim.run(&mut state(n), 0.01, steps);
            for (e, count) in probe::take() {
                let wanted = if e == effect { (n as u64) * 20 } else { 0 };
                assert_eq!(count, wanted, "{e} in a scene listing only {effect}");
            }
        }
    }

    #[test]
    fn the_course_step_is_the_course_wgsl() {
        let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
        let mut ps = vec![
            Particle {
                position: [0.99, -0.995],
                velocity: [0.5, -0.5],
            },
            Particle {
                position: [0.0, 0.0],
                velocity: [0.25, 0.125],
            },
        ];
        sim.step(&mut ps, 0.1);
        // 0.99 + 0.05 > 1: negated and clamped; -0.995 - 0.05 < -1: the same on y.
        assert_eq!(ps[0].position, [1.0, -1.0]);
        assert_eq!(ps[0].velocity, [-0.5, 0.5]);
        assert_eq!(ps[1].position, [0.25f32 * 0.1, 0.125f32 * 0.1]);
    }

    #[test]
    fn many_steps_at_once_equal_one_step_at_a_time_and_the_dynamic_loop() {
        let effects = Effects {
            gravity: 9.8,
            drag: 0.3,
            attractor: [0.1, 0.2],
            attractor_strength: 2.0,
            _pad: [0.0; 3],
        };
        let sim = Simulation::new(EffectSet::ALL, &effects);
        let mut a = state(50);
        let mut b = a.clone();
        let mut c = a.clone();
        sim.run(&mut a, 0.01, 30);
        for _ in 0..30 {
            sim.step(&mut b, 0.01);
        }
        sim.run_dynamic(&mut c, 0.01, 30);
        assert_eq!(a, b);
        assert_eq!(a, c);
    }

    #[test]
    fn f64_stays_close_to_f32() {
        let sim = Simulation::new(EffectSet::COURSE, &Effects::default());
        let mut a = state(100);
        let mut b: Vec<Particle64> = a.iter().map(|&p| p.into()).collect();
        sim.run(&mut a, 0.01, 10);
        sim.run_f64(&mut b, 0.01, 10);
        for (p, q) in a.iter().zip(&b) {
            for axis in 0..2 {
                assert!((f64::from(p.position[axis]) - q.position[axis]).abs() < 1e-5);
            }
        }
    }
}
