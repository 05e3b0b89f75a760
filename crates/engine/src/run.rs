//! Running a built submission on scenes and reading back what it produced: the request, the
//! files the child gets (initial particle states, the isolated passes' inputs, shader copies),
//! the contained run, and each scene's image or the failed check that says why there is none.
//!
//! Below both the stages (`engine.rs`, which runs an executable) and the grading
//! (`grade.rs`, which compares what came back); `grade::run_scenes`, `grade::CheckOptions` and
//! the rest are re-exported there under their old paths.

use crate::cargo_build;
use crate::course::{ExerciseSpec, SceneSpec};
use crate::diagnostic::Diagnostic;
use crate::gpu_errors::VertexFacts;
use crate::plan;
use crate::reference::References;
use crate::report::CheckResult;
use crate::report::Diagnosis;
use crate::submission::Submission;
use crate::workspace::Workspace;
use crate::{images, runner};
use anyhow::bail;
use headless::protocol::{Request, SceneOutcome, PROTOCOL_VERSION};
use headless::AdapterChoice;
use image::RgbaImage;
use std::time::Duration;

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
    // What the Rust's vertex layout says, so that a wgpu error naming counts (a draw beyond
    // the vertex buffer) can tell a wrong stride from a wrong draw (`gpu_errors`). Read only
    // when wgpu reported an error: a clean run (bench and tradeoff run one build many times)
    // parses no Rust.
    let any_gpu_error =
        run.response.iter().flat_map(|r| &r.scenes).any(|s| {
            let (SceneOutcome::Rendered { gpu_errors, .. }
            | SceneOutcome::Panicked { gpu_errors, .. }) = &s.outcome;
            !gpu_errors.is_empty()
        });
    let facts = if any_gpu_error {
        vertex_facts(exercise, submission)
    } else {
        VertexFacts::default()
    };
    let (images, partial_outputs) = scenes
        .iter()
        .map(|scene| scene_image(scene, &run, submission, &facts))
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

/// The submission's vertex layout as the interface check reads it (literals only).
fn vertex_facts(exercise: &ExerciseSpec, submission: &Submission) -> VertexFacts {
    let (files, _) = submission.read(exercise);
    VertexFacts::read(&crate::interface::RustSide::of_submission(&files))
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

/// Reads one scene's raw output, or the failed check that says why there is none, with the
/// named outputs that came back even so ([`Rendered::partial_outputs`]).
fn scene_image(
    scene: &SceneSpec,
    run: &runner::RunOutcome,
    submission: &Submission,
    facts: &VertexFacts,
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
            check.diagnostics = gpu_diagnostics(gpu_errors, facts);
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
                    Err(Box::new(with_limit(
                        gpu_failure(check, gpu_errors, facts),
                        run,
                    ))),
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
fn gpu_failure(check: CheckResult, gpu_errors: &[String], facts: &VertexFacts) -> CheckResult {
    let shown = gpu_diagnostics(gpu_errors, facts);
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
fn gpu_diagnostics(errors: &[String], facts: &VertexFacts) -> Vec<Diagnostic> {
    crate::gpu_errors::translate_all_with(errors, 4, facts)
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
