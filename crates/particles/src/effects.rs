//! The effects a particle scene may list, one type each, and the names scenes list them by.
//!
//! Each effect is a small struct implementing [`Effect`], generic over the arithmetic
//! ([`Arith`]) so that one body gives the unfused, fused, flush-to-zero and f64 variants. Its
//! doc comment holds the WGSL it corresponds to, operation for operation: the exercise's
//! solution must compute exactly that, because the CPU reference and lavapipe then agree bit
//! for bit, and the policy's tolerances only have to absorb what a correct GPU may legally do
//! differently (fuse `a * b + c`, flush subnormals).
//!
//! # Order within a step
//! Velocity effects first, in the order gravity, drag, attractor (each sees the velocity the
//! previous one left, and the attractor reads the position at the start of the step), then
//! integrate, then bounce. The order is fixed whatever order a scene lists the names in, and
//! the WGSL must follow it. (The solution may evaluate the unlisted bonus effects with their
//! zero parameters: `vy - 0 * dt` and `v - v * 0` are exact no-ops, up to the sign of a zero
//! velocity, and the attractor's guard skips a zero strength. The reference does not evaluate
//! them at all.)
//!
//! ```wgsl
//! var p = particles[i];
//! // gravity, drag, attractor (those the scene lists)
//! p.position = p.position + p.velocity * delta_time;   // integrate
//! // bounce
//! particles[i] = p;
//! ```

use super::arith::{Arith, Real};
use kata_protocol::{Effects, Particle};
use std::fmt;

/// A particle in f64, for the trade-off report (how far f32 drifts from f64).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Particle64 {
    /// Position.
    pub position: [f64; 2],
    /// Velocity.
    pub velocity: [f64; 2],
}

impl From<Particle> for Particle64 {
    fn from(p: Particle) -> Self {
        Particle64 {
            position: p.position.map(f64::from),
            velocity: p.velocity.map(f64::from),
        }
    }
}

/// A particle state the effects can update: [`Particle`] in f32, [`Particle64`] in f64.
pub trait State {
    /// Its float type.
    type F: Real;
    /// Position and velocity, mutably.
    fn parts(&mut self) -> (&mut [Self::F; 2], &mut [Self::F; 2]);
}

impl State for Particle {
    type F = f32;
    #[inline(always)]
    fn parts(&mut self) -> (&mut [f32; 2], &mut [f32; 2]) {
        (&mut self.position, &mut self.velocity)
    }
}

impl State for Particle64 {
    type F = f64;
    #[inline(always)]
    fn parts(&mut self) -> (&mut [f64; 2], &mut [f64; 2]) {
        (&mut self.position, &mut self.velocity)
    }
}

/// One effect of a particle step.
pub trait Effect {
    /// The name scenes list it by.
    const NAME: EffectName;
    /// Applies the effect to one particle for a step of `dt` seconds.
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, dt: S::F);
}

/// The names of the effects, in the canonical order of a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EffectName {
    /// [`Gravity`]
    Gravity,
    /// [`Drag`]
    Drag,
    /// [`Attractor`]
    Attractor,
    /// [`Integrate`]
    Integrate,
    /// [`Bounce`]
    Bounce,
}

impl EffectName {
    /// In the order a step applies them.
    pub const CANONICAL: [EffectName; 5] = [
        EffectName::Gravity,
        EffectName::Drag,
        EffectName::Attractor,
        EffectName::Integrate,
        EffectName::Bounce,
    ];

    /// In the order scenes and reports list them (the course's effects, then the bonus ones).
    pub const LISTING: [EffectName; 5] = [
        EffectName::Integrate,
        EffectName::Bounce,
        EffectName::Gravity,
        EffectName::Drag,
        EffectName::Attractor,
    ];

    /// The name a scene writes.
    pub fn as_str(self) -> &'static str {
        match self {
            EffectName::Gravity => "gravity",
            EffectName::Drag => "drag",
            EffectName::Attractor => "attractor",
            EffectName::Integrate => "integrate",
            EffectName::Bounce => "bounce",
        }
    }

    /// The effect a scene's name means, or an error that lists the known ones.
    pub fn parse(name: &str) -> Result<EffectName, EffectError> {
        let wanted = name.trim().to_ascii_lowercase();
        Self::CANONICAL
            .into_iter()
            .find(|e| e.as_str() == wanted)
            .ok_or_else(|| EffectError::Unknown {
                name: name.to_string(),
                suggestion: Self::CANONICAL
                    .into_iter()
                    .map(|e| (edit_distance(&wanted, e.as_str()), e))
                    .filter(|&(d, _)| d <= 2)
                    .min()
                    .map(|(_, e)| e),
            })
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }
}

impl fmt::Display for EffectName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl AsRef<str> for EffectName {
    fn as_ref(&self) -> &str {
        self.as_str()
    }
}

/// Read from a course file through [`EffectName::parse`], so that a misspelt effect is refused
/// when the course loads, with toml's file line and the did-you-mean and list of the parser.
impl<'de> serde::Deserialize<'de> for EffectName {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        EffectName::parse(&name).map_err(serde::de::Error::custom)
    }
}

/// Why a scene's effect list was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EffectError {
    /// A name that is no effect.
    Unknown {
        /// As the scene wrote it.
        name: String,
        /// A known name within two edits of it.
        suggestion: Option<EffectName>,
    },
    /// A name listed twice (probably a copy-paste slip hiding a missing effect).
    Duplicate(EffectName),
    /// No effects at all: nothing would move.
    Empty,
}

impl fmt::Display for EffectError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let known = EffectName::LISTING.map(EffectName::as_str).join(", ");
        match self {
            EffectError::Unknown { name, suggestion } => {
                write!(f, "unknown particle effect `{name}`")?;
                if let Some(s) = suggestion {
                    write!(f, " (did you mean `{s}`?)")?;
                }
                write!(f, "; the effects are: {known}")
            }
            EffectError::Duplicate(e) => write!(f, "the particle effect `{e}` is listed twice"),
            EffectError::Empty => write!(f, "a particle scene must list effects (from: {known})"),
        }
    }
}

impl std::error::Error for EffectError {}

/// The effects a scene lists: a set, applied in [`EffectName::CANONICAL`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct EffectSet(u8);

impl EffectSet {
    /// The course's own exercise: integrate and bounce.
    pub const COURSE: EffectSet = EffectSet(0b11000);
    /// All five.
    pub const ALL: EffectSet = EffectSet(0b11111);

    /// The set of these effects (duplicates allowed here; [`EffectSet::parse`] refuses them).
    pub fn of(effects: &[EffectName]) -> EffectSet {
        EffectSet(effects.iter().fold(0, |bits, e| bits | e.bit()))
    }

    /// Parses a scene's list of effect names.
    pub fn parse<I, T>(names: I) -> Result<EffectSet, EffectError>
    where
        I: IntoIterator<Item = T>,
        T: AsRef<str>,
    {
        let mut set = EffectSet::default();
        for name in names {
            let e = EffectName::parse(name.as_ref())?;
            if set.contains(e) {
                return Err(EffectError::Duplicate(e));
            }
            set = set.with(e);
        }
        if set.0 == 0 {
            return Err(EffectError::Empty);
        }
        Ok(set)
    }

    /// Whether it lists `e`.
    pub fn contains(self, e: EffectName) -> bool {
        self.0 & e.bit() != 0
    }

    /// This set and `e`.
    pub fn with(self, e: EffectName) -> EffectSet {
        EffectSet(self.0 | e.bit())
    }

    /// This set less `e`.
    pub fn without(self, e: EffectName) -> EffectSet {
        EffectSet(self.0 & !e.bit())
    }

    /// Its effects in the order a step applies them.
    pub fn canonical(self) -> impl Iterator<Item = EffectName> {
        EffectName::CANONICAL
            .into_iter()
            .filter(move |&e| self.contains(e))
    }

    /// Whether any effect changes velocities other than by the bounce's negation: without
    /// one, |vx| and |vy| are invariants of the run.
    pub fn changes_speed(self) -> bool {
        [EffectName::Gravity, EffectName::Drag, EffectName::Attractor]
            .into_iter()
            .any(|e| self.contains(e))
    }
}

impl fmt::Display for EffectSet {
    /// `integrate+bounce+gravity`: listing order, `+` between names.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = EffectName::LISTING
            .into_iter()
            .filter(|&e| self.contains(e))
            .map(EffectName::as_str)
            .collect();
        f.write_str(&names.join("+"))
    }
}

/// `p.position = p.position + p.velocity * delta_time;`
///
/// Per component `x + v * dt`: the one multiply-add a compiler may fuse.
#[derive(Debug, Clone, Copy, Default)]
pub struct Integrate;

impl Effect for Integrate {
    const NAME: EffectName = EffectName::Integrate;
    #[inline(always)]
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, dt: S::F) {
        #[cfg(test)]
        probe::count(Self::NAME);
        let (position, velocity) = p.parts();
        // Written out per axis, not as a loop: debug builds (the tests) run it 2-3x faster.
        position[0] = A::mul_add(velocity[0], dt, position[0]);
        position[1] = A::mul_add(velocity[1], dt, position[1]);
    }
}

/// The course's bounce, exactly:
///
/// ```wgsl
/// if p.position.x < -1.0 || p.position.x > 1.0 {
///     p.velocity.x = -p.velocity.x;
///     p.position.x = clamp(p.position.x, -1.0, 1.0);
/// }
/// if p.position.y < -1.0 || p.position.y > 1.0 {
///     p.velocity.y = -p.velocity.y;
///     p.position.y = clamp(p.position.y, -1.0, 1.0);
/// }
/// ```
///
/// No rounding happens here: the clamp yields exactly ±1, so |position| <= 1 after every step
/// whatever the arithmetic, and the negation keeps |velocity|. A position of exactly ±1 does
/// not bounce (the comparisons are strict).
#[derive(Debug, Clone, Copy, Default)]
pub struct Bounce;

/// Sees each bounce decision (the reference's traced run uses it to find the decisions that
/// rounding could have flipped). `()` sees nothing and costs nothing.
pub trait WallObserver<F> {
    /// The coordinate on `axis` after integration, before the bounce test; whether it bounced.
    fn wall(&mut self, axis: usize, coordinate: F, velocity: F, bounced: bool);
}

impl<F> WallObserver<F> for () {
    #[inline(always)]
    fn wall(&mut self, _: usize, _: F, _: F, _: bool) {}
}

impl Bounce {
    /// [`Effect::apply`], telling `observer` about each decision.
    #[inline(always)]
    pub fn apply_observed<S: State, A: Arith<S::F>, O: WallObserver<S::F>>(
        &self,
        p: &mut S,
        observer: &mut O,
    ) {
        #[cfg(test)]
        probe::count(Self::NAME);
        let (position, velocity) = p.parts();
        bounce_axis::<S::F, A, O>(0, &mut position[0], &mut velocity[0], observer);
        bounce_axis::<S::F, A, O>(1, &mut position[1], &mut velocity[1], observer);
    }
}

#[inline(always)]
fn bounce_axis<F: Real, A: Arith<F>, O: WallObserver<F>>(
    axis: usize,
    x: &mut F,
    v: &mut F,
    observer: &mut O,
) {
    let bounced = *x < -F::ONE || *x > F::ONE;
    observer.wall(axis, *x, *v, bounced);
    if bounced {
        *v = A::neg(*v);
        *x = x.clamp_to(-F::ONE, F::ONE);
    }
}

impl Effect for Bounce {
    const NAME: EffectName = EffectName::Bounce;
    #[inline(always)]
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, _dt: S::F) {
        self.apply_observed::<S, A, ()>(p, &mut ());
    }
}

/// The course's challenge, with g from the `Effects` uniform:
///
/// ```wgsl
/// p.velocity.y = p.velocity.y - effects.gravity * delta_time;
/// ```
///
/// `vy - g * dt`: fusable (as `fma(-g, dt, vy)`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Gravity {
    /// `Effects::gravity`: downward acceleration.
    pub g: f32,
}

impl Effect for Gravity {
    const NAME: EffectName = EffectName::Gravity;
    #[inline(always)]
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, dt: S::F) {
        #[cfg(test)]
        probe::count(Self::NAME);
        let g = A::load(S::F::from_f32(self.g));
        let (_, velocity) = p.parts();
        velocity[1] = A::mul_add(-g, dt, velocity[1]);
    }
}

/// Linear drag, as the exercise's solution writes it:
///
/// ```wgsl
/// p.velocity = p.velocity - p.velocity * (effects.drag * delta_time);
/// ```
///
/// `t = drag * dt` (a plain product), then per component `v - v * t`, fusable (as
/// `fma(-v, t, v)`). With `0 <= t <= 1` the exact result lies between 0 and `v`, and rounding
/// (fused or not) is monotonic, so no correct GPU can make |v| grow: an end-of-run invariant.
#[derive(Debug, Clone, Copy, Default)]
pub struct Drag {
    /// `Effects::drag`: fraction of velocity lost per second.
    pub drag: f32,
}

impl Effect for Drag {
    const NAME: EffectName = EffectName::Drag;
    #[inline(always)]
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, dt: S::F) {
        #[cfg(test)]
        probe::count(Self::NAME);
        let t = A::mul(A::load(S::F::from_f32(self.drag)), dt);
        let (_, velocity) = p.parts();
        velocity[0] = A::mul_add(-velocity[0], t, velocity[0]);
        velocity[1] = A::mul_add(-velocity[1], t, velocity[1]);
    }
}

/// A pull of constant strength towards a point (the course's mouse challenge), as the
/// exercise's solution writes it:
///
/// ```wgsl
/// let to_attractor = effects.attractor - p.position;
/// let distance = length(to_attractor);
/// if effects.attractor_strength != 0.0 && distance > 0.0 {
///     p.velocity = p.velocity + to_attractor / distance * (effects.attractor_strength * delta_time);
/// }
/// ```
///
/// `length(d)` = `sqrt(dx * dx + dy * dy)` (fusable), `k = s * dt`, then per component
/// `v + (d / r) * k` (fusable). The guard keeps a particle exactly on the attractor from
/// dividing 0 by 0 (NaN). WGSL lets `length`, `sqrt` and `/` be a few ulps off (2.5 ulps for
/// division): the one effect whose GPU result may differ from every CPU variant, by a few
/// ulps of `s * dt` per step. Flushing subnormals changes the guard's outcome only within
/// about 1e-19 of the attractor, where `dx * dx` is subnormal: the flush-to-zero variants
/// then skip the pull that the others apply.
#[derive(Debug, Clone, Copy, Default)]
pub struct Attractor {
    /// `Effects::attractor`.
    pub at: [f32; 2],
    /// `Effects::attractor_strength`.
    pub strength: f32,
}

impl Effect for Attractor {
    const NAME: EffectName = EffectName::Attractor;
    #[inline(always)]
    fn apply<S: State, A: Arith<S::F>>(&self, p: &mut S, dt: S::F) {
        #[cfg(test)]
        probe::count(Self::NAME);
        let s = A::load(S::F::from_f32(self.strength));
        let (position, velocity) = p.parts();
        let dx = A::sub(A::load(S::F::from_f32(self.at[0])), A::load(position[0]));
        let dy = A::sub(A::load(S::F::from_f32(self.at[1])), A::load(position[1]));
        let r = A::sqrt(A::mul_add(dx, dx, A::mul(dy, dy)));
        if s != S::F::ZERO && r > S::F::ZERO {
            let k = A::mul(s, dt);
            velocity[0] = A::mul_add(A::div(dx, r), k, velocity[0]);
            velocity[1] = A::mul_add(A::div(dy, r), k, velocity[1]);
        }
    }
}

/// The five effects with a scene's parameters.
#[derive(Debug, Clone, Copy, Default)]
pub struct Parts {
    /// [`Gravity`]
    pub gravity: Gravity,
    /// [`Drag`]
    pub drag: Drag,
    /// [`Attractor`]
    pub attractor: Attractor,
    /// [`Integrate`]
    pub integrate: Integrate,
    /// [`Bounce`]
    pub bounce: Bounce,
}

impl Parts {
    /// The effects with the parameters of the scene's `Effects` uniform.
    pub fn new(e: &Effects) -> Parts {
        Parts {
            gravity: Gravity { g: e.gravity },
            drag: Drag { drag: e.drag },
            attractor: Attractor {
                at: e.attractor,
                strength: e.attractor_strength,
            },
            integrate: Integrate,
            bounce: Bounce,
        }
    }
}

/// Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

/// Test builds count every effect evaluation, per thread, so a test can prove that an effect
/// a scene does not list is never evaluated.
#[cfg(test)]
pub(crate) mod probe {
    use super::EffectName;
    use std::cell::Cell;

    thread_local! {
        static COUNTS: Cell<[u64; 5]> = const { Cell::new([0; 5]) };
    }

    pub(crate) fn count(e: EffectName) {
        COUNTS.with(|c| {
            let mut counts = c.get();
            counts[e as usize] += 1;
            c.set(counts);
        });
    }

    /// The counts since the last call, by effect, and resets them.
    pub(crate) fn take() -> [(EffectName, u64); 5] {
        let counts = COUNTS.with(|c| c.replace([0; 5]));
        EffectName::CANONICAL.map(|e| (e, counts[e as usize]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_in_any_order_and_case() {
        let set = EffectSet::parse(["bounce", " Integrate"]).unwrap();
        assert_eq!(set, EffectSet::COURSE);
        assert_eq!(set.to_string(), "integrate+bounce");
        assert_eq!(
            set.canonical().collect::<Vec<_>>(),
            [EffectName::Integrate, EffectName::Bounce]
        );
        let all = EffectSet::parse(["attractor", "drag", "gravity", "bounce", "integrate"]);
        assert_eq!(all.unwrap(), EffectSet::ALL);
    }

    #[test]
    fn refuses_unknown_duplicate_and_empty_lists_clearly() {
        let e = EffectSet::parse(["integrate", "gravty"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown particle effect `gravty` (did you mean `gravity`?); \
             the effects are: integrate, bounce, gravity, drag, attractor"
        );
        let e = EffectSet::parse(["wind"]).unwrap_err();
        assert!(matches!(
            e,
            EffectError::Unknown {
                suggestion: None,
                ..
            }
        ));
        let e = EffectSet::parse(["bounce", "bounce"]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the particle effect `bounce` is listed twice"
        );
        assert_eq!(
            EffectSet::parse(Vec::<String>::new()),
            Err(EffectError::Empty)
        );
    }
}
