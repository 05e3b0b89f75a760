//! `diff EX [--submission DIR]`: renders a submission (default `exercises/EX`) and the solution
//! as `check` does, and writes one HTML report (`crate::diff`) with every scene's outputs beside
//! the committed reference, heatmaps, the grader's metrics, where buffers differ, and each
//! source file's diff against the solution. Prints the report's path.
//!
//! Exit status as for `check`: 0 every scene passed, 1 the submission did not pass (or did not
//! build: the report then holds the source diff and the reason), 2 the harness could not make
//! the report (no adapter, a tampered reference, a solution that does not render).

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::commands::dev::layout::list_exercise;
use crate::course::{CompareMode, Course, ExerciseSpec, SceneSpec};
use crate::diff::{buffers, group_by_scene, heatmap, html, source, DiffReport, Picture, SceneDiff};
use crate::grade::{self, CheckOptions};
use crate::metric;
use crate::reference::References;
use crate::render::Format;
use crate::report::{CheckResult, Verdict};
use crate::submission::Submission;
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use image::RgbaImage;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Largest source file the report reads, as the grader's own limit.
const MAX_SOURCE_BYTES: u64 = 4 * 1024 * 1024;

/// Runs `diff`.
pub fn run(exercise: &str, submission: Option<&Path>, options: &CheckOptions) -> ExitCode {
    match diff(exercise, submission, options) {
        Ok((path, passed)) => {
            println!("report: {}", path.display());
            ExitCode::from(if passed { PASSED } else { NOT_PASSED })
        }
        Err(e) => harness_failure(&e, Format::Text),
    }
}

/// Makes the report; returns its path and whether the submission passed every scene.
fn diff(
    id: &str,
    folder: Option<&Path>,
    options: &CheckOptions,
) -> anyhow::Result<(PathBuf, bool)> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let exercise = course.exercise(id)?;
    let instance = headless::gpu::vulkan_instance();
    if let Err(e) = headless::gpu::select_adapter(&instance, &options.adapter) {
        bail!("{e}");
    }
    drop(instance);
    let references = References::open(&workspace.reference())?;
    let expected: Vec<RgbaImage> = exercise
        .scenes
        .iter()
        .map(|s| grade::expected_image(&references, id, s))
        .collect::<anyhow::Result<_>>()?;
    let dir = folder
        .map(Path::to_path_buf)
        .unwrap_or_else(|| workspace.exercises().join(id));
    let submission = Submission::at(&workspace, &dir);
    let solution = Submission::at(&workspace, &workspace.solutions().join(id));
    if !options.quiet {
        eprintln!("rendering {}…", solution.display);
    }
    // Both folders take the path `check` takes (`engine.rs`), so a submission that stops at a
    // stage stops there for the reason its report gives.
    let render = |folder: &Submission| {
        crate::engine::render(&workspace, exercise, folder, &exercise.scenes, options)
    };
    let solution_render = match render(&solution)? {
        Ok(r) => r,
        Err(why) => bail!(
            "the solution of {id} does not render, so there is nothing to compare with: {why} \
             (run `cargo run -p harness -- check {id} --solution`)"
        ),
    };
    if !options.quiet {
        eprintln!("rendering {}…", submission.display);
    }
    let submission_render = render(&submission)?;
    let label = grade::output_label(&workspace, exercise, &submission);
    let work = workspace
        .kata()
        .join("diff")
        .join(format!("{label}-artifacts"));
    let (scenes, passed) = match &submission_render {
        Ok(rendered) => {
            let checks = grade::grade_scenes(
                &workspace,
                &references,
                exercise,
                &exercise.scenes,
                rendered,
                &expected,
                &work,
            )?;
            let groups = group_by_scene(checks);
            let passed = groups.iter().flatten().all(|c| c.passed || c.bonus);
            let scenes = exercise
                .scenes
                .iter()
                .enumerate()
                .map(|(i, scene)| {
                    scene_diff(
                        scene,
                        &rendered.images[i],
                        &solution_render.images[i],
                        &expected[i],
                        groups.get(i).map(Vec::as_slice).unwrap_or(&[]),
                    )
                })
                .collect();
            (scenes, passed)
        }
        Err(why) => {
            let scenes = exercise
                .scenes
                .iter()
                .enumerate()
                .map(|(i, scene)| {
                    let not_run = Err(Box::new(
                        crate::plan::scene_image(scene).fail(why.to_string()),
                    ));
                    let mut d = scene_diff(
                        scene,
                        &not_run,
                        &solution_render.images[i],
                        &expected[i],
                        &[],
                    );
                    d.verdict = "skipped".into();
                    d
                })
                .collect();
            (scenes, false)
        }
    };
    let _ = std::fs::remove_dir_all(&work);
    let mut summary = vec![format!(
        "{} rendered beside {} and the committed references in reference/{id}/.",
        submission.display, solution.display
    )];
    if let Err(why) = &submission_render {
        summary.push(format!("The submission was not run: {why}"));
    }
    if let Some(adapter) = &solution_render.adapter {
        summary.push(format!(
            "Rendered on {} ({}).",
            adapter.name, adapter.driver_info
        ));
    }
    let report = DiffReport {
        title: format!(
            "{id} {}: {} against the solution",
            exercise.title, submission.display
        ),
        summary,
        scenes,
        sources: sources(exercise, &submission.dir, &solution.dir),
    };
    for scene in &report.scenes {
        println!("  {} {}", scene.verdict, scene.title);
    }
    let path = write(&workspace, &label, &report)?;
    Ok((path, passed))
}

/// Writes a report as `target/kata/diff/NAME.html` and returns its absolute path.
pub fn write(workspace: &Workspace, name: &str, report: &DiffReport) -> anyhow::Result<PathBuf> {
    let dir = workspace.kata().join("diff");
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(format!("{name}.html"));
    let partial = dir.join(format!("{name}.html.{}.partial", std::process::id()));
    std::fs::write(&partial, html::render(report)?)
        .with_context(|| format!("writing {}", partial.display()))?;
    std::fs::rename(&partial, &path).with_context(|| format!("writing {}", path.display()))?;
    Ok(path)
}

fn verdict_word(verdict: Verdict) -> &'static str {
    match verdict {
        Verdict::Pass => "pass",
        Verdict::Fail => "fail",
        Verdict::Skipped => "skipped",
    }
}

/// One scene of the report.
fn scene_diff(
    scene: &SceneSpec,
    submission: &grade::SceneImage,
    solution: &grade::SceneImage,
    reference: &RgbaImage,
    checks: &[CheckResult],
) -> SceneDiff {
    let title = checks
        .first()
        .map(|c| c.title.clone())
        .unwrap_or_else(|| format!("scene {} ({}x{})", scene.name, scene.width, scene.height));
    let has_reference = scene.compare != CompareMode::Points;
    let mut pictures = Vec::new();
    let mut metrics = Vec::new();
    let sub = submission.as_ref().map_err(|c| c.message.clone());
    let sol = solution.as_ref().map_err(|c| c.message.clone());
    pictures.push(match &sub {
        Ok(o) => Picture::new("submission", o.image.clone()),
        Err(why) => Picture::absent("submission", why.clone()),
    });
    pictures.push(match &sol {
        Ok(o) => Picture::new("solution", o.image.clone()),
        Err(why) => Picture::absent("solution", why.clone()),
    });
    if has_reference {
        pictures.push(Picture::new("committed reference", reference.clone()));
    } else {
        pictures.push(Picture::absent(
            "committed reference",
            "none: this scene is graded from the submission's own particle buffer",
        ));
    }
    if let Ok(s) = &sub {
        let mut against = Vec::new();
        if has_reference {
            against.push(("the reference", reference));
        }
        if let Ok(o) = &sol {
            against.push(("the solution", &o.image));
        }
        for (what, other) in against {
            let (map, stats) = heatmap::heatmap(&s.image, other);
            pictures.push(Picture::new(format!("difference from {what}"), map));
            metrics.push((
                format!("pixels differing from {what}"),
                format!(
                    "{} of {} (largest channel difference {} levels)",
                    stats.differing, stats.total, stats.max
                ),
            ));
            if let Ok(ssim) = metric::ssim::ssim_rgb(&s.image, other) {
                metrics.push((
                    format!("SSIM against {what} (whole image, lowest channel)"),
                    format!("{:.4}", ssim.score()),
                ));
            }
        }
    }
    if let Some(check) = checks.first() {
        for m in &check.metrics {
            metrics.push((format!("grader: {}", m.name), format!("{:.4}", m.value)));
        }
    }
    let buffers = buffer_summaries(scene, &sub, &sol);
    // The scene fails when any of its checks does (a particle scene's image may pass while its
    // buffer check fails).
    let (verdict, message) = match checks.first() {
        Some(c)
            if c.verdict == Verdict::Pass && checks.iter().any(|o| o.verdict != Verdict::Pass) =>
        {
            ("fail".to_string(), c.message.clone())
        }
        Some(c) => (verdict_word(c.verdict).to_string(), c.message.clone()),
        None => match &sub {
            Err(why) => ("fail".to_string(), why.clone()),
            Ok(_) => ("not graded".to_string(), String::new()),
        },
    };
    SceneDiff {
        name: scene.name.clone(),
        title,
        verdict,
        message,
        pictures,
        metrics,
        checks: checks
            .iter()
            .skip(1)
            .map(|c| {
                (
                    c.title.clone(),
                    verdict_word(c.verdict).to_string(),
                    c.message.clone(),
                )
            })
            .collect(),
        buffers,
    }
}

fn buffer_summaries(
    scene: &SceneSpec,
    sub: &Result<&grade::SceneOutput, String>,
    sol: &Result<&grade::SceneOutput, String>,
) -> Vec<buffers::BufferSummary> {
    let mut names: Vec<&String> = Vec::new();
    for output in [sub, sol].into_iter().flatten() {
        for name in output.outputs.keys() {
            if !names.contains(&name) {
                names.push(name);
            }
        }
    }
    names.sort_by_key(|n| {
        // step2 before step10.
        let digits: String = n.chars().filter(char::is_ascii_digit).collect();
        (
            n.trim_end_matches(|c: char| c.is_ascii_digit()).to_string(),
            digits.parse::<u64>().unwrap_or(0),
        )
    });
    let get = |o: &Result<&grade::SceneOutput, String>, name: &str| -> Option<Vec<u8>> {
        o.as_ref().ok().and_then(|o| o.outputs.get(name).cloned())
    };
    names
        .into_iter()
        .map(|name| {
            let (a, b) = (get(sub, name), get(sol, name));
            if scene.simulation.is_some() {
                buffers::particles(name, a.as_deref(), b.as_deref())
            } else {
                buffers::bytes(name, a.as_deref(), b.as_deref())
            }
        })
        .collect()
}

/// The source files of both folders, each diffed against the solution.
fn sources(exercise: &ExerciseSpec, submission: &Path, solution: &Path) -> Vec<source::SourceDiff> {
    let solution_files = list_exercise(solution, exercise).sources;
    let mut files = solution_files.clone();
    for file in list_exercise(submission, exercise).sources {
        if !files.contains(&file) {
            files.push(file);
        }
    }
    // Shaders first: the WGSL diff is what the report is mostly read for.
    files.sort_by_key(|f| (!f.ends_with(".wgsl"), f.clone()));
    files
        .into_iter()
        .map(|file| {
            match (
                read_text(&solution.join(&file)),
                read_text(&submission.join(&file)),
            ) {
                (Some(sol), Some(sub)) => source::diff(&file, &sol, &sub),
                (None, Some(_)) => source::unavailable(&file, "only the submission has this file"),
                (Some(_), None) => source::unavailable(&file, "the submission has no such file"),
                (None, None) => source::unavailable(&file, "cannot be read"),
            }
        })
        .collect()
}

/// A text file, lossily decoded, if it exists and is of sane size.
fn read_text(path: &Path) -> Option<String> {
    let meta = std::fs::metadata(path).ok()?;
    if !meta.is_file() || meta.len() > MAX_SOURCE_BYTES {
        return None;
    }
    std::fs::read(path)
        .ok()
        .map(|b| String::from_utf8_lossy(&b).into_owned())
}
