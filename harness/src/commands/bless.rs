//! `bless EX`: render the solution and write its outputs as the references, saying what changed.
//! Nothing else ever writes `reference/`.

use super::{harness_failure, PASSED};
use crate::cargo_build;
use crate::course::Course;
use crate::diagnostic::Severity;
use crate::grade::{self, CheckOptions};
use crate::reference::{relative_path, BlessChange, References};
use crate::render::Format;
use crate::submission::Submission;
use crate::wgsl;
use crate::workspace::Workspace;
use anyhow::{bail, Context};
use std::process::ExitCode;

/// Blesses the given exercises.
pub fn run(exercises: &[String], options: &CheckOptions) -> ExitCode {
    match bless_all(exercises, options) {
        Ok(()) => ExitCode::from(PASSED),
        Err(e) => harness_failure(&e, Format::Text),
    }
}

fn bless_all(exercises: &[String], options: &CheckOptions) -> anyhow::Result<()> {
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let mut references = References::open(&workspace.reference())?;
    for id in exercises {
        let exercise = course.exercise(id)?;
        let submission = Submission::at(&workspace, &workspace.solutions().join(id));
        let (files, missing) = submission.read(exercise);
        if let Some(d) = missing.first() {
            bail!("cannot bless {id}: {}", d.message);
        }
        for file in files.iter().filter(|f| f.relative.ends_with(".wgsl")) {
            let outcome = wgsl::check_wgsl(&file.display, &file.bytes);
            if let Some(d) = outcome
                .diagnostics
                .iter()
                .find(|d| d.severity == Severity::Error)
            {
                bail!(
                    "cannot bless {id}: {} is invalid: {}",
                    file.display,
                    d.message
                );
            }
        }
        let build = cargo_build::build(&workspace, id, &submission, &files, options.quiet)?;
        let Some(binary) = build.binary else {
            let first = build
                .diagnostics
                .first()
                .map(|d| d.rendered.clone())
                .or(build.cargo_error)
                .unwrap_or_default();
            bail!("cannot bless {id}: the solution does not build:\n{first}");
        };
        let key = grade::output_label(&workspace, exercise, &submission);
        // A chain's passes are blessed from the chained run: these are the references the
        // isolated passes are fed when grading.
        let scenes: Vec<_> = exercise
            .scenes
            .iter()
            .cloned()
            .map(|mut s| {
                s.chained_only = true;
                s
            })
            .collect();
        let rendered = grade::run_scenes(
            &workspace,
            exercise,
            &submission,
            &binary,
            &key,
            &scenes,
            options,
        )?;
        let adapter = rendered
            .adapter
            .context("the solution's run reported no adapter")?;
        for (scene, image) in exercise.scenes.iter().zip(rendered.images) {
            // Particle scenes are graded from the submission's own buffer: no reference image.
            if scene.compare == crate::course::CompareMode::Points {
                image.map_err(|check| {
                    anyhow::anyhow!("cannot bless {id}/{}: {}", scene.name, check.message)
                })?;
                continue;
            }
            let output = image.map_err(|check| {
                anyhow::anyhow!("cannot bless {id}/{}: {}", scene.name, check.message)
            })?;
            for (name, stage) in stage_images(scene, &output)? {
                let change = references.bless(id, &name, &stage, &adapter)?;
                println!(
                    "reference/{}  {}",
                    relative_path(id, &name),
                    describe(change)
                );
            }
            let image = output.image;
            let change = references.bless(id, &scene.name, &image, &adapter)?;
            println!(
                "reference/{}  {}",
                relative_path(id, &scene.name),
                describe(change)
            );
        }
        println!("blessed {id} on {} ({})", adapter.name, adapter.driver_info);
    }
    references.save()?;
    println!("wrote reference/{}", crate::reference::MANIFEST_FILE);
    Ok(())
}

/// What blessing did to one reference, in words.
fn describe(change: BlessChange) -> String {
    match change {
        BlessChange::New => "new".to_string(),
        BlessChange::Unchanged => "unchanged".to_string(),
        BlessChange::Changed { ssim: Some(s) } => {
            format!("changed (SSIM {s:.6} against the old reference)")
        }
        BlessChange::Changed { ssim: None } => "changed".to_string(),
    }
}

/// A post-processing scene's stage references (Exercise 6): the framework's scene and every
/// pass's output but the last (which is the scene's image), by reference name.
fn stage_images(
    scene: &crate::course::SceneSpec,
    output: &grade::SceneOutput,
) -> anyhow::Result<Vec<(String, image::RgbaImage)>> {
    if scene.chain.is_empty() {
        return Ok(Vec::new());
    }
    let image = |stage: &str| -> anyhow::Result<image::RgbaImage> {
        let bytes = output
            .outputs
            .get(stage)
            .with_context(|| format!("the solution's {} returned no {stage} output", scene.name))?;
        crate::images::from_raw(scene.width, scene.height, bytes.clone())
            .map_err(|e| anyhow::anyhow!("the solution's {} {stage} output: {e}", scene.name))
    };
    let mut stages = vec![(format!("{}.scene", scene.name), image("scene")?)];
    for (k, pass) in scene.chain.iter().enumerate().take(scene.chain.len() - 1) {
        stages.push((scene.stage_reference(k), image(pass)?));
    }
    Ok(stages)
}
