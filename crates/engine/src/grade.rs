//! The flow of one check: files, WGSL, build, run, compare, report.

use crate::cargo_build::{self, BuildOutcome};
use crate::check_id::CheckId;
use crate::compare::{colour, picture};
use crate::course::{CompareMode, DiagnosisFamily, ExerciseSpec, SceneSpec};
use crate::diagnostic::{Diagnostic, Severity};
use crate::plan::{self, Plan};
use crate::reference::References;
use crate::report::Diagnosis;
use crate::report::{Artifact, CheckResult, GradeReport, Timings, Verdict};
use crate::submission::{SourceFile, Submission};
use crate::workspace::Workspace;
use crate::{hidden, images, runner, wgsl};
use anyhow::bail;
use headless::protocol::{Request, SceneOutcome, PROTOCOL_VERSION};
use headless::AdapterChoice;
use image::RgbaImage;
use std::time::{Duration, Instant};

/// How a check runs.
#[derive(Debug, Clone)]
pub struct CheckOptions {
    /// The adapter to render on.
    pub adapter: AdapterChoice,
    /// How long the submission's process may run for all scenes together.
    pub timeout: Duration,
    /// No progress lines on stderr.
    pub quiet: bool,
    /// Also grade the hidden variants this seed derives ([`crate::hidden`]).
    pub hidden_seed: Option<u64>,
    /// The resource limits of the submission's process.
    pub limits: crate::contain::Limits,
}

/// What a scene produced, or the failed check that says why there is none (the comparators'
/// input, so it lives with them).
pub use crate::compare::{SceneImage, SceneOutput};

/// What running a built submission produced.
pub struct Rendered {
    /// The adapter it rendered on, as the child reported it.
    pub adapter: Option<headless::protocol::AdapterReport>,
    /// One entry per scene of the exercise, in order.
    pub images: Vec<SceneImage>,
    /// Per scene, the named outputs that came back even though the scene failed (a wgpu error
    /// while drawing leaves the CPU-made checkerboard intact): graded on their own, so that a
    /// fact that can be judged is, instead of blamed on the render.
    pub partial_outputs: Vec<std::collections::BTreeMap<String, Vec<u8>>>,
    /// How long the child ran.
    pub duration: Duration,
}

/// Counts runs within this process, for unique run folders.
static RUNS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs a built submission on `scenes` of the exercise, in a child process.
pub fn run_scenes(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
    binary: &std::path::Path,
    key: &str,
    scenes: &[SceneSpec],
    options: &CheckOptions,
) -> anyhow::Result<Rendered> {
    // One folder per run, so that two graders of the same folder (a test suite, a batch's
    // workers) never clear each other's outputs.
    let run_number = RUNS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let work_dir = workspace
        .kata()
        .join("run")
        .join(format!("{key}-{}-{run_number}", std::process::id()));
    let request = Request {
        protocol: PROTOCOL_VERSION,
        exercise: exercise.id.clone(),
        adapter: options.adapter.clone(),
        // The sandbox lets the child read only its run folder: it gets copies of its shaders.
        shader_dir: work_dir.join("out"),
        output_dir: work_dir.join("out"),
        scenes: scenes
            .iter()
            .map(|s| s.request(exercise.target_format))
            .collect(),
    };
    let mut inputs = simulation_inputs(scenes)?;
    inputs.extend(isolated_inputs(workspace, exercise, scenes)?);
    inputs.extend(crate::sandbox::shader_copies(&submission.dir)?);
    let run = runner::run(
        binary,
        &request,
        &inputs,
        &work_dir,
        options.timeout,
        options.limits,
    )?;
    let mut adapter = None;
    if let Some(response) = &run.response {
        if let Some(e) = &response.gpu_error {
            bail!("the submission could not open the GPU: {e}");
        }
        adapter = response.adapter.clone();
    }
    let (images, partial_outputs) = scenes
        .iter()
        .map(|scene| scene_image(scene, &run, submission))
        .unzip();
    // Everything needed is read; a leftover folder would only take space.
    let _ = std::fs::remove_dir_all(&work_dir);
    Ok(Rendered {
        adapter,
        images,
        partial_outputs,
        duration: run.duration,
    })
}

/// A scene's reference image; particle scenes (graded from the submission's own buffer) have
/// none and get an empty placeholder.
pub fn expected_image(
    references: &References,
    exercise: &str,
    scene: &SceneSpec,
) -> anyhow::Result<RgbaImage> {
    match scene.compare {
        CompareMode::Points => Ok(RgbaImage::new(1, 1)),
        _ => references.load(exercise, &scene.name),
    }
}

/// The initial particle states of the simulation scenes, as the files the child reads.
fn simulation_inputs(scenes: &[SceneSpec]) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    scenes
        .iter()
        .filter_map(|scene| scene.simulation.as_ref().map(|sim| (scene, sim)))
        .map(|(scene, sim)| {
            let state = crate::simulation::initial_state(sim)?;
            Ok((
                crate::course::initial_file(&scene.name),
                bytemuck::cast_slice(&state).to_vec(),
            ))
        })
        .collect()
}

/// The inputs of the passes graded on their own (Exercise 6): for every pass after the first,
/// the reference's output of the pass before, as raw RGBA rows.
fn isolated_inputs(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    scenes: &[SceneSpec],
) -> anyhow::Result<Vec<(String, Vec<u8>)>> {
    let staged: Vec<&SceneSpec> = scenes.iter().filter(|s| s.grades_stages()).collect();
    if staged.is_empty() {
        return Ok(Vec::new());
    }
    let references = References::open(&workspace.reference())?;
    let mut inputs = Vec::new();
    for scene in staged {
        for (k, pass) in scene.chain.iter().enumerate().skip(1) {
            let image = references.load(&exercise.id, &scene.stage_reference(k - 1))?;
            inputs.push((
                headless::post::input_file(&scene.name, pass),
                image.into_raw(),
            ));
        }
    }
    Ok(inputs)
}

/// Grades one submission of one exercise. An `Err` is the harness's own failure (exit 2);
/// everything the submission does wrong is in the report.
pub fn check(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
    references: &References,
    options: &CheckOptions,
) -> anyhow::Result<GradeReport> {
    check_keeping(workspace, exercise, submission, references, options).map(|(report, _)| report)
}

/// What a check rendered and compared with, kept for the student's page (`crate::page`).
pub struct Outputs {
    /// The scenes graded (the exercise's, then any hidden ones), in report order.
    pub scenes: Vec<SceneSpec>,
    /// What each scene produced.
    pub images: Vec<SceneImage>,
    /// Each scene's expected image (a 1x1 placeholder for particle scenes).
    pub expected: Vec<RgbaImage>,
}

/// [`check`], also returning what the scenes rendered (`None` when nothing ran).
pub fn check_keeping(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
    references: &References,
    options: &CheckOptions,
) -> anyhow::Result<(GradeReport, Option<Outputs>)> {
    let started = Instant::now();
    // Fail fast, before a long build, when there is nothing to render on. Once per adapter
    // and process: each Vulkan instance loads lavapipe and LLVM again (`check --all`: seven).
    // The lock is held across the lookup, so that `check --all`'s two workers never make
    // Vulkan instances at the same time: NVIDIA's driver (H100, 580.178) crashed the harness
    // with a segmentation fault when they did.
    static FOUND: std::sync::Mutex<Vec<headless::AdapterChoice>> =
        std::sync::Mutex::new(Vec::new());
    {
        let mut found = FOUND.lock().unwrap_or_else(|p| p.into_inner());
        if !found.contains(&options.adapter) {
            let instance = headless::gpu::vulkan_instance();
            if let Err(e) = headless::gpu::select_adapter(&instance, &options.adapter) {
                bail!("{e}");
            }
            drop(instance);
            found.push(options.adapter.clone());
        }
    }
    // References are checked up front too: a tampered or missing one is no student's fault.
    let mut expected: Vec<RgbaImage> = exercise
        .scenes
        .iter()
        .map(|s| expected_image(references, &exercise.id, s))
        .collect::<anyhow::Result<_>>()?;
    let mut scenes = exercise.scenes.clone();
    if let Some(seed) = options.hidden_seed {
        let hidden = hidden::scenes(exercise, seed);
        expected.extend(hidden::expected(
            workspace, exercise, seed, &hidden, options,
        )?);
        scenes.extend(hidden);
    }

    // The plan fixes every check and its points before anything runs; the stages below fill
    // them in, and any check a stage did not reach says why (`plan.rs`).
    let plan = Plan::new(exercise, &scenes);
    let mut timings = Timings::default();
    // Files, shaders and build: the path every command takes (`engine.rs`), which also says
    // what a stage that stops the run means.
    let crate::engine::Prepared {
        mut checks,
        files,
        build_time,
        executable,
    } = crate::engine::prepare(workspace, exercise, submission, options)?;
    timings.build_ms = build_time.as_millis() as u64;

    let mut adapter = None;
    let mut kept = None;
    if let Ok(executable) = &executable {
        // Exercise 5's CPU reference, computed while the child runs (`simulation.rs`).
        let mut speculation = crate::simulation::Speculation::start(&scenes);
        let rendered = executable.run(workspace, exercise, &scenes, options)?;
        speculation.finish(rendered.images.iter().any(|i| i.is_ok()));
        timings.run_ms = rendered.duration.as_millis() as u64;
        adapter = rendered.adapter.clone();
        let out_dir = workspace.kata().join("out").join(executable.label());
        let mut scene_checks = grade_scenes(
            workspace, references, exercise, &scenes, &rendered, &expected, &out_dir,
        )?;
        // Nothing drawn: the source tells a culled triangle from one at w = 0.
        // (After the exercise's own hints, which `grade_scenes` applied: evidence from the
        // source is more specific than any hint written in advance.)
        crate::compare::clues::refine(&mut scene_checks, &files);
        // A wgpu error that an interface mismatch reported above predicts is not explained
        // again in every scene.
        let interface = checks
            .iter()
            .find(|c| matches!(c.name, CheckId::Interface(_)) && c.verdict == Verdict::Fail)
            .map(|c| c.title.clone());
        checks.extend(
            scene_checks
                .into_iter()
                .map(|c| blamed_on_interface(c, interface.as_deref())),
        );
        kept = Some(Outputs {
            scenes,
            images: rendered.images,
            expected,
        });
    }
    // A check no stage filled is not run, for the reason of the stage that stopped the run.
    let stopped = executable.as_ref().err();
    let checks = plan.assemble(checks, |stage| crate::engine::not_run(stopped, stage))?;
    timings.total_ms = started.elapsed().as_millis() as u64;
    let mut report = GradeReport::new(
        &exercise.id,
        &exercise.title,
        submission.display.clone(),
        adapter,
        checks,
        timings,
    )
    .in_workspace(&workspace.root, workspace.found_by);
    // Every report records the sandbox in force (sandbox.rs).
    report.sandbox = Some(crate::sandbox::in_force());
    Ok((report, kept))
}

pub(crate) fn files_check(
    exercise: &ExerciseSpec,
    submission: &Submission,
    missing: Vec<Diagnostic>,
) -> CheckResult {
    let check = crate::plan::files();
    if missing.is_empty() {
        let names: Vec<String> = std::iter::once("src/main.rs".to_string())
            .chain(exercise.shaders.iter().map(|s| s.file.clone()))
            .collect();
        return check.pass(format!(
            "Found {} in {}.",
            names.join(" and "),
            submission.display
        ));
    }
    let mut check = check.fail(
        missing
            .iter()
            .map(|d| d.message.clone())
            .collect::<Vec<_>>()
            .join("; ")
            + ".",
    );
    check.hints = missing.iter().flat_map(|d| d.hints.clone()).collect();
    check.diagnostics = missing;
    check
}

/// Fills in each shader's planned checks (`wgsl:`, `entry-points:`, and where planned
/// `interface:` and `bounds:`). Returns what keeps the scenes from running, in the course's
/// words: the first failed check that the run needs (invalid WGSL, a missing entry point, a
/// missing `arrayLength` guard), or `None`. An interface mismatch does not stop the run: the
/// scenes then show what it does. Public for [`crate::shader_report`], the path the fuzz
/// target drives.
pub fn shader_checks(
    exercise: &ExerciseSpec,
    files: &[SourceFile],
    checks: &mut Vec<CheckResult>,
) -> Option<String> {
    let mut blocking: Option<String> = None;
    let mut block = |why: String| {
        blocking.get_or_insert(why);
    };
    for spec in &exercise.shaders {
        let Some(file) = files.iter().find(|f| f.relative == spec.file) else {
            continue;
        };
        let outcome = wgsl::check_wgsl(&file.display, &file.bytes);
        let errors = outcome
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        let mut check = plan::wgsl(&spec.file);
        check = if errors == 0 {
            check.pass("No errors: it parses and its types check (naga, wgpu's WGSL compiler).")
        } else {
            block(format!(
                "Not run: fix the WGSL errors in {} above first.",
                spec.file
            ));
            let first = &outcome.diagnostics[0];
            let at = first
                .position()
                .map(|p| format!(" at {p}"))
                .unwrap_or_default();
            check.fail(format!("{}{at}.", first.message.trim_end_matches('.')))
        };
        check.diagnostics = outcome.diagnostics;
        checks.push(check);

        let not_valid = format!("Not run: {} is not valid WGSL (see above).", spec.file);
        let entry = plan::entry_points(&spec.file);
        let names = spec
            .entry_points
            .iter()
            .map(|e| format!("`{}`", e.name))
            .collect::<Vec<_>>()
            .join(" and ");
        let entry = match &outcome.module {
            None => entry.skip(not_valid.clone()),
            Some(module) => {
                let source = String::from_utf8_lossy(&file.bytes);
                let required: Vec<wgsl::EntryPointSpec> = spec
                    .entry_points
                    .iter()
                    .map(|e| wgsl::EntryPointSpec {
                        name: e.name.clone(),
                        stage: e.stage.to_naga(),
                    })
                    .collect();
                let found = wgsl::check_entry_points(&file.display, &source, module, &required);
                if found.is_empty() {
                    entry.pass(format!("Found {names}."))
                } else {
                    block(format!(
                        "Not run: {} lacks an entry point the course's Rust uses (above); add \
                         it first.",
                        spec.file
                    ));
                    let message = found
                        .iter()
                        .map(|d| d.message.trim_end_matches('.').to_string())
                        .collect::<Vec<_>>()
                        .join("; ");
                    let mut entry = entry
                        .fail(format!("{message}."))
                        .diagnose(Diagnosis::EntryPointMissing);
                    entry.diagnostics = found;
                    entry
                }
            }
        };
        checks.push(entry);

        // Reflection: the shader's interface against the Rust's layouts (`interface/`), where
        // the course file says the student writes the Rust.
        if exercise.interface_checked() {
            checks.push(match (&outcome.module, &outcome.info) {
                (Some(module), Some(info)) => {
                    crate::interface::grade_check(exercise, spec, file, module, info, files)
                }
                _ => plan::interface(&spec.file).skip(not_valid.clone()),
            });
        }

        if let Some(entry_point) = &spec.length_guard {
            let guard = plan::bounds(&spec.file);
            checks.push(match &outcome.module {
                None => guard.skip(not_valid.clone()),
                Some(module) => {
                    let source = String::from_utf8_lossy(&file.bytes);
                    match wgsl::missing_length_guard(&file.display, &source, module, entry_point) {
                        None => guard.pass(format!(
                            "`{entry_point}` returns early past the array's end."
                        )),
                        Some(d) => {
                            block(format!(
                                "Not run: {} is valid WGSL, but its compute entry point must \
                                 return early past the array's end (above); without that guard \
                                 the last workgroup would write out of bounds. Add the guard \
                                 first.",
                                spec.file
                            ));
                            let mut guard = guard
                                .fail(format!("{}.", d.message))
                                .diagnose(Diagnosis::MissingLengthGuard);
                            guard.diagnostics = vec![d];
                            guard
                        }
                    }
                }
            });
        }
    }
    blocking
}

pub(crate) fn build_check(outcome: &BuildOutcome) -> CheckResult {
    let seconds = outcome.duration.as_secs_f64();
    let mut check = plan::build();
    check = if outcome.binary.is_some() && outcome.cached {
        check.pass("Unchanged since it last built: reused that build.")
    } else if outcome.binary.is_some() {
        check.pass(format!("cargo build succeeded ({seconds:.1} s)."))
    } else if let Some(first) = outcome
        .diagnostics
        .iter()
        .find(|d| d.severity == Severity::Error)
    {
        let errors = outcome
            .diagnostics
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count();
        let at = first
            .position()
            .map(|p| format!(" at {p}"))
            .unwrap_or_default();
        check
            .fail(format!(
                "The Rust code does not compile: {errors} error(s); the first is `{}`{at}.",
                first.message
            ))
            .diagnose(Diagnosis::CompileError)
            .hint("Fix the first error first: later ones often follow from it.")
    } else {
        check.fail(format!(
            "cargo build failed without a compiler error:\n{}",
            outcome.cargo_error.clone().unwrap_or_default()
        ))
    };
    check.diagnostics = outcome.diagnostics.clone();
    check
}

/// Reads one scene's raw output, or the failed check that says why there is none, with the
/// named outputs that came back even so ([`Rendered::partial_outputs`]).
fn scene_image(
    scene: &SceneSpec,
    run: &runner::RunOutcome,
    submission: &Submission,
) -> (SceneImage, std::collections::BTreeMap<String, Vec<u8>>) {
    let none = std::collections::BTreeMap::new;
    let check = plan::scene_image(scene);
    let entry = run
        .response
        .as_ref()
        .and_then(|r| r.scenes.iter().find(|s| s.name == scene.name));
    let Some(entry) = entry else {
        return (Err(Box::new(not_rendered(check, run))), none());
    };
    match &entry.outcome {
        SceneOutcome::Panicked {
            message,
            location,
            gpu_errors,
        } => {
            let at = location
                .as_deref()
                .map(|l| submission_location(l, submission))
                .unwrap_or_else(|| "your code".to_string());
            let mut check = if message.starts_with("not yet implemented") {
                check
                    .fail(format!("Your code stopped at a TODO at {at}: {message}."))
                    .diagnose(Diagnosis::Todo)
                    .hint("Replace the todo!() with your code; the TODO comments above it say what to write.")
            } else if let Some(denied) =
                crate::sandbox::explain_panic(message, Some(&submission_root()))
            {
                // The sandbox refused a file or a connection (sandbox.rs).
                check
                    .fail(format!(
                        "Your code panicked at {at}: {denied}. It said: {message}."
                    ))
                    .diagnose(Diagnosis::SandboxDenied)
            } else {
                check
                    .fail(format!("Your code panicked at {at}: {message}."))
                    .diagnose(Diagnosis::Panicked)
            };
            check.diagnostics = gpu_diagnostics(gpu_errors);
            (Err(Box::new(with_limit(check, run))), none())
        }
        SceneOutcome::Rendered {
            file,
            gpu_errors,
            outputs,
        } => {
            let named = match named_outputs(outputs, run) {
                Ok(named) => named,
                Err(why) => return (Err(Box::new(check.fail(why))), none()),
            };
            if !gpu_errors.is_empty() {
                return (
                    Err(Box::new(with_limit(gpu_failure(check, gpu_errors), run))),
                    named,
                );
            }
            (
                read_image(scene, file, run, check).map(|image| SceneOutput {
                    image,
                    outputs: named,
                }),
                none(),
            )
        }
    }
}

/// A scene during which wgpu reported errors: the causes in course language, once each,
/// follow-on errors counted but not repeated.
fn gpu_failure(check: CheckResult, gpu_errors: &[String]) -> CheckResult {
    let shown = gpu_diagnostics(gpu_errors);
    let said = shown
        .first()
        .map(|d| d.message.trim_end_matches('.').to_string())
        .unwrap_or_default();
    // wgpu's own words for the cause, so that the one-line message carries them too.
    let wgpu = shown
        .first()
        .and_then(|d| d.original.as_deref())
        .and_then(|e| e.lines().map(str::trim).rfind(|l| !l.is_empty()))
        .map(|l| format!(" (wgpu: {l})"))
        .unwrap_or_default();
    let follow_on = gpu_errors.len().saturating_sub(shown.len());
    let more = match (shown.len(), follow_on) {
        (0 | 1, 0) => String::new(),
        (n, 0) => format!(" ({n} errors, each below)"),
        (1, f) => format!(" ({f} more error(s) only followed from it)"),
        (n, f) => format!(" ({n} errors, each below; {f} more only followed from them)"),
    };
    let mut check = check
        .fail(format!(
            "wgpu refused to build or draw this scene: {said}{more}.{wgpu}"
        ))
        .diagnose(Diagnosis::GpuValidationError);
    if shown.len() > 1 {
        check = check.hint(
            "Fix the first error first: each one above names the call and the object (by its label) that is wrong.",
        );
    }
    check.diagnostics = shown;
    check
}

/// The named outputs a scene's response lists, read from the run folder.
fn named_outputs(
    outputs: &[headless::protocol::OutputFile],
    run: &runner::RunOutcome,
) -> Result<std::collections::BTreeMap<String, Vec<u8>>, String> {
    let mut named = std::collections::BTreeMap::new();
    for output in outputs {
        if !plain_file_name(&output.file) {
            return Err(format!(
                "The runner named an output file outside its folder: {}.",
                output.file
            ));
        }
        match std::fs::read(run.output_dir.join(&output.file)) {
            Ok(bytes) => {
                named.insert(output.name.clone(), bytes);
            }
            Err(e) => {
                return Err(format!(
                    "The scene's output {} cannot be read: {e}.",
                    output.file
                ))
            }
        }
    }
    Ok(named)
}

/// A scene's image from its raw file, checked against the scene's size.
fn read_image(
    scene: &SceneSpec,
    file: &str,
    run: &runner::RunOutcome,
    check: CheckResult,
) -> Result<RgbaImage, Box<CheckResult>> {
    if !plain_file_name(file) {
        return Err(Box::new(check.fail(format!(
            "The runner named an output file outside its folder: {file}."
        ))));
    }
    let bytes = match std::fs::read(run.output_dir.join(file)) {
        Ok(b) => b,
        Err(e) => {
            return Err(Box::new(
                check.fail(format!("The scene's output {file} cannot be read: {e}.")),
            ));
        }
    };
    images::from_raw(scene.width, scene.height, bytes).map_err(|e| {
        Box::new(
            check
                .fail(format!("The scene's output is malformed: {e}."))
                .diagnose(Diagnosis::MalformedOutput),
        )
    })
}

/// A scene that failed while the program ran into a resource limit: the limit is the likely
/// cause (an allocation that failed inside wgpu or the driver surfaces as an invalid buffer),
/// so the report names it.
fn with_limit(check: CheckResult, run: &runner::RunOutcome) -> CheckResult {
    match &run.limit_hit {
        Some(limit) => {
            let mut check = check
                .diagnose(Diagnosis::Limit)
                .hint("Look for memory allocated in a loop (a Vec that grows every frame, a buffer made per scene) or a file written without end.");
            check.message = format!(
                "Your program ran into {limit}; this is the likely cause of: {}",
                check.message
            );
            check
        }
        None => check,
    }
}

/// The workspace root, to shorten paths in the sandbox's messages.
fn submission_root() -> std::path::PathBuf {
    Workspace::locate().root
}

/// Only a plain file name inside the output folder is accepted from the child.
fn plain_file_name(file: &str) -> bool {
    !(file.is_empty() || file.contains('/') || file.contains('\\') || file.starts_with('.'))
}

fn not_rendered(check: CheckResult, run: &runner::RunOutcome) -> CheckResult {
    let tail = runner::last_lines(&run.stderr, 12);
    let why = if run.timed_out {
        return check
            .fail(format!(
                "Your program ran longer than {:.0} s and was stopped before this scene finished.",
                run.duration.as_secs_f64()
            ))
            .diagnose(Diagnosis::Timeout)
            .hint("Look for a loop that never ends, in Rust or in the shader, or a wait on a buffer that is never mapped.");
    } else if let Some(limit) = &run.limit_hit {
        return check
            .fail(format!(
                "Your program was stopped by {limit}, before this scene finished."
            ))
            .diagnose(Diagnosis::Limit)
            .hint("Look for memory allocated in a loop (a Vec that grows every frame, a buffer made per scene) or a file written without end.");
    } else if let Some(e) = &run.response_error {
        e.clone()
    } else {
        match run.status {
            Some(status) => format!("Your program exited ({status}) before this scene finished."),
            None => "Your program stopped before this scene finished.".to_string(),
        }
    };
    let mut check = check.fail(why).diagnose(Diagnosis::Crashed);
    if !tail.is_empty() {
        check
            .message
            .push_str(&format!(" Its last output:\n{tail}"));
    }
    check
}

/// wgpu's errors in course language (`gpu_errors/`), follow-on errors left out; wgpu's text
/// stays under each diagnostic's `original`.
fn gpu_diagnostics(errors: &[String]) -> Vec<Diagnostic> {
    crate::gpu_errors::translate_all(errors, 4)
        .into_iter()
        .map(|t| t.diagnostic)
        .collect()
}

/// A panic location in the staged copy (`src/main.rs:12:5`) as the student's path.
fn submission_location(location: &str, submission: &Submission) -> String {
    if location.starts_with("src/") {
        submission.display_path(location)
    } else {
        location.to_string()
    }
}

/// Grades rendered scenes against their expected images: one scene check per scene, each
/// followed by its simulation and output checks. Failing scenes get their images in `out_dir`.
/// Public for `diff`, which shows these same verdicts and metrics beside the images.
#[allow(clippy::too_many_arguments)]
pub fn grade_scenes(
    workspace: &Workspace,
    references: &References,
    exercise: &ExerciseSpec,
    scenes: &[SceneSpec],
    rendered: &Rendered,
    expected: &[RgbaImage],
    out_dir: &std::path::Path,
) -> anyhow::Result<Vec<CheckResult>> {
    let images = &rendered.images;
    let first = images
        .first()
        .and_then(|i| i.as_ref().ok())
        .map(|o| &o.image);
    // Animated exercises: how fast the student's shape turns, from every scene of the first
    // one's size, beside the reference's (compare/turn.rs).
    let turning = exercise
        .animated
        .then(|| {
            let same: Vec<(f32, &RgbaImage, &RgbaImage)> = scenes
                .iter()
                .zip(images)
                .zip(expected)
                .filter(|((s, _), _)| (s.width, s.height) == (scenes[0].width, scenes[0].height))
                .filter_map(|((s, i), e)| i.as_ref().ok().map(|o| (s.time, &o.image, e)))
                .collect();
            crate::compare::turn::measure(&same)
        })
        .flatten();
    let mut checks = Vec::new();
    // wgpu errors already said, by their course-language messages, with the scene that first
    // showed them: a mistake that spoils every scene is explained once.
    let mut said: Vec<(String, String)> = Vec::new();
    for (i, scene) in scenes.iter().enumerate() {
        let produced = match &images[i] {
            Err(check) => {
                remove_artifacts(out_dir, &scene.name);
                checks.push(once(check, scene, &mut said));
                // The checks that needed the render say so; an output that came back anyway
                // (made on the CPU before the failing draw) is still graded on its own.
                let not_checked = format!(
                    "Not checked: scene {} did not render (see above).",
                    scene.name
                );
                let partial = rendered.partial_outputs.get(i);
                if scene.grades_stages() {
                    for pass in &scene.chain {
                        checks.push(plan::stage(scene, pass).skip(not_checked.clone()));
                    }
                }
                if let Some(sim) = &scene.simulation {
                    checks.push(plan::particles(scene, sim).skip(not_checked.clone()));
                }
                for name in &scene.outputs {
                    let check = plan::output(scene, name);
                    checks.push(match partial.and_then(|p| p.get(name)) {
                        Some(bytes) => crate::compare::facts::grade(check, name, Some(bytes)),
                        None => check.skip(not_checked.clone()),
                    });
                }
                continue;
            }
            Ok(output) => output,
        };
        let actual = &produced.image;
        let check = plan::scene_image(scene);
        let mut check = match scene.compare {
            CompareMode::Colour => {
                let tolerance = scene.colour_tolerance();
                colour::grade(
                    check,
                    actual,
                    &expected[i],
                    tolerance,
                    Some(exercise.target_format),
                )
            }
            CompareMode::Points => match final_particles(scene, produced) {
                Some(particles) => crate::compare::points::grade(check, actual, &particles),
                None => check.fail(
                    "The final particle buffer did not come back, so the image cannot be checked.",
                ),
            },
            CompareMode::Ssim => {
                // Only a scene of the first one's size can be compared with it.
                let same_size = (scene.width, scene.height) == (scenes[0].width, scenes[0].height);
                let first_scene = match (i, first, exercise.animated && same_size) {
                    (1.., Some(first), true) => {
                        Some((exercise.scenes[0].name.as_str(), first, &expected[0]))
                    }
                    _ => None,
                };
                let ctx = picture::PictureContext {
                    texture: exercise.diagnoses(DiagnosisFamily::Texture),
                    sdf: exercise.diagnoses(DiagnosisFamily::Sdf),
                    min_ssim: scene.pass_mark(),
                    variant: scene.variant.as_deref(),
                    animated: exercise.animated,
                    first_scene,
                    turning,
                    target: Some(exercise.target_format),
                    clears: exercise.framework.is_none(),
                };
                let check = picture::grade(check, actual, &expected[i], &ctx);
                // A bonus variant that changed nothing was not attempted.
                crate::compare::variant::explain(check, i, exercise, scenes, images, expected)
            }
        };
        if check.passed {
            remove_artifacts(out_dir, &scene.name);
        } else if scene.compare == CompareMode::Points {
            // Graded from the submission's own buffer: there is no expected image to show.
            let path = out_dir.join(format!("{}-actual.png", scene.name));
            images::write_png(&path, actual)?;
            check.artifacts = vec![Artifact {
                kind: "actual".into(),
                path: workspace.display(&path),
            }];
        } else {
            check.artifacts =
                write_artifacts(workspace, out_dir, &scene.name, actual, &expected[i])?;
        }
        let stages = if scene.grades_stages() {
            grade_stages(workspace, references, exercise, scene, produced, out_dir)?
        } else {
            Vec::new()
        };
        if !scene.chain.is_empty() && !check.passed {
            check = explain_chain(check, scene, &stages);
        } else if !scene.chain.is_empty() {
            check = explain_passing_chain(check, &stages);
        }
        checks.push(check);
        checks.extend(stages);
        if let Some(sim) = &scene.simulation {
            checks.push(crate::simulation::grade(
                scene,
                sim,
                Some(&produced.outputs),
            ));
        }
        // Named outputs are facts graded on their own (Exercise 4's checkerboard bytes).
        for name in &scene.outputs {
            checks.push(crate::compare::facts::grade(
                plan::output(scene, name),
                name,
                produced.outputs.get(name).map(Vec::as_slice),
            ));
        }
    }
    // Hints in the exercise's own words (its course file), before equal causes are merged.
    crate::compare::hints::apply(&mut checks, &exercise.diagnosis_hints);
    Ok(said_once(checks))
}

pub use crate::report::SAME_MISTAKE;

/// One cause, said once: a failed check with the same kind, diagnosis and hints as an earlier
/// one (ex5's wrong bounce axis fails every particle scene alike) keeps its own figures but
/// points at the first for the explanation, instead of repeating it.
fn said_once(mut checks: Vec<CheckResult>) -> Vec<CheckResult> {
    let mut first: Vec<(&'static str, Diagnosis, Vec<String>, String)> = Vec::new();
    for check in &mut checks {
        let (Verdict::Fail, Some(code)) = (check.verdict, check.diagnosis.clone()) else {
            continue;
        };
        if check.hints.is_empty() {
            continue;
        }
        let kind = check.name.kind();
        let scene = check.name.scene().unwrap_or_default().to_string();
        // A particle check's hints carry its own counts ("19 particles are outside ..."): the
        // same diagnosis is the same cause. Image checks must also give the same hints.
        let same_hints = |h: &Vec<String>| kind == "particles" || *h == check.hints;
        match first
            .iter()
            .find(|(k, d, h, _)| *k == kind && *d == code && same_hints(h))
        {
            Some((_, _, _, at)) => {
                // The figures stay; the cause and the hints are above. A particle check's first
                // sentence holds its figures and the rest the first bad particle, which says
                // nothing new; an image check's whole message is about its own scene.
                let figures = match (kind, check.message.find(". ")) {
                    ("particles", Some(end)) => check.message[..=end].to_string(),
                    _ => check.message.clone(),
                };
                // The code is for machines (it stays in `diagnosis`); the student reads the
                // scene's name.
                check.message = format!(
                    "{} {SAME_MISTAKE} {at}: see its explanation above.",
                    figures.trim_end()
                );
                check.hints.clear();
            }
            None => first.push((kind, code, check.hints.clone(), scene)),
        }
    }
    checks
}

/// A scene that wgpu refused while an `interface:` check failed: one line naming that check,
/// which already showed the mismatch at both places with file and line.
fn blamed_on_interface(mut check: CheckResult, interface: Option<&str>) -> CheckResult {
    let Some(title) = interface else {
        return check;
    };
    if check.diagnosis != Some(Diagnosis::GpuValidationError) {
        return check;
    }
    let wgpu = check
        .diagnostics
        .first()
        .map(|d| format!(" (wgpu: {})", d.message.trim_end_matches('.')))
        .unwrap_or_default();
    check.message = format!(
        "wgpu refused to build or draw this scene, as the mismatch under \"{title}\" above predicts{wgpu}."
    );
    check.diagnostics.clear();
    check.hints.clear();
    check
}

/// A scene's failure as the report says it: a wgpu error that an earlier scene already showed
/// becomes one line naming that scene, instead of the same explanation again.
fn once(check: &CheckResult, scene: &SceneSpec, said: &mut Vec<(String, String)>) -> CheckResult {
    let mut check = check.clone();
    if check.diagnosis != Some(Diagnosis::GpuValidationError) {
        return check;
    }
    let signature = check
        .diagnostics
        .iter()
        .map(|d| d.message.as_str())
        .collect::<Vec<_>>()
        .join("\n");
    match said.iter().find(|(s, _)| *s == signature) {
        Some((_, first)) => {
            check.message =
                format!("wgpu refused it with the same error as scene {first} (see above).");
            check.diagnostics.clear();
            check.hints.clear();
        }
        None => said.push((signature, scene.name.clone())),
    }
    check
}

/// A post-processing scene's final image failed: say which passes are to blame, from their own
/// checks, instead of the single-image diagnoses (which know triangles, not filters).
fn explain_chain(check: CheckResult, scene: &SceneSpec, stages: &[CheckResult]) -> CheckResult {
    let score = check
        .metrics
        .iter()
        .find(|m| m.name == "ssim")
        .map(|m| format!("similarity {:.4}", m.value))
        .unwrap_or_else(|| "the similarity".to_string());
    let needs = scene.pass_mark();
    let failing: Vec<String> = stages
        .iter()
        .filter(|c| !c.passed)
        .filter_map(|c| c.name.pass().map(str::to_string))
        .collect();
    let chain = scene.chain.join(" -> ");
    let (why, hint) = if scene.hidden {
        (
            "This hidden scene grades the final image only; the public scenes grade each pass."
                .to_string(),
            "Fix the passes the public scenes name first; a pass that reads its texture size from a constant instead of textureDimensions fails only at other sizes.".to_string(),
        )
    } else if failing.is_empty() {
        (
            "Every pass matches the reference when run on its own, so they disagree only when chained."
                .to_string(),
            "Each pass must sample `source` (the pass before; composite calls it bloom_texture) and only composite and threshold sample `scene_texture`.".to_string(),
        )
    } else {
        (
            format!(
                "The passes that fail on their own (below): {}.",
                failing.join(", ")
            ),
            "Fix the first failing pass first: each is graded on the reference's input, so its feedback holds whatever the others do.".to_string(),
        )
    };
    let mut check = check.fail(format!(
        "The final image of the chain {chain} differs from the reference: {score}, needs {needs} (SSIM of the drawn area). {why}"
    ));
    check.hints = vec![hint];
    check.set_diagnosis(Diagnosis::ChainDiffers);
    check
}

/// A chain whose final image passes while a pass of it fails on its own: say how both can be
/// true, so the ✓ does not read as "the pass is fine".
fn explain_passing_chain(mut check: CheckResult, stages: &[CheckResult]) -> CheckResult {
    let failing: Vec<&str> = stages
        .iter()
        .filter(|c| !c.passed)
        .filter_map(|c| c.name.pass())
        .collect();
    if failing.is_empty() {
        return check;
    }
    let (list, verb) = match failing.as_slice() {
        [one] => (one.to_string(), "fails"),
        many => (many.join(", "), "fail"),
    };
    check.message.push_str(&format!(
        " The final image passes although {list} {verb} on its own (below): the passes after \
         it hide the difference in this scene (a blur spreads a small error out), but another \
         scene or input would show it. Fix {list}: its own check is what costs points."
    ));
    check
}

/// Grades each pass of a scene's chain on the output it made from the reference's input.
fn grade_stages(
    workspace: &Workspace,
    references: &References,
    exercise: &ExerciseSpec,
    scene: &SceneSpec,
    produced: &SceneOutput,
    out_dir: &std::path::Path,
) -> anyhow::Result<Vec<CheckResult>> {
    let reference = |name: &str| references.load(&exercise.id, name);
    let framework_scene = reference(&format!("{}.scene", scene.name))?;
    let mut checks = Vec::new();
    for (k, pass) in scene.chain.iter().enumerate() {
        let check = plan::stage(scene, pass);
        let stem = format!("{}.{pass}", scene.name);
        let actual = match produced.outputs.get(pass) {
            None => {
                checks.push(check.fail(
                    "The pass's output did not come back: the program must run the chain with \
                     headless::post::run() (src/main.rs as shipped).",
                ));
                continue;
            }
            Some(bytes) => match images::from_raw(scene.width, scene.height, bytes.clone()) {
                Ok(image) => image,
                Err(e) => {
                    checks.push(
                        check
                            .fail(format!("The pass's output is malformed: {e}."))
                            .diagnose(Diagnosis::MalformedOutput),
                    );
                    continue;
                }
            },
        };
        let expected = reference(&scene.stage_reference(k))?;
        let input = if k == 0 {
            framework_scene.clone()
        } else {
            reference(&scene.stage_reference(k - 1))?
        };
        let inputs = crate::compare::post::StageInputs {
            scene: &framework_scene,
            input: &input,
        };
        let min_ssim = scene.pass_mark();
        let mut check =
            crate::compare::post::grade(check, pass, &actual, &expected, &inputs, min_ssim);
        if check.passed {
            remove_artifacts(out_dir, &stem);
        } else {
            check.artifacts = write_artifacts(workspace, out_dir, &stem, &actual, &expected)?;
        }
        checks.push(check);
    }
    Ok(checks)
}

/// The particles a simulation scene ended with, from its last checkpoint.
fn final_particles(scene: &SceneSpec, produced: &SceneOutput) -> Option<Vec<headless::Particle>> {
    let sim = scene.simulation.as_ref()?;
    let bytes = produced.outputs.get(&format!("step{}", sim.steps))?;
    let size = std::mem::size_of::<headless::Particle>();
    (bytes.len() == sim.particles as usize * size).then(|| bytemuck::pod_collect_to_vec(bytes))
}

/// The artifact kinds, in the order feedback lists them.
const ARTIFACT_KINDS: [&str; 3] = ["actual", "expected", "difference"];

/// Removes a passing scene's images from an earlier failing run, so none are stale.
fn remove_artifacts(out_dir: &std::path::Path, scene: &str) {
    for kind in ARTIFACT_KINDS {
        let _ = std::fs::remove_file(out_dir.join(format!("{scene}-{kind}.png")));
    }
}

fn write_artifacts(
    workspace: &Workspace,
    out_dir: &std::path::Path,
    scene: &str,
    actual: &RgbaImage,
    expected: &RgbaImage,
) -> anyhow::Result<Vec<Artifact>> {
    let mut artifacts = Vec::new();
    let difference = images::difference(actual, expected);
    for (kind, image) in ARTIFACT_KINDS
        .into_iter()
        .zip([actual, expected, &difference])
    {
        let path = out_dir.join(format!("{scene}-{kind}.png"));
        images::write_png(&path, image)?;
        artifacts.push(Artifact {
            kind: kind.to_string(),
            path: workspace.display(&path),
        });
    }
    Ok(artifacts)
}

/// The folder name for a submission's outputs: `ex2` for the student's own exercise folder,
/// `ex2-solution` for the solution, `ex2-KEY` for any other folder.
pub fn output_label(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    submission: &Submission,
) -> String {
    let dir = &submission.dir;
    if *dir == workspace.exercises().join(&exercise.id) {
        exercise.id.clone()
    } else if *dir == workspace.solutions().join(&exercise.id) {
        format!("{}-solution", exercise.id)
    } else {
        format!(
            "{}-{}",
            exercise.id,
            cargo_build::stage_key(&exercise.id, dir)
        )
    }
}

#[cfg(test)]
mod stage_tests {
    //! The gates `check` fills through `engine.rs`, and what the plan says of the checks after
    //! a gate that stopped the run.
    use super::*;
    use crate::course::Course;

    fn outcome(
        diagnostics: Vec<Diagnostic>,
        binary: bool,
        cargo_error: Option<&str>,
    ) -> BuildOutcome {
        BuildOutcome {
            binary: binary.then(|| std::path::PathBuf::from("/nonexistent/kata-ex2")),
            diagnostics,
            cargo_error: cargo_error.map(str::to_string),
            duration: Duration::from_millis(2_400),
            cached: false,
        }
    }

    #[test]
    fn a_build_check_names_the_first_compiler_error_and_where_it_is() {
        let warning = Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error("unused variable `x`")
        };
        let first = Diagnostic::error("mismatched types").at(
            "exercises/ex2/src/main.rs",
            Some(12),
            Some(5),
        );
        let second = Diagnostic::error("cannot find value `y`");
        let check = build_check(&outcome(vec![warning, first, second], false, None));
        assert_eq!(check.verdict, Verdict::Fail);
        assert_eq!(
            check.message,
            "The Rust code does not compile: 2 error(s); the first is `mismatched types` at \
             exercises/ex2/src/main.rs:12:5."
        );
        assert_eq!(check.diagnosis, Some(Diagnosis::CompileError));
        assert_eq!(
            check.diagnostics.len(),
            3,
            "every diagnostic is kept for the report"
        );

        let cargo = build_check(&outcome(
            Vec::new(),
            false,
            Some("error: failed to parse manifest"),
        ));
        assert_eq!(cargo.verdict, Verdict::Fail);
        assert!(
            cargo.message.ends_with("error: failed to parse manifest"),
            "{}",
            cargo.message
        );

        assert!(build_check(&outcome(Vec::new(), true, None))
            .message
            .contains("2.4 s"));
        let cached = BuildOutcome {
            cached: true,
            ..outcome(Vec::new(), true, None)
        };
        assert!(build_check(&cached)
            .message
            .starts_with("Unchanged since it last built"));
    }

    #[test]
    fn missing_files_leave_every_later_check_not_run_with_one_reason() {
        let course = Course::load().unwrap();
        let ex2 = course.exercise("ex2").unwrap();
        let workspace = Workspace::locate();
        let references = References::open(&workspace.reference()).unwrap();
        let dir = std::env::temp_dir().join(format!("kata-grade-empty-{}", std::process::id()));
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
        let report = check(&workspace, ex2, &submission, &references, &options).unwrap();
        let stopped = crate::engine::prepare(&workspace, ex2, &submission, &options)
            .unwrap()
            .executable
            .unwrap_err();
        let _ = std::fs::remove_dir_all(&dir);
        // The plan's checks, all of them, whatever stopped the run.
        let planned: Vec<String> = Plan::new(ex2, &ex2.scenes)
            .ids()
            .map(ToString::to_string)
            .collect();
        let ids: Vec<String> = report.checks.iter().map(|c| c.name.to_string()).collect();
        assert_eq!(ids, planned);
        // The files check says what the engine's stage failure says; every later check points
        // at it with the one reason.
        assert_eq!(report.checks[0].message, stopped.to_string());
        for later in &report.checks[1..] {
            assert_eq!(later.verdict, Verdict::Skipped, "{}", later.name);
            assert_eq!(later.message, stopped.not_run(), "{}", later.name);
        }
        assert_eq!(report.timings.build_ms, 0);
        assert!(!report.passed);
    }
}

#[cfg(test)]
mod feedback_tests {
    use super::*;

    #[test]
    fn a_passing_chain_with_a_failing_pass_says_how_both_hold() {
        let chain = CheckResult::new("scene:bloom", "scene bloom", 2.0).pass("Matches.");
        let blur = CheckResult::new("stage:bloom:blur_h", "pass blur_h", 1.0).fail("Differs.");
        let ok = CheckResult::new("stage:bloom:threshold", "pass threshold", 1.0).pass("ok");
        let explained = explain_passing_chain(chain.clone(), &[ok.clone(), blur]);
        assert!(explained.passed);
        assert!(
            explained
                .message
                .contains("The final image passes although blur_h fails on its own"),
            "{}",
            explained.message
        );
        assert_eq!(explain_passing_chain(chain.clone(), &[ok]), chain);
    }
}
