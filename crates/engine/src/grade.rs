//! The flow of one check: files, WGSL, build, run, compare, report.

use crate::check_id::CheckId;
use crate::compare::{colour, picture};
use crate::course::{CompareMode, DiagnosisFamily, ExerciseSpec, SceneSpec};
use crate::plan::{self, Plan};
use crate::reference::References;
use crate::report::Diagnosis;
use crate::report::{Artifact, CheckResult, GradeReport, Timings, Verdict};
use crate::submission::Submission;
use crate::workspace::Workspace;
use crate::{hidden, images};
use anyhow::bail;
use image::RgbaImage;
use std::time::Instant;

// Running a built submission and reading its scenes back (`run.rs`), and the checks of the
// stages before the run (`gates.rs`): modules below both this one and the stages
// (`engine.rs`), re-exported so `grade::run_scenes`, `grade::CheckOptions`,
// `grade::shader_checks` and the rest are what they were.
pub use crate::gates::shader_checks;
pub use crate::run::{output_label, run_scenes, CheckOptions, Rendered, SceneImage, SceneOutput};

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
    let mut grader_failed = None;
    if let Ok(executable) = &executable {
        // Exercise 5's CPU reference, computed while the child runs (`simulation.rs`).
        let mut speculation = crate::simulation::Speculation::start(&scenes);
        let rendered = executable.run(workspace, exercise, &scenes, options)?;
        speculation.finish(rendered.images.iter().any(|i| i.is_ok()));
        timings.run_ms = rendered.duration.as_millis() as u64;
        adapter = rendered.adapter.clone();
        let out_dir = workspace.kata().join("out").join(executable.label());
        let (scene_checks, failed) = comparing(|| {
            let mut scene_checks = grade_scenes(
                workspace, references, exercise, &scenes, &rendered, &expected, &out_dir,
            )?;
            // Nothing drawn: the source tells a culled triangle from one at w = 0.
            // (After the exercise's own hints, which `grade_scenes` applied: evidence from the
            // source is more specific than any hint written in advance.)
            crate::compare::clues::refine(&mut scene_checks, &files);
            Ok(scene_checks)
        })?;
        grader_failed = failed;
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
    let checks = plan.assemble(checks, |stage| match (&grader_failed, stage) {
        (Some(why), plan::Stage::Scenes) => why.clone(),
        _ => crate::engine::not_run(stopped, stage),
    })?;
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
    // Exercise 7: how the student's edge band changes with the glyph's size, from every fill
    // scene (compare/sdf.rs); one scene cannot tell a fixed band from a wrong factor on fwidth.
    let sdf = exercise.diagnoses(DiagnosisFamily::Sdf);
    let band_scaling = sdf
        .then(|| {
            let bands: Vec<_> = scenes
                .iter()
                .zip(images)
                .zip(expected)
                .filter_map(|((s, i), e)| {
                    let image = &i.as_ref().ok()?.image;
                    crate::compare::sdf::measure(true, s.variant.as_deref(), image, e)
                })
                .collect();
            crate::compare::sdf::scaling(&bands)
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
                    sdf,
                    band_scaling,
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

/// Runs the comparisons, catching a panic in them: a comparator's bug must not take the
/// report with it (in `check --all`, every exercise's report). The scene checks are then "not
/// graded" with the reason, which says whose bug it is; the files, shader and build checks
/// keep their verdicts. (Found while writing `mirror_repeated`: an index underflow ended the
/// whole run with "the harness crashed".)
fn comparing(
    compare: impl FnOnce() -> anyhow::Result<Vec<CheckResult>>,
) -> anyhow::Result<(Vec<CheckResult>, Option<String>)> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(compare)) {
        Ok(checks) => Ok((checks?, None)),
        Err(payload) => {
            let what = panic_text(payload.as_ref());
            Ok((
                Vec::new(),
                Some(format!(
                    "Not graded: the grader failed while comparing the scenes ({what}). This is a \
                     bug in the grader, not in your submission: please report it with the \
                     command you ran."
                )),
            ))
        }
    }
}

/// A caught panic's message (`panic!` gives a `&str` or a `String`; anything else is empty).
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// An image check's message as its headline ("Differs from ...: similarity X, needs Y (...).")
/// and the explanation after it; no explanation for other messages.
fn split_headline(message: &str) -> (&str, Option<&str>) {
    match message.find(". ") {
        Some(end) if message.starts_with("Differs from") => {
            (&message[..=end], Some(message[end + 2..].trim()))
        }
        _ => (message, None),
    }
}

/// One cause, said once: a failed check with the same kind, diagnosis and hints as an earlier
/// one (ex5's wrong bounce axis fails every particle scene alike) keeps its own figures but
/// points at the first for the explanation, instead of repeating it.
fn said_once(mut checks: Vec<CheckResult>) -> Vec<CheckResult> {
    // (kind, code, hints, scene, the explanation after the headline) of each first failure.
    let mut first: Vec<(&'static str, Diagnosis, Vec<String>, String, String)> = Vec::new();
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
            .find(|(k, d, h, _, _)| *k == kind && *d == code && same_hints(h))
        {
            Some((_, _, _, at, explained)) => {
                // The figures stay; the cause and the hints are above. A particle check's first
                // sentence holds its figures and the rest the first bad particle, which says
                // nothing new. An image check's first sentence ("Differs from the reference:
                // similarity 0.86, needs 0.99 (...).") holds its scene's own figures; the rest
                // is dropped only where it is the explanation above word for word (student
                // trial: ex4's sRGB explanation printed three times), and kept where it measures
                // this scene (ex7's band at 1800 px across, a size where no pixel is partly
                // covered). Other messages are their scene's alone.
                let (head, rest) = split_headline(&check.message);
                let figures = match (kind, check.message.find(". ")) {
                    ("particles", Some(end)) => check.message[..=end].to_string(),
                    _ if rest.is_some() && rest == Some(explained.as_str()) => head.to_string(),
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
            None => {
                let explained = split_headline(&check.message).1.unwrap_or("").to_string();
                first.push((kind, code, check.hints.clone(), scene, explained))
            }
        }
    }
    checks
}

/// A scene that failed while an `interface:` check failed: that check already showed the
/// mismatch at both places with file and line, and is the likely cause. A scene wgpu refused
/// says so in one line; any other failure (a colour attribute read as two floats draws a
/// darker picture) keeps its figures but names the mismatch as the cause, and drops hints that
/// would send the student to what the mismatch explains (the vertex colours, the draw).
fn blamed_on_interface(mut check: CheckResult, interface: Option<&str>) -> CheckResult {
    let Some(title) = interface else {
        return check;
    };
    // A named output (Exercise 4's checkerboard bytes) is the Rust's own computation, which
    // no layout mismatch changes: it is judged on its own.
    let drawn = matches!(
        check.name,
        CheckId::Scene(_) | CheckId::Particles(_) | CheckId::Stage { .. }
    );
    if check.verdict != Verdict::Fail || !drawn {
        return check;
    }
    if check.diagnosis != Some(Diagnosis::GpuValidationError) {
        // Already pointing at an earlier scene that says it (`said_once`).
        if check.message.contains(SAME_MISTAKE) {
            return check;
        }
        // The cause leads: the figures after it describe what the mismatch drew.
        check.message = format!(
            "The mismatch under \"{title}\" above is the likely cause of this scene's failure: fix it first. {}",
            check.message.trim_start()
        );
        check.hints = vec![format!(
            "Make the shader and the Rust agree as \"{title}\" says, then check again: this scene's figures may then change."
        )];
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

#[cfg(test)]
mod stage_tests {
    //! The gates `check` fills through `engine.rs`, and what the plan says of the checks after
    //! a gate that stopped the run.
    use super::*;
    use crate::course::Course;
    use headless::AdapterChoice;
    use std::time::Duration;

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

#[cfg(test)]
mod tests {
    use super::*;

    fn image_check(scene: &str) -> CheckResult {
        CheckResult::new(
            format!("scene:{scene}").as_str(),
            format!("scene {scene}"),
            2.0,
        )
        .fail(format!(
            "Differs from the reference: similarity 0.85, needs 0.99 (SSIM, {scene}). The \
                 texture is not an sRGB format."
        ))
        .diagnose(Diagnosis::SrgbEncodedTwice)
        .hint("Create the texture with an sRGB format.")
    }

    #[test]
    fn a_mistake_is_explained_once_and_later_scenes_keep_their_figures() {
        let checks = said_once(vec![image_check("quad"), image_check("repeat")]);
        assert!(checks[0].message.contains("not an sRGB format"));
        assert_eq!(checks[0].hints.len(), 1);
        assert_eq!(
            checks[1].message,
            "Differs from the reference: similarity 0.85, needs 0.99 (SSIM, repeat). The same \
             mistake as scene quad: see its explanation above."
        );
        assert!(checks[1].hints.is_empty());
        assert_eq!(checks[1].diagnosis, Some(Diagnosis::SrgbEncodedTwice));
    }

    #[test]
    fn a_comparator_that_panics_leaves_its_checks_not_graded_and_says_whose_bug_it_is() {
        let (checks, why) = comparing(|| panic!("index out of bounds")).unwrap();
        assert!(checks.is_empty());
        let why = why.unwrap();
        assert!(why.contains("(index out of bounds)"), "{why}");
        assert!(
            why.contains("a bug in the grader, not in your submission"),
            "{why}"
        );
        let (checks, why) = comparing(|| Ok(vec![image_check("quad")])).unwrap();
        assert_eq!((checks.len(), why), (1, None));
    }

    #[test]
    fn a_later_scene_that_measures_something_of_its_own_keeps_it() {
        let mut huge = image_check("huge");
        huge.message = "Differs from the reference: similarity 0.85, needs 0.99 (SSIM, huge). \
                        The edge is 16 px wide at 1800 px across."
            .into();
        let checks = said_once(vec![image_check("quad"), huge]);
        assert!(
            checks[1].message.contains("16 px wide at 1800 px across")
                && checks[1]
                    .message
                    .ends_with("The same mistake as scene quad: see its explanation above."),
            "{}",
            checks[1].message
        );
        assert!(checks[1].hints.is_empty());
    }
}
