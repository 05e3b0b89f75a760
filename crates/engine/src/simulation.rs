//! Exercise 5's grading side: the initial state a scene hands the submission, and the check of
//! its particle buffer against the CPU reference ([`crate::particles`]) at the checkpoints.

use crate::course::{SceneSpec, SimulationSpec};
use crate::particles::initial::{seeded, InitialCase};
use crate::particles::policy::{
    check_run_prepared, prepare_references, Comparison, Policy, Reference,
};
use crate::particles::stepper::Simulation;
use crate::report::{CheckResult, Diagnosis};
use anyhow::bail;
use headless::Particle;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The initial particles of a scene: `random` (the course's ranges, seeded), or a hard case by
/// its name (`walls`, `subnormals`, `crosses-box-in-one-step`, `on-attractor`, ...).
///
/// Made once per process and shared: the runner's input file and the grading of the same
/// scene read the same state (the large scene's is a million particles).
pub fn initial_state(sim: &SimulationSpec) -> anyhow::Result<Arc<Vec<Particle>>> {
    static MADE: Mutex<Vec<(String, Arc<Vec<Particle>>)>> = Mutex::new(Vec::new());
    /// States kept: a batch of hidden variants would otherwise keep every one it made.
    const KEPT: usize = 24;
    let params = sim.effect_params();
    let key = format!(
        "{} {} {} {:08x} {:?}",
        sim.case,
        sim.particles,
        sim.seed,
        sim.dt.to_bits(),
        bytemuck::bytes_of(&params)
    );
    if let Some((_, state)) = MADE
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .iter()
        .find(|(k, _)| *k == key)
    {
        return Ok(Arc::clone(state));
    }
    let state = Arc::new(make_initial_state(sim)?);
    let mut made = MADE.lock().unwrap_or_else(|p| p.into_inner());
    if made.len() >= KEPT {
        made.remove(0);
    }
    made.push((key, Arc::clone(&state)));
    Ok(state)
}

fn make_initial_state(sim: &SimulationSpec) -> anyhow::Result<Vec<Particle>> {
    let state = match sim.case {
        InitialCase::Random => seeded(sim.particles as usize, sim.seed),
        InitialCase::Hard(case) => case.particles(sim.dt, &sim.effect_params(), sim.seed),
    };
    if state.len() != sim.particles as usize {
        bail!(
            "the initial state '{}' has {} particles but the scene says particles = {}",
            sim.case,
            state.len(),
            sim.particles
        );
    }
    Ok(state)
}

/// References computed while the submission runs, by scene ([`Speculation`]), taken by
/// [`grade`].
static PREPARED: Mutex<Vec<(String, Vec<Reference>)>> = Mutex::new(Vec::new());

/// What identifies a scene's references: its name and everything its simulation says.
fn prepared_key(scene: &SceneSpec, sim: &SimulationSpec) -> String {
    format!("{} {sim:?}", scene.name)
}

/// The CPU reference of every particle scene, computed on a thread of the grader while the
/// child steps the GPU (the child's submits leave a core idle), for a GPU that matches the
/// unfused variant bit for bit, as lavapipe does. [`grade`] uses an interval's reference only
/// where its start is the GPU's state bit for bit and computes the others as before
/// (`particles::policy::check_run_prepared`), so the verdicts do not depend on it.
pub struct Speculation {
    thread: Option<std::thread::JoinHandle<()>>,
    stop: Arc<AtomicBool>,
    keys: Vec<String>,
}

impl Speculation {
    /// Starts the thread for the particle scenes among `scenes` (none: no thread).
    pub fn start(scenes: &[SceneSpec]) -> Speculation {
        let jobs: Vec<(String, SimulationSpec)> = scenes
            .iter()
            .filter_map(|s| {
                s.simulation
                    .as_ref()
                    .map(|sim| (prepared_key(s, sim), sim.clone()))
            })
            .collect();
        let keys = jobs.iter().map(|(k, _)| k.clone()).collect();
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stop);
        let thread = (!jobs.is_empty()).then(|| {
            std::thread::spawn(move || {
                for (key, sim) in jobs {
                    if stopped.load(Ordering::Relaxed) {
                        return;
                    }
                    let (Ok(initial), Ok(reference)) = (
                        initial_state(&sim),
                        Simulation::from_names(&sim.effects, &sim.effect_params()),
                    ) else {
                        continue;
                    };
                    let references = prepare_references(
                        &reference,
                        sim.dt,
                        &initial,
                        &sim.checkpoints(),
                        &policy(&sim),
                    );
                    let mut prepared = PREPARED.lock().unwrap_or_else(|p| p.into_inner());
                    prepared.retain(|(k, _)| *k != key);
                    prepared.push((key, references));
                }
            })
        });
        Speculation { thread, stop, keys }
    }

    /// Waits for the thread; with `needed` false (no particle scene rendered) it stops after
    /// the scene it is on.
    pub fn finish(&mut self, needed: bool) {
        if !needed {
            self.stop.store(true, Ordering::Relaxed);
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for Speculation {
    /// What grading did not take goes: the references of a large scene are tens of MB.
    fn drop(&mut self) {
        self.finish(false);
        PREPARED
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .retain(|(k, _)| !self.keys.contains(k));
    }
}

/// The comparison policy a scene asks for.
pub fn policy(sim: &SimulationSpec) -> Policy {
    sim.policy()
}

/// Grades a scene's particle buffer at its checkpoints (`stepN` outputs).
pub fn grade(
    scene: &SceneSpec,
    sim: &SimulationSpec,
    outputs: Option<&BTreeMap<String, Vec<u8>>>,
) -> CheckResult {
    let check = crate::plan::particles(scene, sim);
    let Some(outputs) = outputs else {
        return check.skip("Not run: the scene did not finish.");
    };
    let initial = match initial_state(sim) {
        Ok(state) => state,
        Err(e) => {
            return check.fail(format!(
                "The grader could not make this scene's initial state: {e:#}."
            ))
        }
    };
    let reference = match Simulation::from_names(&sim.effects, &sim.effect_params()) {
        Ok(reference) => reference,
        Err(e) => {
            return check.fail(format!(
                "The scene lists effects the grader does not know: {e}."
            ))
        }
    };
    let size = std::mem::size_of::<Particle>();
    let mut states: Vec<(u32, Vec<Particle>)> = Vec::new();
    for step in sim.checkpoints() {
        let Some(bytes) = outputs.get(&format!("step{step}")) else {
            return check
                .fail(format!(
                    "The particle buffer after step {step} did not come back."
                ))
                .hint(
                    "Return the buffer your compute pass writes from particle_buffer (created \
                     with STORAGE | VERTEX usage), and make sure step returns normally.",
                );
        };
        if bytes.len() % size != 0 {
            return check
                .fail(format!("The particle buffer after step {step} has {} bytes, not a whole number of 16-byte particles.", bytes.len()))
                .diagnose(Diagnosis::WrongCount)
                .hint("Create the particle buffer from the `particles` that `new` receives \
                       (bytemuck::cast_slice(particles)), 16 bytes per particle, and return \
                       that buffer from particle_buffer.");
        }
        states.push((step, bytemuck::pod_collect_to_vec(bytes)));
    }
    let borrowed: Vec<(u32, &[Particle])> =
        states.iter().map(|(s, p)| (*s, p.as_slice())).collect();
    let key = prepared_key(scene, sim);
    let prepared = {
        let mut all = PREPARED.lock().unwrap_or_else(|p| p.into_inner());
        all.iter()
            .position(|(k, _)| *k == key)
            .map(|i| all.swap_remove(i).1)
            .unwrap_or_default()
    };
    let verdict = check_run_prepared(
        &reference,
        sim.dt,
        &initial,
        &borrowed,
        &policy(sim),
        prepared,
    );
    let intervals = verdict.comparisons.len();
    let check = check.metric("intervals", intervals as f64).metric(
        "largest_error",
        verdict
            .comparisons
            .iter()
            .filter_map(|c| c.largest.as_ref())
            .map(|m| m.error as f64)
            .fold(0.0, f64::max),
    );
    match verdict.first_failure() {
        None => {
            let ambiguous: usize = verdict.comparisons.iter().map(|c| c.wall_ambiguous).sum();
            check.pass(format!(
                "Matches the CPU reference at all {intervals} checkpoint(s){}.",
                if ambiguous > 0 {
                    format!(" ({ambiguous} bounce decision(s) within rounding of a wall accepted either way)")
                } else {
                    String::new()
                }
            ))
        }
        Some(c) => failure(check, c, sim),
    }
}

/// The course's WGSL for each bonus effect, as the CPU reference computes it
/// (`particles/effects.rs`), for a failure no cause explains.
fn effect_formula(effect: &str) -> Option<&'static str> {
    Some(match effect {
        "gravity" => "gravity: `p.velocity.y = p.velocity.y - effects.gravity * delta_time;`",
        "drag" => "drag: `p.velocity = p.velocity - p.velocity * (effects.drag * delta_time);`",
        "attractor" => {
            "attractor: `let to_attractor = effects.attractor - p.position; let distance = \
             length(to_attractor); if effects.attractor_strength != 0.0 && distance > 0.0 { \
             p.velocity = p.velocity + to_attractor / distance * (effects.attractor_strength * \
             delta_time); }` (the pull has the same strength at every distance)"
        }
        _ => return None,
    })
}

/// What to try when no known mistake explains a failure: the listed effects' formulas, in the
/// order the reference applies them, and where their parameters are bound.
fn next_step(sim: &SimulationSpec) -> String {
    let formulas: Vec<&str> = sim
        .effects
        .iter()
        .filter_map(|e| effect_formula(e.as_str()))
        .collect();
    if formulas.is_empty() {
        return "No common mistake matches: compare cs_main with the course's (section 15, step \
                2) line by line, and run `cargo run -p harness -- diff ex5` to see which \
                particles differ."
            .to_string();
    }
    format!(
        "No common mistake matches. The reference applies, before the position update and in \
         this order, {}; the parameters are the uniform at @group(0) @binding(2), `struct \
         Effects {{ gravity: f32, drag: f32, attractor: vec2<f32>, attractor_strength: f32 }}` \
         (32 bytes: bytemuck::bytes_of(effects) in `new`).",
        formulas.join("; ")
    )
}

/// The feedback for a failing comparison: how many, the first bad particle, and the cause.
fn failure(check: CheckResult, c: &Comparison, sim: &SimulationSpec) -> CheckResult {
    let mut message = format!(
        "After step {} (from step {}): {} of {} particles are out of tolerance (at most {} may be).",
        c.to_step, c.from_step, c.out_of_tolerance, c.expected_count, c.allowed
    );
    if let Some(nan) = &c.nan {
        message.push_str(&format!(
            " {} hold NaN (first: particle {}).",
            nan.count, nan.first
        ));
    }
    if let Some(inf) = &c.infinite {
        message.push_str(&format!(
            " {} hold infinity (first: particle {}).",
            inf.count, inf.first
        ));
    }
    if let Some(bad) = &c.first_bad {
        message.push_str(&format!(
            " The first is particle {}: expected position ({}, {}) velocity ({}, {}), got position ({}, {}) velocity ({}, {}).",
            bad.index,
            float(bad.expected.position[0]),
            float(bad.expected.position[1]),
            float(bad.expected.velocity[0]),
            float(bad.expected.velocity[1]),
            float(bad.actual.position[0]),
            float(bad.actual.position[1]),
            float(bad.actual.velocity[0]),
            float(bad.actual.velocity[1]),
        ));
    }
    for v in &c.violations {
        message.push_str(&format!(
            " {} particle(s) break the rule that {} (first: particle {}).",
            v.count, v.rule, v.first
        ));
    }
    let mut check = check.fail(message);
    if let Some(cause) = c.causes.first() {
        let sentence = |text: String| {
            if text.ends_with('?') {
                text
            } else {
                format!("{text}.")
            }
        };
        check = check
            .diagnose(cause_code(cause))
            .hint(sentence(format!("Likely cause: {cause}")));
        for other in c.causes.iter().skip(1) {
            check = check.hint(sentence(format!("Also possible: {other}")));
        }
    } else {
        check = check.hint(next_step(sim));
    }
    check
}

/// A value as feedback prints it: the shortest text that reads back as the same f32, in
/// e-notation when it is tiny or huge (a subnormal is `1e-40`, not forty zeros).
pub fn float(value: f32) -> String {
    let magnitude = value.abs();
    if value == 0.0 || !value.is_finite() || (1e-4..1e7).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// The diagnosis code of a cause, as reports and fixtures name it.
fn cause_code(cause: &crate::particles::causes::Cause) -> Diagnosis {
    use crate::particles::causes::Cause;
    match cause {
        Cause::WrongCount { .. } => Diagnosis::WrongCount,
        Cause::NonFinite { .. } => Diagnosis::NotFinite,
        Cause::NotMoved { .. } => Diagnosis::NotMoved,
        Cause::DtScaled { factor, .. } if (*factor - 2.0).abs() < 0.05 => Diagnosis::DtTwice,
        Cause::DtScaled { factor, inverse_dt }
            if (*factor - inverse_dt).abs() < 0.05 * inverse_dt =>
        {
            Diagnosis::DtIgnored
        }
        Cause::DtScaled { .. } => Diagnosis::DtScaled,
        Cause::TailUntouched { .. } => Diagnosis::DispatchRoundedDown,
        Cause::LastParticleOnly { .. } => Diagnosis::MissingLengthGuard,
        Cause::LeavesBox { .. } => Diagnosis::NoClamp,
        Cause::NotNegated { .. } => Diagnosis::BounceWrongSign,
        Cause::SwappedAxes { .. } => Diagnosis::BounceWrongAxis,
        Cause::NegatesBoth { .. } => Diagnosis::BounceNegatesBoth,
        Cause::NegatedWithoutWall { .. } => Diagnosis::BounceWithoutWall,
        Cause::EffectMissing { .. } => Diagnosis::EffectMissing,
    }
}

#[cfg(test)]
mod tests {
    use super::float;

    #[test]
    fn tiny_and_huge_values_are_printed_in_e_notation() {
        assert_eq!(float(1e-40), "1e-40");
        assert_eq!(float(-3.5e-7), "-3.5e-7");
        assert_eq!(float(2.5e9), "2.5e9");
        assert_eq!(float(0.25), "0.25");
        assert_eq!(float(-1.0), "-1");
        assert_eq!(float(0.0), "0");
        assert_eq!(float(f32::NAN), "NaN");
    }
}
