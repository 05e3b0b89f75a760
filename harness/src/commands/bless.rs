//! `bless EX…`: render the solution and write its outputs as the references. Before anything is
//! written it shows what would change: per reference `new`, `unchanged` or `changed` with the
//! SSIM and the pixels that differ from the committed one, and a diff report (new render beside
//! the committed reference, with a heatmap) under `target/kata/diff/`. It writes only with
//! `--yes`, or after a y/N confirmation when stdin is a terminal; otherwise it exits 1 saying to
//! rerun with `--yes`. Nothing else ever writes `reference/`. Each SSIM scene's margin against
//! simple wrong images is shown too (`margin.rs`).

use super::{harness_failure, NOT_PASSED, PASSED};
use crate::course::{CompareMode, Course};
use crate::diff::{heatmap, DiffReport, Picture, SceneDiff};
use crate::engine;
use crate::grade::{self, CheckOptions};
use crate::reference::{relative_path, sha256_hex, ReferenceEntry, References, MANIFEST_FILE};
use crate::render::Format;
use crate::submission::Submission;
use crate::workspace::Workspace;
use anyhow::Context;
use headless::protocol::AdapterReport;
use image::RgbaImage;
use std::io::{BufRead, IsTerminal, Write};
use std::process::ExitCode;

/// One reference as the solution renders it now.
struct Pending {
    exercise: String,
    scene: String,
    image: RgbaImage,
    adapter: AdapterReport,
    /// The file or its manifest entry would change.
    changes: bool,
}

/// Blesses the given exercises; `yes` writes without asking.
pub fn run(exercises: &[String], options: &CheckOptions, yes: bool) -> ExitCode {
    let workspace = Workspace::locate();
    let pending = match preview(&workspace, exercises, options) {
        Ok(p) => p,
        Err(e) => return harness_failure(&e, Format::Text),
    };
    let changing = pending.iter().filter(|p| p.changes).count();
    if changing == 0 {
        println!("nothing to write: every reference and its manifest entry is unchanged");
        return ExitCode::from(PASSED);
    }
    let go = yes || (std::io::stdin().is_terminal() && confirm(changing));
    if !go {
        println!(
            "nothing written: {changing} reference(s) would change. Look at the report above, \
             then rerun with --yes to write them (`cargo run -p harness -- bless {} --yes`)",
            exercises.join(" ")
        );
        return ExitCode::from(NOT_PASSED);
    }
    match write(&workspace, &pending) {
        Ok(()) => ExitCode::from(PASSED),
        Err(e) => harness_failure(&e, Format::Text),
    }
}

/// Asks on the terminal; anything but y/yes is no.
fn confirm(changing: usize) -> bool {
    print!("write {changing} reference(s) and reference/{MANIFEST_FILE}? [y/N] ");
    let _ = std::io::stdout().flush();
    let mut answer = String::new();
    if std::io::stdin().lock().read_line(&mut answer).is_err() {
        return false;
    }
    matches!(answer.trim().to_ascii_lowercase().as_str(), "y" | "yes")
}

fn write(workspace: &Workspace, pending: &[Pending]) -> anyhow::Result<()> {
    let mut references = References::open(&workspace.reference())?;
    for p in pending {
        references.bless(&p.exercise, &p.scene, &p.image, &p.adapter)?;
    }
    references.save()?;
    println!(
        "wrote {} reference(s) and reference/{MANIFEST_FILE}",
        pending.iter().filter(|p| p.changes).count()
    );
    Ok(())
}

/// Renders every exercise's solution and prints, per reference, what blessing would change,
/// with a diff report per exercise. Writes nothing under `reference/`.
fn preview(
    workspace: &Workspace,
    exercises: &[String],
    options: &CheckOptions,
) -> anyhow::Result<Vec<Pending>> {
    let course = Course::load()?;
    let references = References::open(&workspace.reference())?;
    let mut pending = Vec::new();
    for id in exercises {
        let exercise = course.exercise(id)?;
        let submission = Submission::at(workspace, &workspace.solutions().join(id));
        // A chain's passes are blessed from the chained run: these are the references the
        // isolated passes are fed when grading.
        let chained: Vec<_> = exercise
            .scenes
            .iter()
            .cloned()
            .map(|mut s| {
                s.chained_only = true;
                s
            })
            .collect();
        // The path `check` takes (`engine.rs`): a solution that stops at a stage stops for the
        // reason `check --solution` gives.
        let rendered = engine::render(workspace, exercise, &submission, &chained, options)?
            .map_err(|stopped| anyhow::anyhow!("cannot bless {id}: {stopped:#}"))?;
        let adapter = rendered
            .adapter
            .clone()
            .context("the solution's run reported no adapter")?;
        // The scenes' fingerprint is part of what a bless records: a changed or unrecorded one
        // is a change to write even when every image is the same.
        let scene_file_stale = match crate::integrity::fingerprint(id) {
            Some(hash) => {
                let recorded = references.manifest().fingerprints.get(id.as_str());
                if recorded != Some(&hash) {
                    let what = if recorded.is_some() { "changed" } else { "new" };
                    println!("reference/{MANIFEST_FILE}  fingerprint of {id}'s scenes {what}");
                }
                recorded != Some(&hash)
            }
            None => false,
        };
        // Every scene must render, particle scenes too (graded from the submission's own
        // buffer, they have no reference image).
        let outputs = rendered
            .every_scene(&chained)
            .map_err(|failed| anyhow::anyhow!("cannot bless {id}: {failed}"))?;
        let mut scenes = Vec::new();
        for (scene, output) in exercise.scenes.iter().zip(outputs) {
            if scene.compare == CompareMode::Points {
                continue;
            }
            let mut images = stage_images(scene, &output)?;
            images.push((scene.name.clone(), output.image));
            for (name, image) in images {
                let relative = relative_path(id, &name);
                let png = crate::images::png_bytes(&image)?;
                let entry = ReferenceEntry {
                    exercise: id.clone(),
                    scene: name.clone(),
                    width: image.width(),
                    height: image.height(),
                    sha256: sha256_hex(&png),
                    adapter: adapter.clone(),
                    wgpu: crate::WGPU_VERSION.to_string(),
                };
                let old_bytes = std::fs::read(workspace.reference().join(&relative)).ok();
                let old = old_bytes
                    .as_deref()
                    .and_then(|b| image::load_from_memory(b).ok())
                    .map(|i| i.to_rgba8());
                let same_file = old_bytes.as_deref().map(sha256_hex) == Some(entry.sha256.clone());
                let same_entry = references.manifest().references.get(&relative) == Some(&entry);
                let (what, mut diff) = describe(&image, old.as_ref(), same_file, same_entry);
                println!("reference/{relative}  {what}");
                // How far simple wrong images fall below the pass mark (commands/margin.rs).
                if scene.compare == CompareMode::Ssim && name == scene.name {
                    diff.extend(super::margin::preview(
                        &format!("{id}/{name}"),
                        &image,
                        scene.pass_mark(),
                    ));
                }
                scenes.push(scene_diff(&name, &what, image.clone(), old, diff));
                pending.push(Pending {
                    exercise: id.clone(),
                    scene: name,
                    image,
                    adapter: adapter.clone(),
                    changes: !(same_file && same_entry) || scene_file_stale,
                });
            }
        }
        println!(
            "rendered {id} on {} ({})",
            adapter.name, adapter.driver_info
        );
        if !scenes.is_empty() {
            let report = DiffReport {
                title: format!(
                    "bless {id}: the solution's render against the committed references"
                ),
                summary: vec![format!(
                    "Rendered {} on {} ({}); nothing under reference/ has been written yet.",
                    submission.display, adapter.name, adapter.driver_info
                )],
                scenes,
                sources: Vec::new(),
            };
            let path = super::diff::write(workspace, &format!("bless-{id}"), &report)?;
            println!("report: {}", path.display());
        }
    }
    Ok(pending)
}

/// What blessing one scene would do, in words, and the metrics for the report.
fn describe(
    new: &RgbaImage,
    old: Option<&RgbaImage>,
    same_file: bool,
    same_entry: bool,
) -> (String, Vec<(String, String)>) {
    let Some(old) = old else {
        return ("new".into(), Vec::new());
    };
    let mut metrics = Vec::new();
    let ssim = crate::metric::ssim::ssim_rgb(old, new)
        .map(|s| s.score())
        .ok();
    if let Some(s) = ssim {
        metrics.push((
            "SSIM against the committed reference (lowest channel)".into(),
            format!("{s:.6}"),
        ));
    }
    let (_, stats) = heatmap::heatmap(new, old);
    metrics.push((
        "pixels differing from the committed reference".into(),
        format!(
            "{} of {} (largest channel difference {} levels)",
            stats.differing, stats.total, stats.max
        ),
    ));
    let what = match (same_file, same_entry, ssim) {
        (true, true, _) => "unchanged".to_string(),
        (true, false, _) => {
            "unchanged image; its manifest entry (adapter or wgpu version) would be updated"
                .to_string()
        }
        (false, _, Some(s)) => format!(
            "changed (SSIM {s:.6} against the committed reference; {} of {} pixels differ)",
            stats.differing, stats.total
        ),
        (false, _, None) => format!(
            "changed (size {}x{} instead of {}x{})",
            new.width(),
            new.height(),
            old.width(),
            old.height()
        ),
    };
    (what, metrics)
}

fn scene_diff(
    name: &str,
    what: &str,
    new: RgbaImage,
    old: Option<RgbaImage>,
    metrics: Vec<(String, String)>,
) -> SceneDiff {
    let verdict = what.split([' ', ';']).next().unwrap_or(what).to_string();
    let mut pictures = vec![];
    match old {
        Some(old) => {
            let (map, _) = heatmap::heatmap(&new, &old);
            pictures.push(Picture::new("new render (solution)", new));
            pictures.push(Picture::new("committed reference", old));
            pictures.push(Picture::new("difference", map));
        }
        None => {
            pictures.push(Picture::new("new render (solution)", new));
            pictures.push(Picture::absent("committed reference", "none yet"));
        }
    }
    SceneDiff {
        name: name.to_string(),
        title: format!("reference/…/{name}.png"),
        verdict,
        message: what.to_string(),
        pictures,
        metrics,
        checks: Vec::new(),
        buffers: Vec::new(),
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
