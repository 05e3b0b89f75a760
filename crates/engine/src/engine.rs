//! One build-and-run path: read a submission's files, check its WGSL, build its Rust and run the
//! executable on some scenes. `check` (and so `batch`, `watch`, `autograde`, `dev`), the hidden
//! variants, `bless`, `diff`, `tradeoff` and `bench` all take it, so a submission that stops at
//! a stage stops there for the same reason, said in the same words, whichever command met it.
//!
//! What a stage failure means is said once, in [`Stopped`]: the stage it stopped at (which the
//! plan's "Not run: …" reasons follow, `plan.rs`), a one-line message in the course's words for
//! the commands that print it (`diff`, `bless`), and the gate check the report shows. A run that
//! went wrong (a panic, a crash, a timeout, the sandbox's refusal, a wgpu error) is not a stage
//! failure: it is per scene, since the scenes before a crash still rendered, and each failed
//! scene carries the check that says why ([`crate::run::SceneImage`]); [`SceneFailed`] is that
//! check for the commands that need every scene (`bless`, hidden variants, `bench`).
//!
//! What each command does with the outcome stays its own: `check` grades it, `bless` writes
//! references, `diff` the HTML, `tradeoff` turns its knobs, `bench` times it.

use crate::cargo_build;
use crate::check_id::CheckId;
use crate::course::{ExerciseSpec, SceneSpec};
use crate::diagnostic::{Diagnostic, Severity};
use crate::gates;
use crate::plan::Stage;
use crate::report::{CheckResult, Verdict};
use crate::run::{self, CheckOptions, Rendered, SceneOutput};
use crate::submission::{SourceFile, Submission};
use crate::workspace::Workspace;
use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// Why a submission's scenes were not run: the first stage that stopped it.
#[derive(Debug, Clone)]
pub enum Stopped {
    /// A file the exercise needs is missing, unreadable, a link or too big.
    FilesMissing {
        /// The files check's message ("src/main.rs is missing.").
        message: String,
        /// One per file.
        diagnostics: Vec<Diagnostic>,
    },
    /// A shader check the run needs failed: the file is not valid WGSL, lacks an entry point the
    /// course's Rust uses, or (Exercise 5) does not guard its index with `arrayLength`.
    Shader {
        /// Which of those.
        gate: ShaderGate,
        /// The shader, as the course names it (`shader.wgsl`).
        file: String,
        /// The failed check's message, with the first error's position.
        message: String,
        /// The reason the scenes give for not running (from `gates::shader_checks`).
        not_run: String,
        /// The errors, drawn.
        diagnostics: Vec<Diagnostic>,
    },
    /// cargo produced no executable.
    BuildFailed {
        /// The build check's message (the first compiler error and where it is).
        message: String,
        /// rustc's diagnostics, errors first.
        diagnostics: Vec<Diagnostic>,
    },
}

/// The shader checks that keep the scenes from running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaderGate {
    /// `wgsl:FILE`.
    Invalid,
    /// `entry-points:FILE`.
    EntryPointMissing,
    /// `bounds:FILE`.
    LengthGuardMissing,
}

/// The reason every later stage gives when a stage stopped at files.
const FILES_MISSING: &str = "Not run: files are missing (see above).";
/// The reason the scenes give when the build failed.
const BUILD_FAILED: &str = "Not run: the Rust code does not build (see above).";

impl Stopped {
    /// The stage it stopped at; the plan's checks of every later stage are not run.
    pub fn stage(&self) -> Stage {
        match self {
            Stopped::FilesMissing { .. } => Stage::Files,
            Stopped::Shader { .. } => Stage::Shaders,
            Stopped::BuildFailed { .. } => Stage::Build,
        }
    }

    /// What a planned check of a later stage says in the report, pointing at the gate above it.
    pub fn not_run(&self) -> String {
        match self {
            Stopped::FilesMissing { .. } => FILES_MISSING.to_string(),
            Stopped::Shader { not_run, .. } => not_run.clone(),
            Stopped::BuildFailed { .. } => BUILD_FAILED.to_string(),
        }
    }

    /// The diagnostics behind it, errors first.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            Stopped::FilesMissing { diagnostics, .. }
            | Stopped::Shader { diagnostics, .. }
            | Stopped::BuildFailed { diagnostics, .. } => diagnostics,
        }
    }

    /// The first failed gate among the checks the stages filled, in stage order. `blocking` is
    /// `gates::shader_checks`'s reason, which names the first shader check that stops the run:
    /// it is the first failed `wgsl:`, `entry-points:` or `bounds:` check, since they are filled
    /// in that order and an interface mismatch never stops the run.
    fn first(checks: &[CheckResult], blocking: Option<String>) -> Option<Stopped> {
        let failed = |c: &&CheckResult| c.verdict == Verdict::Fail;
        if let Some(files) = checks
            .iter()
            .filter(failed)
            .find(|c| c.name == CheckId::Files)
        {
            return Some(Stopped::FilesMissing {
                message: files.message.clone(),
                diagnostics: files.diagnostics.clone(),
            });
        }
        if let Some(not_run) = blocking {
            let shader = checks.iter().filter(failed).find_map(|c| {
                let (gate, file) = match &c.name {
                    CheckId::Wgsl(f) => (ShaderGate::Invalid, f),
                    CheckId::EntryPoints(f) => (ShaderGate::EntryPointMissing, f),
                    CheckId::Bounds(f) => (ShaderGate::LengthGuardMissing, f),
                    _ => return None,
                };
                Some((gate, file.clone(), c))
            });
            // shader_checks gives a reason only with a failed gate; should that ever change, the
            // scenes still say its reason.
            let (gate, file, message, diagnostics) = match shader {
                Some((gate, file, c)) => (gate, file, c.message.clone(), c.diagnostics.clone()),
                None => (
                    ShaderGate::Invalid,
                    String::new(),
                    not_run.clone(),
                    Vec::new(),
                ),
            };
            return Some(Stopped::Shader {
                gate,
                file,
                message,
                not_run,
                diagnostics,
            });
        }
        checks
            .iter()
            .filter(failed)
            .find(|c| c.name == CheckId::Build)
            .map(|build| Stopped::BuildFailed {
                message: build.message.clone(),
                diagnostics: build.diagnostics.clone(),
            })
    }
}

/// One line in the course's words: the message of the check that stopped it. With `{:#}`, the
/// first error drawn codespan-style follows (for an instructor at a terminal: `bless`).
impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stopped::FilesMissing { message, .. } | Stopped::BuildFailed { message, .. } => {
                write!(f, "{message}")?
            }
            Stopped::Shader {
                gate,
                file,
                message,
                ..
            } => {
                let what = match gate {
                    ShaderGate::Invalid => "is not valid WGSL",
                    ShaderGate::EntryPointMissing => "lacks an entry point the course's Rust uses",
                    ShaderGate::LengthGuardMissing => {
                        "does not return early past the array's end (arrayLength)"
                    }
                };
                write!(f, "{file} {what}: {message}")?
            }
        }
        if f.alternate() {
            let first = self
                .diagnostics()
                .iter()
                .find(|d| d.severity == Severity::Error);
            if let Some(d) = first.filter(|d| !d.rendered.is_empty()) {
                write!(f, "\n{}", d.rendered.trim_end())?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for Stopped {}

/// What a planned check says when no stage filled it: the stopping stage's reason for the
/// stages after it.
pub fn not_run(stopped: Option<&Stopped>, stage: Stage) -> String {
    match stopped {
        Some(stopped) if stage > stopped.stage() => stopped.not_run(),
        _ => "Not run.".to_string(),
    }
}

/// A built submission, ready to run on any scenes (`tradeoff` and `bench` run one build many
/// times).
#[derive(Debug, Clone)]
pub struct Executable {
    binary: PathBuf,
    submission: Submission,
    label: String,
}

impl Executable {
    /// Runs it on `scenes` of the exercise, in a sandboxed child process (`run::run_scenes`).
    /// An `Err` is the harness's own failure (the child could not open the GPU, a reference is
    /// missing); what the submission did wrong is in each scene's outcome.
    pub fn run(
        &self,
        workspace: &Workspace,
        exercise: &ExerciseSpec,
        scenes: &[SceneSpec],
        options: &CheckOptions,
    ) -> anyhow::Result<Rendered> {
        run::run_scenes(
            workspace,
            exercise,
            &self.submission,
            &self.binary,
            &self.label,
            scenes,
            options,
        )
    }

    /// The folder name of the submission's outputs ([`run::output_label`]).
    pub fn label(&self) -> &str {
        &self.label
    }
}

/// A submission after the files, shaders and build stages.
pub struct Prepared {
    /// The checks the stages filled in, in plan order: `files`, each shader's, `build`.
    pub checks: Vec<CheckResult>,
    /// The files read (the source clues of `compare/clues.rs` read them).
    pub files: Vec<SourceFile>,
    /// How long cargo took (zero when the executable was reused, or nothing was built).
    pub build_time: Duration,
    /// The executable, or the first stage that stopped the run.
    pub executable: Result<Executable, Stopped>,
}

/// Reads, checks and builds a submission. A build is attempted even when a shader check
/// failed, so a student sees both kinds of error at once; missing files stop everything. An
/// `Err` is the harness's own failure (cargo missing, the stage not writable).
pub fn prepare(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
    options: &CheckOptions,
) -> anyhow::Result<Prepared> {
    let (files, missing) = submission.read(exercise);
    let files_ok = missing.is_empty();
    let mut checks = vec![gates::files_check(exercise, submission, missing)];
    let mut blocking = None;
    let mut build_time = Duration::ZERO;
    let mut binary = None;
    if files_ok {
        blocking = gates::shader_checks(exercise, &files, &mut checks);
        let outcome =
            cargo_build::build(workspace, &exercise.id, submission, &files, options.quiet)?;
        build_time = outcome.duration;
        checks.push(gates::build_check(&outcome));
        binary = outcome.binary;
    }
    let executable = match (Stopped::first(&checks, blocking), binary) {
        (Some(stopped), _) => Err(stopped),
        (None, Some(binary)) => Ok(Executable {
            binary,
            submission: submission.clone(),
            label: run::output_label(workspace, exercise, submission),
        }),
        // cargo reported success without an executable: the build check failed, so this is
        // unreachable; said as a build failure rather than a panic.
        (None, None) => Err(Stopped::BuildFailed {
            message: "cargo build produced no executable.".to_string(),
            diagnostics: Vec::new(),
        }),
    };
    Ok(Prepared {
        checks,
        files,
        build_time,
        executable,
    })
}

/// [`prepare`], then runs the executable on `scenes`: the built submission's outcome per scene,
/// or the stage that stopped it. For commands that need the renders, not the gate checks.
pub fn render(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
    scenes: &[SceneSpec],
    options: &CheckOptions,
) -> anyhow::Result<Result<Rendered, Stopped>> {
    match prepare(workspace, exercise, submission, options)?.executable {
        Ok(executable) => executable.run(workspace, exercise, scenes, options).map(Ok),
        Err(stopped) => Ok(Err(stopped)),
    }
}

/// A scene that did not render, for the commands that need every scene: its failed check says
/// why (a panic, a crash, a timeout, the sandbox's refusal, a wgpu error), in the words the
/// report uses.
#[derive(Debug, Clone)]
pub struct SceneFailed {
    /// The scene's name.
    pub scene: String,
    /// Its size.
    pub size: (u32, u32),
    /// The failed scene check, with its diagnosis.
    pub check: Box<CheckResult>,
}

impl fmt::Display for SceneFailed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (width, height) = self.size;
        write!(
            f,
            "scene {} ({width}x{height}) did not render: {}",
            self.scene, self.check.message
        )
    }
}

impl std::error::Error for SceneFailed {}

impl Rendered {
    /// The first scene that did not render, if any.
    pub fn first_failure(&self, scenes: &[SceneSpec]) -> Option<SceneFailed> {
        scenes
            .iter()
            .zip(&self.images)
            .find_map(|(scene, image)| image.as_ref().err().map(|check| failed(scene, check)))
    }

    /// Every scene's output, or the first scene that did not render.
    pub fn every_scene(self, scenes: &[SceneSpec]) -> Result<Vec<SceneOutput>, SceneFailed> {
        scenes
            .iter()
            .zip(self.images)
            .map(|(scene, image)| image.map_err(|check| failed(scene, &check)))
            .collect()
    }
}

fn failed(scene: &SceneSpec, check: &CheckResult) -> SceneFailed {
    SceneFailed {
        scene: scene.name.clone(),
        size: (scene.width, scene.height),
        check: Box::new(check.clone()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::course::Course;
    use crate::plan;
    use headless::AdapterChoice;

    fn wgsl_error() -> Diagnostic {
        let mut d =
            Diagnostic::error("expected `;`, found `}`").at("shader.wgsl", Some(3), Some(9));
        d.rendered = "error: expected `;`\n  ┌─ shader.wgsl:3:9".into();
        d
    }

    #[test]
    fn the_first_failed_gate_in_stage_order_stops_the_run() {
        let passed = |c: CheckResult| c.pass("ok");
        // Nothing failed: nothing stops.
        let fine = vec![
            passed(plan::files()),
            passed(plan::wgsl("shader.wgsl")),
            passed(plan::build()),
        ];
        assert!(Stopped::first(&fine, None).is_none());

        // An interface mismatch never stops the run; a build failure does.
        let built_badly = vec![
            passed(plan::files()),
            passed(plan::wgsl("shader.wgsl")),
            plan::interface("shader.wgsl").fail("mismatch"),
            plan::build().fail("The Rust code does not compile: 1 error(s)."),
        ];
        let stopped = Stopped::first(&built_badly, None).unwrap();
        assert!(
            matches!(stopped, Stopped::BuildFailed { .. }),
            "{stopped:?}"
        );
        assert_eq!(stopped.stage(), Stage::Build);
        assert_eq!(
            stopped.to_string(),
            "The Rust code does not compile: 1 error(s)."
        );

        // A shader gate comes before the build, and names its gate and file.
        let mut entry = plan::entry_points("shader.wgsl").fail("No entry point `vs_main`.");
        entry.diagnostics = vec![wgsl_error()];
        let both = vec![
            passed(plan::files()),
            passed(plan::wgsl("shader.wgsl")),
            entry,
            plan::build().fail("The Rust code does not compile: 1 error(s)."),
        ];
        let why = "Not run: shader.wgsl lacks an entry point the course's Rust uses (above); add it first.";
        let stopped = Stopped::first(&both, Some(why.into())).unwrap();
        let Stopped::Shader { gate, file, .. } = &stopped else {
            panic!("{stopped:?}");
        };
        assert_eq!(
            (*gate, file.as_str()),
            (ShaderGate::EntryPointMissing, "shader.wgsl")
        );
        assert_eq!(stopped.not_run(), why);
        assert_eq!(
            stopped.to_string(),
            "shader.wgsl lacks an entry point the course's Rust uses: No entry point `vs_main`."
        );
        // The alternate form draws the first error under the line.
        assert!(format!("{stopped:#}").ends_with("┌─ shader.wgsl:3:9"));

        // Missing files stop everything, whatever else failed.
        let missing = vec![plan::files().fail("src/main.rs is missing.")];
        let stopped = Stopped::first(&missing, None).unwrap();
        assert_eq!(stopped.stage(), Stage::Files);
        assert_eq!(stopped.to_string(), "src/main.rs is missing.");
    }

    #[test]
    fn a_stopped_stage_gives_its_reason_to_every_later_stage_only() {
        let files = Stopped::FilesMissing {
            message: "src/main.rs is missing.".into(),
            diagnostics: Vec::new(),
        };
        for stage in [Stage::Shaders, Stage::Build, Stage::Scenes] {
            assert_eq!(not_run(Some(&files), stage), FILES_MISSING);
        }
        let build = Stopped::BuildFailed {
            message: "The Rust code does not compile.".into(),
            diagnostics: Vec::new(),
        };
        assert_eq!(not_run(Some(&build), Stage::Scenes), BUILD_FAILED);
        // The stage that stopped filled its own checks; an earlier one is not its to explain.
        assert_eq!(not_run(Some(&build), Stage::Build), "Not run.");
        assert_eq!(not_run(Some(&build), Stage::Shaders), "Not run.");
        assert_eq!(not_run(None, Stage::Scenes), "Not run.");
    }

    #[test]
    fn a_scene_that_did_not_render_is_named_with_its_checks_words() {
        let course = Course::load().unwrap();
        let ex3 = course.exercise("ex3").unwrap();
        let scenes = &ex3.scenes[..2];
        let output = SceneOutput {
            image: image::RgbaImage::new(1, 1),
            outputs: Default::default(),
        };
        let crashed =
            plan::scene_image(&scenes[1]).fail("Your program exited before this scene finished.");
        let rendered = Rendered {
            adapter: None,
            images: vec![Ok(output.clone()), Err(Box::new(crashed))],
            partial_outputs: vec![Default::default(); 2],
            duration: Duration::ZERO,
        };
        let failed = rendered.first_failure(scenes).unwrap();
        assert_eq!(failed.scene, scenes[1].name);
        assert_eq!(
            failed.to_string(),
            format!(
                "scene {} ({}x{}) did not render: Your program exited before this scene finished.",
                scenes[1].name, scenes[1].width, scenes[1].height
            )
        );
        let every = rendered.every_scene(scenes).unwrap_err();
        assert_eq!(every.to_string(), failed.to_string());

        let fine = Rendered {
            adapter: None,
            images: vec![Ok(output.clone()), Ok(output)],
            partial_outputs: vec![Default::default(); 2],
            duration: Duration::ZERO,
        };
        assert!(fine.first_failure(scenes).is_none());
        assert_eq!(fine.every_scene(scenes).unwrap().len(), 2);
    }

    #[test]
    fn missing_files_stop_before_the_build_with_the_files_checks_words() {
        let course = Course::load().unwrap();
        let ex2 = course.exercise("ex2").unwrap();
        let workspace = Workspace::locate();
        let dir = std::env::temp_dir().join(format!("kata-engine-empty-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let submission = Submission::at(&workspace, &dir);
        let options = CheckOptions {
            adapter: AdapterChoice::Lavapipe,
            timeout: Duration::from_secs(60),
            quiet: true,
            hidden_seed: None,
            limits: Default::default(),
        };
        let prepared = prepare(&workspace, ex2, &submission, &options).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        // Only the files check is filled: no shader was read, cargo never ran.
        assert_eq!(prepared.checks.len(), 1);
        let files = &prepared.checks[0];
        assert_eq!(files.verdict, Verdict::Fail);
        assert_eq!(prepared.build_time, Duration::ZERO);
        let Err(stopped) = prepared.executable else {
            panic!("an empty folder built");
        };
        assert_eq!(stopped.stage(), Stage::Files);
        assert_eq!(stopped.to_string(), files.message);
        assert!(files.message.contains("src/main.rs"), "{}", files.message);
    }
}
