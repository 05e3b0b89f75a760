//! The shader-kata grader CLI: `cargo run -p harness -- check ex2`.

use clap::{Parser, Subcommand};
use harness::commands::{self, check::Source};
use harness::grade::CheckOptions;
use harness::render::Format;
use headless::AdapterChoice;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Grades shader-kata exercises: validates the WGSL, builds and runs the Rust offscreen on
/// lavapipe, and compares each scene with its reference.
///
/// Exit status: 0 passed, 1 not passed, 2 the harness itself could not grade.
#[derive(Parser)]
#[command(name = "harness", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Options that choose where and how scenes render.
#[derive(clap::Args, Clone)]
struct RenderArgs {
    /// Vulkan adapter: `lavapipe` (the default, what references are made on) or part of another
    /// adapter's name, e.g. `nvidia`.
    #[arg(long, env = "KATA_ADAPTER", default_value = "lavapipe")]
    adapter: String,
    /// Seconds the submission's process may run for all its scenes.
    #[arg(long, default_value_t = 60)]
    timeout: u64,
    /// No progress lines on stderr.
    #[arg(long, short)]
    quiet: bool,
    /// Also grade hidden variants derived from this seed (other sizes and times), against the
    /// solution rendered on the fly.
    #[arg(long, env = harness::hidden::SEED_ENV, value_name = "S")]
    hidden_seed: Option<u64>,
    /// MiB of heap the submission's process may use (RLIMIT_DATA); past it the allocation
    /// fails and the report names the limit.
    #[arg(long, value_name = "MIB", default_value_t = harness::contain::DEFAULT_MEMORY >> 20)]
    memory_limit: u64,
}

impl RenderArgs {
    fn options(&self) -> CheckOptions {
        CheckOptions {
            adapter: AdapterChoice::parse(&self.adapter),
            timeout: Duration::from_secs(self.timeout),
            quiet: self.quiet,
            hidden_seed: self.hidden_seed,
            limits: harness::contain::Limits {
                memory: self.memory_limit << 20,
                ..Default::default()
            },
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// Grade an exercise (yours under exercises/, the solution, or any folder).
    Check {
        /// Exercise id, e.g. ex2.
        #[arg(required_unless_present = "all")]
        exercise: Option<String>,
        /// Grade every exercise in course order.
        #[arg(long, conflicts_with = "exercise")]
        all: bool,
        /// Grade solutions/EX instead of exercises/EX.
        #[arg(long, conflicts_with = "submission")]
        solution: bool,
        /// Grade this folder, laid out like exercises/EX (src/main.rs and the shaders).
        #[arg(long, value_name = "DIR", conflicts_with = "all")]
        submission: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// List the exercises with their status.
    List,
    /// Render the solutions and write them as references (instructors).
    Bless {
        /// Exercise ids.
        #[arg(required = true)]
        exercises: Vec<String>,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Grade many submission folders of one exercise (a class): bounded workers, progress, and
    /// a summary (summary.csv, summary.json, reports/) in --summary.
    Grade {
        /// Exercise id, e.g. ex2.
        exercise: String,
        /// Submission folders, each laid out like exercises/EX.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Submissions graded at once (default: the machine's cores).
        #[arg(long, short)]
        jobs: Option<usize>,
        /// Grade only part i of n of the (sorted) folders, for a CI matrix.
        #[arg(long, value_name = "I/N")]
        shard: Option<commands::batch::Shard>,
        /// Where the summary goes.
        #[arg(long, value_name = "DIR", default_value = "target/kata/grade")]
        summary: PathBuf,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Combine the summary.json files of several shards into one summary.
    Merge {
        /// The shards' summary.json files.
        #[arg(required = true)]
        summaries: Vec<PathBuf>,
        /// Where the merged summary goes.
        #[arg(long, value_name = "DIR", default_value = "target/kata/grade")]
        summary: PathBuf,
    },
    /// Print benchmark figures: the CPU particle reference per effect set, beside the GPU time of
    /// the ex5 solution's steps (build with --release for representative figures).
    Bench {
        /// Print a JSON array of {name, value, unit}.
        #[arg(long)]
        json: bool,
        /// Steps per GPU measurement.
        #[arg(long, default_value_t = 200)]
        steps: u32,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Print the grader's SSIM between two images.
    Compare {
        /// First image (PNG).
        a: PathBuf,
        /// Second image (PNG).
        b: PathBuf,
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: Format,
    },
}

fn main() -> ExitCode {
    // A panic in the harness is a bug, but it must still end in a report and exit code 2, never
    // in a bare backtrace that CI would misread.
    // `harness __contain ...`: the runner's launcher for a submission (contain.rs).
    if let Some(code) = harness::contain::launch_from_args() {
        return code;
    }
    let format = format_of_args();
    match std::panic::catch_unwind(run) {
        Ok(code) => code,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            commands::harness_failure(
                &anyhow::anyhow!(
                    "the harness crashed ({what}); this is a bug in the grader, not in the \
                     submission: please report it with the command you ran"
                ),
                format,
            )
        }
    }
}

/// The `--format` of the command line, read without clap (for reporting a crash in it).
fn format_of_args() -> Format {
    let args: Vec<String> = std::env::args().collect();
    let value = args
        .iter()
        .position(|a| a == "--format")
        .and_then(|i| args.get(i + 1).cloned())
        .or_else(|| {
            args.iter()
                .find_map(|a| a.strip_prefix("--format=").map(str::to_string))
        });
    value
        .and_then(|v| <Format as clap::ValueEnum>::from_str(&v, true).ok())
        .unwrap_or(Format::Text)
}

fn run() -> ExitCode {
    // Mesa's device-select layer prints two harmless warnings when XDG_RUNTIME_DIR is unset
    // (CI, containers); the harness opens Vulkan itself to check for an adapter.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    let cli = Cli::parse();
    match cli.command {
        Command::Check {
            exercise,
            all,
            solution,
            submission,
            format,
            render,
        } => {
            let exercises = if all {
                match harness::course::Course::load() {
                    Ok(c) => c.exercises.iter().map(|e| e.id.clone()).collect(),
                    Err(e) => return commands::harness_failure(&e, format),
                }
            } else {
                vec![exercise.expect("clap requires it")]
            };
            let source = match (solution, submission) {
                (true, _) => Source::Solution,
                (false, Some(dir)) => Source::Folder(dir),
                (false, None) => Source::Exercise,
            };
            commands::check::run(&exercises, &source, format, &render.options())
        }
        Command::List => commands::list::run(),
        Command::Bless { exercises, render } => commands::bless::run(&exercises, &render.options()),
        Command::Compare { a, b, format } => commands::compare::run(&a, &b, format),
        Command::Grade {
            exercise,
            dirs,
            jobs,
            shard,
            summary,
            render,
        } => commands::batch::run(commands::batch::Batch {
            exercise,
            dirs,
            jobs: jobs
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
            shard,
            summary_dir: summary,
            check: render.options(),
        }),
        Command::Merge { summaries, summary } => commands::batch::merge(&summaries, &summary),
        Command::Bench {
            json,
            steps,
            render,
        } => {
            let sizes = [10_000, 1_000_003];
            eprintln!("measuring the CPU reference…");
            let mut figures = commands::bench::particles(&sizes);
            eprintln!("measuring the ex5 solution on the GPU adapter…");
            match commands::bench::gpu_particles(&sizes, steps, &render.options()) {
                Ok(gpu) => figures.extend(gpu),
                Err(e) => return commands::harness_failure(&e, Format::Text),
            }
            commands::bench::print(&figures, json);
            ExitCode::SUCCESS
        }
    }
}
