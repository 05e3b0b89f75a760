//! Exercise 5's grading side: the initial states the grader hands a simulation, and (with
//! `particles/`) the comparison of its buffer with the CPU reference.

use headless::Particle;

/// The initial particles of a scene: `case` names the kind of state, `seed` makes it.
pub fn initial_state(case: &str, count: usize, seed: u64) -> anyhow::Result<Vec<Particle>> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    };
    match case {
        "random" => Ok((0..count)
            .map(|_| Particle {
                position: [next() * 2.0 - 1.0, next() * 2.0 - 1.0],
                velocity: [next() - 0.5, next() - 0.5],
            })
            .collect()),
        other => anyhow::bail!("unknown initial state '{other}'"),
    }
}
