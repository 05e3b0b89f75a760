//! Initial particle states: the course's random one from a seed, and the hard cases that
//! probe the walls, subnormals, huge steps and sizes that are not multiples of 64.

use kata_protocol::{Effects, Particle};

/// SplitMix64, as in `hidden.rs`: tiny, well mixed, and stable across platforms and Rust
/// versions, so a seed names the same initial state forever.
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A value in `lo..hi`: 24 random bits, so every value is exact in f32 and `hi` is never
    /// reached.
    pub fn in_range(&mut self, lo: f32, hi: f32) -> f32 {
        let unit = (self.next_u64() >> 40) as f64 / (1u64 << 24) as f64;
        let x = (f64::from(lo) + unit * (f64::from(hi) - f64::from(lo))) as f32;
        // Rounding to f32 could reach `hi` only for ranges whose width is not a power of two.
        if x < hi {
            x
        } else {
            lo
        }
    }
}

/// The course's initial state: positions in [-1, 1), velocities in [-0.5, 0.5), from a seed.
pub fn seeded(count: usize, seed: u64) -> Vec<Particle> {
    let mut rng = SplitMix64(seed);
    (0..count)
        .map(|_| {
            let position = [rng.in_range(-1.0, 1.0), rng.in_range(-1.0, 1.0)];
            let velocity = [rng.in_range(-0.5, 0.5), rng.in_range(-0.5, 0.5)];
            Particle { position, velocity }
        })
        .collect()
}

/// The hard cases every policy and stability test runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HardCase {
    /// Particles exactly on the walls and corners (±1.0), velocities pointing out, in, along
    /// the wall, and zero; and just inside and outside the walls by one ulp.
    Walls,
    /// Zero (±0), subnormal (1e-40, -1e-45, the smallest normal's neighbours) velocities and
    /// positions: where a flush-to-zero GPU differs from one that keeps subnormals.
    Subnormals,
    /// Velocities that cross the whole box in one step (|v| * dt > 2), and one of exactly 2.
    CrossesBoxInOneStep,
    /// A single particle.
    One,
    /// The course's 10,000 particles (157 workgroups of 64; 48 idle invocations).
    TenThousand,
    /// 1,000,003 particles (a prime: not a multiple of any workgroup size).
    Large,
    /// Particles exactly on the attractor (the guard's case), a few 1e-7 from it (a pull of
    /// full strength from a nearly zero vector), and further off.
    OnAttractor,
}

impl HardCase {
    /// All of them.
    pub const ALL: [HardCase; 7] = [
        HardCase::Walls,
        HardCase::Subnormals,
        HardCase::CrossesBoxInOneStep,
        HardCase::One,
        HardCase::TenThousand,
        HardCase::Large,
        HardCase::OnAttractor,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            HardCase::Walls => "walls",
            HardCase::Subnormals => "subnormals",
            HardCase::CrossesBoxInOneStep => "crosses-box-in-one-step",
            HardCase::One => "one",
            HardCase::TenThousand => "ten-thousand",
            HardCase::Large => "large",
            HardCase::OnAttractor => "on-attractor",
        }
    }

    /// The particles of this case for a scene stepping by `dt` with these effect parameters
    /// (the crossing velocities scale with 1/dt; the attractor cases sit on the attractor).
    pub fn particles(self, dt: f32, effects: &Effects, seed: u64) -> Vec<Particle> {
        let p = |position: [f32; 2], velocity: [f32; 2]| Particle { position, velocity };
        match self {
            HardCase::Walls => {
                let mut out = Vec::new();
                let below_one = 1.0f32.next_down();
                let above_one = 1.0f32.next_up();
                for wall in [-1.0f32, 1.0] {
                    for speed in [0.5f32, 0.25, 1e-3, 0.0] {
                        // Outwards, inwards, along the wall, on each axis.
                        for v in [wall * speed, -wall * speed] {
                            out.push(p([wall, 0.3], [v, 0.1]));
                            out.push(p([-0.3, wall], [0.1, v]));
                            out.push(p([wall, wall], [v, v]));
                            out.push(p([wall, -wall], [v, -v]));
                        }
                        out.push(p([wall, 0.0], [0.0, speed]));
                    }
                    // One ulp inside and outside the wall (the second as if a fused step left it
                    // there), moving out slowly.
                    out.push(p([wall * below_one, 0.5], [wall * 1e-7, 0.0]));
                    out.push(p([wall * above_one, -0.5], [wall * 1e-7, 0.0]));
                }
                out
            }
            HardCase::Subnormals => {
                let tiny = [
                    1e-40f32,
                    -1e-45,
                    f32::MIN_POSITIVE,
                    -f32::MIN_POSITIVE.next_down(),
                    0.0,
                    -0.0,
                ];
                let mut out = Vec::new();
                for &v in &tiny {
                    for &x in &[0.0f32, -0.0, 1e-40, 0.5, -1.0, 1.0] {
                        out.push(p([x, x], [v, -v]));
                        out.push(p([x, 0.25], [v, 0.1]));
                    }
                }
                out
            }
            HardCase::CrossesBoxInOneStep => {
                let cross = 2.0 / dt;
                let mut out = Vec::new();
                for k in [1.0f32, 1.5, 10.0, 1000.0] {
                    let v = cross * k;
                    out.push(p([0.0, 0.0], [v, -v]));
                    out.push(p([-1.0, 1.0], [v, -v]));
                    out.push(p([0.9, -0.2], [-v, 0.1]));
                }
                out
            }
            HardCase::One => seeded(1, seed),
            HardCase::TenThousand => seeded(10_000, seed),
            HardCase::Large => seeded(1_000_003, seed),
            HardCase::OnAttractor => {
                let [ax, ay] = effects.attractor;
                vec![
                    p([ax, ay], [0.0, 0.0]),
                    p([ax, ay], [0.1, -0.2]),
                    p([ax + 5e-7, ay], [0.0, 0.0]),
                    p([ax, ay - 4e-6], [0.0, 0.0]),
                    p([ax, ay - 1e-3], [0.0, 0.3]),
                    p([ax + 0.5, ay + 0.5], [-0.25, -0.25]),
                ]
            }
        }
    }
}

/// A scene's initial state, as its `case` names it: `random` (the course's ranges, seeded), or
/// a hard case by its name. Parsed when the course loads, so a misspelt name is refused there
/// with its file and line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum InitialCase {
    /// [`seeded`] with the scene's count and seed.
    Random,
    /// A [`HardCase`]'s particles.
    Hard(HardCase),
}

impl InitialCase {
    /// Its name in course files and reports.
    pub fn name(self) -> &'static str {
        match self {
            InitialCase::Random => "random",
            InitialCase::Hard(case) => case.name(),
        }
    }
}

impl std::fmt::Display for InitialCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for InitialCase {
    type Err = String;

    fn from_str(name: &str) -> Result<Self, Self::Err> {
        if name == "random" {
            return Ok(InitialCase::Random);
        }
        HardCase::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .map(InitialCase::Hard)
            .ok_or_else(|| {
                let names: Vec<&str> = HardCase::ALL.iter().map(|c| c.name()).collect();
                format!(
                    "unknown initial state `{name}`; there are: random, {}",
                    names.join(", ")
                )
            })
    }
}

impl serde::Serialize for InitialCase {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for InitialCase {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeded_states_are_stable_and_in_the_course_ranges() {
        let a = seeded(1000, 42);
        assert_eq!(a, seeded(1000, 42));
        assert_ne!(a, seeded(1000, 43));
        for p in &a {
            assert!(p.position.iter().all(|x| (-1.0..1.0).contains(x)));
            assert!(p.velocity.iter().all(|v| (-0.5..0.5).contains(v)));
        }
        // Pinned: a change here changes every scene's initial state.
        assert_eq!(SplitMix64(0).next_u64(), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn hard_cases_have_what_they_promise() {
        let effects = Effects::default();
        let dt = 1.0 / 60.0;
        let sub = HardCase::Subnormals.particles(dt, &effects, 1);
        assert!(sub.iter().any(|p| p.velocity[0].is_subnormal()));
        assert!(sub.iter().any(|p| p.velocity[0] == -1e-45));
        let cross = HardCase::CrossesBoxInOneStep.particles(dt, &effects, 1);
        assert!(cross.iter().all(|p| p.velocity[0].abs() * dt > 2.0 - 1e-4));
        let walls = HardCase::Walls.particles(dt, &effects, 1);
        assert!(walls
            .iter()
            .any(|p| p.position[0] == 1.0 && p.velocity[0] > 0.0));
        assert!(walls
            .iter()
            .any(|p| p.position[1] == -1.0 && p.velocity[1] > 0.0));
        assert_eq!(
            HardCase::TenThousand.particles(dt, &effects, 1).len() % 64,
            16
        );
        assert!(HardCase::Large.particles(dt, &effects, 1).len() >= 1_000_003);
    }
}
