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
    /// Refuse (exit 2) to run a submission where the kernel cannot sandbox it (no Landlock);
    /// also `KATA_REQUIRE_SANDBOX=1`.
    #[arg(long)]
    require_sandbox: bool,
}

impl RenderArgs {
    fn options(&self) -> CheckOptions {
        harness::sandbox::require(self.require_sandbox);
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

/// What to show besides the text report.
#[derive(clap::Args, Clone)]
struct ViewArgs {
    /// Also write one HTML page per exercise under target/kata/page/ (the report with your
    /// images beside the expected ones and the difference) and print its path.
    #[arg(long)]
    page: bool,
    /// In a terminal that shows images (kitty, iTerm2, WezTerm, Ghostty), print thumbnails
    /// of yours and the expected image under each failed scene.
    #[arg(long)]
    preview: bool,
}

impl ViewArgs {
    fn view(&self) -> harness::page::View {
        harness::page::View {
            page: self.page,
            preview: self.preview,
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
        view: ViewArgs,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// List the exercises with their status.
    List,
    /// Render the solutions and, after showing what would change, write them as references
    /// (instructors).
    Bless {
        /// Exercise ids.
        #[arg(required = true)]
        exercises: Vec<String>,
        /// Write the references without asking (otherwise: ask on a terminal, refuse elsewhere).
        #[arg(long)]
        yes: bool,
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
    /// Print benchmark figures: canonical SSIM beside image-compare, the CPU particle reference
    /// per effect set beside the GPU time of the ex5 solution's steps, whole-process `check ex2`
    /// after a WGSL and a Rust edit, batch throughput (build with --release for representative
    /// figures).
    Bench {
        /// Output format.
        #[arg(long, value_enum, default_value = "text")]
        format: commands::bench::BenchFormat,
        /// The same as --format json.
        #[arg(long)]
        json: bool,
        /// Steps per GPU measurement.
        #[arg(long, default_value_t = 200)]
        steps: u32,
        /// Whole-process runs per end-to-end figure (the median is printed).
        #[arg(long, default_value_t = 5)]
        runs: usize,
        /// Submissions per batch-throughput figure.
        #[arg(long, default_value_t = 4)]
        batch: usize,
        /// Only the CPU figures (SSIM, particle reference): no GPU, no child processes.
        #[arg(long)]
        cpu_only: bool,
        /// Only the figures of the GPU adapter and the warm course: the ex5 solution's steps,
        /// `check/ex5/solution` and `check/all`. Needs no cargo once the solutions are built,
        /// so it runs on a machine that has only the binaries (a real GPU's, with --adapter).
        #[arg(long, conflicts_with = "cpu_only")]
        gpu_only: bool,
        /// Only the sandbox's cost per child (sandbox/*).
        #[arg(long)]
        sandbox_only: bool,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Measure what accuracy costs in time (image metric, render resolution, particle check)
    /// on the course's fixtures and write docs/tradeoff.md with a plot, docs/tradeoff.svg.
    Tradeoff {
        /// Folder for tradeoff.md and tradeoff.svg (default: the workspace's docs/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Repetitions of each metric over the samples.
        #[arg(long, default_value_t = 3)]
        repetitions: usize,
        /// Leave out the render-resolution knob.
        #[arg(long)]
        skip_resolution: bool,
        /// Leave out the particle-check knob.
        #[arg(long)]
        skip_particles: bool,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Write an HTML report of a submission beside the solution and the references: images,
    /// heatmaps, metrics, buffer differences and the source diff (instructors).
    Diff {
        /// Exercise id, e.g. ex2.
        exercise: String,
        /// The folder to compare (default: exercises/EX).
        #[arg(long, value_name = "DIR")]
        submission: Option<PathBuf>,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Instructor tools for the course itself: `dev check` grades the course, `dev mark` puts
    /// solution markers where a stub differs from its solution.
    Dev {
        #[command(subcommand)]
        command: DevCommand,
    },
    /// Show the exercise's hints one at a time: each run adds the next.
    Hint {
        /// Exercise id, e.g. ex2.
        exercise: String,
        /// Forget the hints shown so far and start from the first.
        #[arg(long)]
        reset: bool,
    },
    /// Grade the current exercise on every save, moving on to the next when it passes; progress
    /// is kept in .kata-state.json (or KATA_STATE).
    Watch {
        /// Start at this exercise instead of where you left off.
        exercise: Option<String>,
        /// Grade the current exercise once and exit (saying which comes next if it passes).
        #[arg(long)]
        once: bool,
        /// Stop after this many gradings.
        #[arg(long, value_name = "N")]
        max_iterations: Option<usize>,
        /// The folder holding one folder per exercise (default: exercises/).
        #[arg(long, value_name = "DIR")]
        exercises_dir: Option<PathBuf>,
        /// Milliseconds between looks at the files.
        #[arg(long, default_value_t = 300)]
        interval_ms: u64,
        #[command(flatten)]
        view: ViewArgs,
        /// Serve the live page over HTTP (127.0.0.1:8717, or --serve=ADDR), for a browser
        /// outside the container or Codespace; implies --page.
        #[arg(long, value_name = "ADDR", num_args = 0..=1, require_equals = true,
              default_missing_value = harness::commands::serve::DEFAULT_ADDRESS)]
        serve: Option<String>,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Write an edition of the course: `publish student OUT` (a repository for students, without
    /// solutions) or `publish gradescope OUT.zip` (a Gradescope autograder, with them).
    Publish {
        #[command(subcommand)]
        edition: commands::publish::PublishCommand,
    },
    /// Grade every exercise found in a submission folder (`exercises/EX` or `EX`) as one report:
    /// what the Gradescope autograder's run_autograder runs.
    Autograde {
        /// The submission folder (Gradescope's /autograder/submission).
        submission: PathBuf,
        /// The autograder's settings (hidden seed, exercises), as `publish gradescope` writes.
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value = "gradescope")]
        format: Format,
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

/// `harness dev …`.
#[derive(Subcommand)]
enum DevCommand {
    /// Grade the course: layout, references and manifest, stub/solution drift, TODO markers,
    /// hints, every stub fails and every solution passes.
    Check {
        /// Only the checks that read files (no builds, no renders).
        #[arg(long)]
        no_grading: bool,
        /// Leave out the student edition's group (publish, cargo check, grade a stub there).
        #[arg(long)]
        no_edition: bool,
        #[command(flatten)]
        render: RenderArgs,
    },
    /// Rewrite reference/manifest.json in the current format (after a harness upgrade that
    /// moved its keys), keeping every reference; nothing is re-rendered.
    Migrate,
    /// Insert `// kata:solution begin/end` markers into solutions where their stubs differ.
    Mark {
        /// Exercise ids.
        #[arg(required = true)]
        exercises: Vec<String>,
        /// Write the markers (without it, only show what would change).
        #[arg(long)]
        yes: bool,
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
            let what = harness::grade::panic_text(payload.as_ref());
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
            view,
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
            commands::check::run(&exercises, &source, format, &render.options(), view.view())
        }
        Command::List => commands::list::run(),
        Command::Bless {
            exercises,
            yes,
            render,
        } => commands::bless::run(&exercises, &render.options(), yes),
        Command::Diff {
            exercise,
            submission,
            render,
        } => commands::diff::run(&exercise, submission.as_deref(), &render.options()),
        Command::Dev { command } => match command {
            DevCommand::Check {
                no_grading,
                no_edition,
                render,
            } => commands::dev::run_check(&render.options(), !no_grading, !no_edition),
            DevCommand::Mark { exercises, yes } => commands::dev::mark::run(&exercises, yes),
            DevCommand::Migrate => commands::dev::migrate(),
        },
        Command::Hint { exercise, reset } => commands::hint::run(&exercise, reset),
        Command::Watch {
            exercise,
            once,
            max_iterations,
            exercises_dir,
            interval_ms,
            view,
            serve,
            render,
        } => commands::watch::run(&commands::watch::WatchOptions {
            exercise,
            exercises_dir,
            max_iterations,
            once,
            interval: Duration::from_millis(interval_ms),
            check: render.options(),
            view: view.view(),
            serve,
        }),
        Command::Publish { edition } => commands::publish::run(&edition),
        Command::Autograde {
            submission,
            config,
            format,
            render,
        } => commands::publish::autograde::run(
            &submission,
            config.as_deref(),
            format,
            &render.options(),
        ),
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
        Command::Tradeoff {
            out,
            repetitions,
            skip_resolution,
            skip_particles,
            render,
        } => commands::tradeoff::run(&commands::tradeoff::TradeoffOptions {
            out_dir: out,
            repetitions,
            skip_resolution,
            skip_particles,
            check: render.options(),
        }),
        Command::Bench {
            format,
            json,
            steps,
            runs,
            batch,
            cpu_only,
            gpu_only,
            sandbox_only,
            render,
        } => commands::bench::run(&commands::bench::BenchOptions {
            json: json || format == commands::bench::BenchFormat::Json,
            steps,
            runs: runs.max(1),
            batch: batch.max(1),
            cpu_only,
            gpu_only,
            sandbox_only,
            check: render.options(),
        }),
    }
}
