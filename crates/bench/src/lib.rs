//! shader-kata's benchmarks, a crate of their own beside the grader (the harness's `bench` and
//! `tradeoff` commands call into it; only it and the metric's variants use image-compare).
//!
//! `harness bench`: the figures behind the speed targets, measured side by side in one run:
//! canonical SSIM beside image-compare ([`ssim`]), the CPU particle reference per effect set
//! beside lavapipe's GPU time per step, whole-process `check` after a WGSL or a Rust edit and
//! batch throughput ([`end_to_end`]). Targets are checked here, never by timed test assertions.

pub mod end_to_end;
pub mod sandbox;
pub mod ssim;
pub mod tradeoff;

use crate::particles::policy::{compare, Policy, Reference};
use crate::particles::stability::{SURVEY_DT, SURVEY_EFFECTS};
use crate::particles::{initial, EffectName, EffectSet, Simulation};
use serde::Serialize;

// The other crates under their module names, so that `crate::grade::...` paths read as they do
// in the harness.
use kata_compare as compare;
use kata_course::{course, submission, workspace};
use kata_engine::{engine, fixture, grade, reference};
use kata_metric as metric;
use kata_particles as particles;
use std::hint::black_box;

/// One measured figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BenchFigure {
    /// `particles/cpu/integrate+bounce/10000`.
    pub name: String,
    /// The median of the repetitions.
    pub value: f64,
    /// `Msteps/s` (million particle-steps per second), `GB/s`, `ms`.
    pub unit: String,
}

/// Repetitions per figure; the median is reported.
const REPETITIONS: usize = 7;

/// Particle-steps per repetition: long enough (tens of ms) for a stable clock reading.
const WORK: usize = 10_000_000;

/// The effect sets measured: the course's two, each bonus effect added alone, and all five.
fn sets() -> [EffectSet; 5] {
    let ib = EffectSet::COURSE;
    [
        ib,
        ib.with(EffectName::Gravity),
        ib.with(EffectName::Drag),
        ib.with(EffectName::Attractor),
        EffectSet::ALL,
    ]
}

/// Seconds for one call of `f`, the median of `repetitions` (after one warm-up): the metric's
/// bench's own timer, so every figure of `harness bench` is taken the same way.
pub(crate) use kata_metric::bench::median_seconds;

fn figure(name: String, value: f64, unit: &str) -> BenchFigure {
    BenchFigure {
        name,
        value,
        unit: unit.to_string(),
    }
}

/// Particle-steps per second of the CPU reference per effect set and size; the same through
/// the dynamic (match per effect) loop for the first size; one pass over memory per step,
/// with the bandwidth it implies (32 bytes per particle-step: read and write 16), for sizes
/// of a million and more; and what one lockstep check of 10 steps costs.
pub fn particles(sizes: &[usize]) -> Vec<BenchFigure> {
    measure(sizes, WORK, REPETITIONS)
}

/// [`particles`] with `work` particle-steps per repetition.
fn measure(sizes: &[usize], work: usize, repetitions: usize) -> Vec<BenchFigure> {
    let median_seconds = |f: &mut dyn FnMut()| median_seconds(repetitions, f);
    let mut out = Vec::new();
    for &n in sizes {
        let start = initial::seeded(n, 1);
        let steps = (work / n.max(1)).max(1) as u32;
        let work = (n as f64) * f64::from(steps);
        for set in sets() {
            let sim = Simulation::new(set, &SURVEY_EFFECTS);
            let mut ps = start.clone();
            let s = median_seconds(&mut || sim.run(black_box(&mut ps), SURVEY_DT, steps));
            out.push(figure(
                format!("particles/cpu/{set}/{n}"),
                work / s / 1e6,
                "Msteps/s",
            ));
            if n == sizes[0] {
                let mut ps = start.clone();
                let s =
                    median_seconds(&mut || sim.run_dynamic(black_box(&mut ps), SURVEY_DT, steps));
                out.push(figure(
                    format!("particles/cpu-dynamic/{set}/{n}"),
                    work / s / 1e6,
                    "Msteps/s",
                ));
            }
        }
        let sim = Simulation::new(EffectSet::COURSE, &SURVEY_EFFECTS);
        if n >= 1_000_000 {
            // The GPU's access pattern: every step streams the whole array in and out.
            let mut ps = start.clone();
            let s = median_seconds(&mut || {
                for _ in 0..steps {
                    sim.step(black_box(&mut ps), SURVEY_DT);
                }
            });
            let rate = work / s;
            let name = format!("particles/cpu/integrate+bounce/{n}/one-pass-per-step");
            out.push(figure(name.clone(), rate / 1e6, "Msteps/s"));
            out.push(figure(
                format!("{name}/bandwidth"),
                rate * 32.0 / 1e9,
                "GB/s",
            ));
        }
        let policy = Policy::lockstep(10);
        let mut gpu = start.clone();
        sim.run(&mut gpu, SURVEY_DT, 10);
        let s = median_seconds(&mut || {
            let reference = Reference::compute(&sim, &start, SURVEY_DT, 0, 10, &policy);
            black_box(compare(&reference, &gpu, &policy));
        });
        out.push(figure(
            format!("particles/policy/lockstep-check-10-steps/integrate+bounce/{n}"),
            s * 1e3,
            "ms",
        ));
    }
    out
}

/// The conditions figures were measured under: the build profile, the load average
/// (`/proc/loadavg`, where there is one) and the cores this process may use.
#[derive(Debug, Clone, PartialEq)]
pub struct Context {
    /// `"debug"` or `"release"` (whether debug assertions are compiled in).
    pub profile: &'static str,
    /// The 1, 5 and 15 minute load averages.
    pub load: Option<[f64; 3]>,
    /// `std::thread::available_parallelism`.
    pub cores: usize,
}

impl Context {
    /// The conditions now.
    pub fn now() -> Context {
        let load = std::fs::read_to_string("/proc/loadavg")
            .ok()
            .and_then(|text| {
                let mut fields = text.split_whitespace().map(|f| f.parse::<f64>().ok());
                Some([fields.next()??, fields.next()??, fields.next()??])
            });
        Context {
            profile: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            },
            load,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }

    /// `build release, load average 1.20 0.90 0.70 (1, 5, 15 min), 2 cores`.
    pub fn line(&self) -> String {
        let load = self.load.map_or("unknown".to_string(), |[a, b, c]| {
            format!("{a:.2} {b:.2} {c:.2} (1, 5, 15 min)")
        });
        let warning = if self.profile == "debug" {
            " (debug figures are not the product's: use --release)"
        } else {
            ""
        };
        format!(
            "build {}{warning}, load average {load}, {} cores",
            self.profile, self.cores
        )
    }

    /// The same as figures: `PREFIX/release-build` (1 or 0), `PREFIX/load-average/1min`,
    /// `.../5min`, `.../15min`, `PREFIX/cores`.
    pub fn figures(&self, prefix: &str) -> Vec<BenchFigure> {
        let mut out = vec![figure(
            format!("{prefix}/release-build"),
            if self.profile == "release" { 1.0 } else { 0.0 },
            "bool",
        )];
        if let Some(load) = self.load {
            for (value, span) in load.into_iter().zip(["1min", "5min", "15min"]) {
                out.push(figure(
                    format!("{prefix}/load-average/{span}"),
                    value,
                    "load",
                ));
            }
        }
        out.push(figure(
            format!("{prefix}/cores"),
            self.cores as f64,
            "cores",
        ));
        out
    }
}

/// How `harness bench` prints its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchFormat {
    /// An aligned table.
    Text,
    /// A JSON array of `{name, value, unit}`.
    Json,
}

/// What `harness bench` measures and how it prints.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// A JSON array of `{name, value, unit}` instead of a table.
    pub json: bool,
    /// Steps per GPU measurement.
    pub steps: u32,
    /// Whole-process runs per end-to-end figure (the median is reported).
    pub runs: usize,
    /// Submissions per batch-throughput figure.
    pub batch: usize,
    /// Only the CPU figures (SSIM, particles): no GPU, no child processes.
    pub cpu_only: bool,
    /// Only the GPU adapter's figures and the warm course (no cargo, no CPU SSIM).
    pub gpu_only: bool,
    /// Only the sandbox's figures (`sandbox/*`, bench/sandbox.rs).
    pub sandbox_only: bool,
    /// How scenes render (adapter, timeout).
    pub check: crate::grade::CheckOptions,
}

/// Runs every measurement, with progress on stderr, and prints the figures. An error if a
/// measurement could not run (the figures measured so far are still printed first); the
/// harness exits 2 for it.
pub fn run(options: &BenchOptions) -> anyhow::Result<()> {
    // image-compare parallelises with rayon; the figures are per core, like ours.
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    let quiet = options.check.quiet;
    let progress = |what: &str| {
        if !quiet {
            eprintln!("bench: {what}…");
        }
    };
    if options.sandbox_only {
        let figures = sandbox::figures(&progress)?;
        print(&figures, options.json);
        return Ok(());
    }
    // What a reader needs to judge the figures: the build and how busy the machine was.
    let context = Context::now();
    if !options.json {
        println!("# {}", context.line());
    }
    progress(&context.line());
    let mut figures = context.figures("context");
    let sizes = [10_000, 1_000_003];
    if !options.gpu_only {
        figures.extend(ssim::figures(&ssim::SIZES, 5, &progress));
        progress("CPU particle reference");
        figures.extend(particles(&sizes));
    }
    // The steps that run child processes on the adapter, in order; the first failure stops
    // them (the figures so far are still printed). `--gpu-only` keeps those that need no cargo.
    type Step<'a> = (bool, &'a dyn Fn() -> anyhow::Result<Vec<BenchFigure>>);
    let steps: [Step; 5] = [
        (true, &|| {
            gpu_particles(&sizes, options.steps, &options.check)
        }),
        (false, &|| sandbox::figures(&progress)),
        (false, &|| {
            end_to_end::check_figures(options.runs, &progress)
        }),
        (true, &|| {
            end_to_end::course_figures(options.runs, &progress)
        }),
        (false, &|| {
            end_to_end::batch_figures(options.batch, &progress)
        }),
    ];
    let mut failure = None;
    if !options.cpu_only {
        progress("ex5 solution's steps on the GPU adapter");
        for (_, step) in steps
            .iter()
            .filter(|(no_cargo, _)| *no_cargo || !options.gpu_only)
        {
            match step() {
                Ok(f) => figures.extend(f),
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            }
        }
    }
    figures.extend(Context::now().figures("context/at-end"));
    print(&figures, options.json);
    match failure {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Prints figures as a table, or as a JSON array of `{name, value, unit}`.
pub fn print(figures: &[BenchFigure], json: bool) {
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(figures).expect("figures serialize")
        );
        return;
    }
    let width = figures.iter().map(|f| f.name.len()).max().unwrap_or(0);
    for f in figures {
        println!("{:width$}  {:>10.3}  {}", f.name, f.value, f.unit);
    }
}

/// Lavapipe (or `--adapter`) GPU time per step of the ex5 solution's compute pass, for the same
/// particle counts as the CPU figures: the solution runs `steps` and `2 * steps` steps, and the
/// difference of the two runs' times, over `steps`, is the time per step without the set-up.
pub fn gpu_particles(
    sizes: &[usize],
    steps: u32,
    options: &crate::grade::CheckOptions,
) -> anyhow::Result<Vec<BenchFigure>> {
    use crate::course::{CompareMode, Course, SceneSpec, SimulationMode, SimulationSpec};
    let workspace = crate::workspace::Workspace::locate();
    let course = Course::load()?;
    let exercise = course.exercise("ex5")?;
    let solution =
        crate::submission::Submission::at(&workspace, &workspace.solutions().join("ex5"));
    // Built the way `check` builds it (`engine.rs`), once for every run timed below.
    let quiet = crate::grade::CheckOptions {
        quiet: true,
        ..options.clone()
    };
    let executable = crate::engine::prepare(&workspace, exercise, &solution, &quiet)?
        .executable
        .map_err(|stopped| anyhow::anyhow!("solutions/ex5 cannot be timed: {stopped}"))?;
    let scene = |count: usize, steps: u32| SceneSpec {
        name: format!("bench-{count}-{steps}"),
        width: 64,
        height: 64,
        time: 0.0,
        points: 0.0,
        compare: CompareMode::Points,
        tolerance: None,
        min_ssim: None,
        bonus: false,
        variant: None,
        outputs: Vec::new(),
        chain: Vec::new(),
        stage_points: 0.0,
        output_points: 0.0,
        chained_only: false,
        hidden: false,
        simulation: Some(SimulationSpec {
            particles: count as u32,
            seed: 1,
            case: crate::particles::initial::InitialCase::Random,
            dt: SURVEY_DT,
            steps,
            effects: vec![EffectName::Integrate, EffectName::Bounce],
            mode: SimulationMode::EndOfRun,
            every: None,
            points: 0.0,
        }),
    };
    // The adapter names the figures: `particles/gpu-lavapipe/...` here, `gpu-nvidia` on a GPU.
    let adapter = match &options.adapter {
        headless::AdapterChoice::Lavapipe => "lavapipe".to_string(),
        headless::AdapterChoice::Named(part) => part
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect(),
    };
    let mut figures = Vec::new();
    for &count in sizes {
        let seconds = |n: u32| -> anyhow::Result<f64> {
            let scenes = [scene(count, n)];
            let runs: Vec<f64> = (0..3)
                .map(|_| {
                    let rendered = executable.run(&workspace, exercise, &scenes, options)?;
                    // A run that stopped early would time nothing.
                    if let Some(failed) = rendered.first_failure(&scenes) {
                        anyhow::bail!("solutions/ex5 cannot be timed: {failed}");
                    }
                    Ok(rendered.duration.as_secs_f64())
                })
                .collect::<anyhow::Result<_>>()?;
            Ok(median(runs))
        };
        let (short, long) = (seconds(steps)?, seconds(2 * steps)?);
        // The step time is the difference of two whole runs. On a fast GPU (an H100: about
        // 0.05 ms a step, mostly the submit) it can be within the runs' noise; then there is
        // no figure to print, only the advice to time more steps.
        if long <= short {
            eprintln!(
                "bench: {count} particles: {} steps took no longer than {steps} ({:.1} ms \
                 against {:.1} ms), so a step's time is below what this measures; run with \
                 --steps {} or more for it",
                2 * steps,
                long * 1e3,
                short * 1e3,
                steps * 10
            );
            continue;
        }
        let per_step = (long - short) / steps as f64;
        figures.push(BenchFigure {
            name: format!("particles/gpu-{adapter}/integrate+bounce/{count}"),
            value: count as f64 / per_step / 1e6,
            unit: "Msteps/s".into(),
        });
        figures.push(BenchFigure {
            name: format!("particles/gpu-{adapter}/step-time/{count}"),
            value: per_step * 1e3,
            unit: "ms".into(),
        });
    }
    Ok(figures)
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(|a, b| a.total_cmp(b));
    values[values.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_name_every_set_and_size_and_print_as_json() {
        // Little work per figure: a debug build runs this.
        let figures = measure(&[1_000], 20_000, 1);
        assert!(figures
            .iter()
            .any(|f| f.name == "particles/cpu/integrate+bounce/1000" && f.value > 0.0));
        assert!(figures
            .iter()
            .any(|f| f.name == "particles/cpu/integrate+bounce+gravity+drag+attractor/1000"));
        let json = serde_json::to_value(&figures).unwrap();
        assert_eq!(json[0]["unit"], "Msteps/s");
    }

    #[test]
    fn context_names_the_build_and_the_load() {
        let context = Context::now();
        assert!(context.line().starts_with("build "), "{}", context.line());
        assert!(context.line().contains("load average"));
        let figures = context.figures("context");
        assert_eq!(figures[0].name, "context/release-build");
        assert!(figures
            .iter()
            .any(|f| f.name == "context/cores" && f.value >= 1.0));
    }

    #[test]
    fn the_bench_pair_differs_a_little() {
        let (a, b) = ssim::pair(64);
        let s = crate::metric::ssim::ssim_rgb(&a, &b).unwrap().score();
        assert!(s > 0.5 && s < 1.0, "{s}");
    }
}
