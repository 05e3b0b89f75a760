//! The student's page (`check EX --page`, `watch --page`, `watch --serve`): one self-contained
//! HTML file per exercise under `target/kata/page/`, with the report as the student reads it
//! (each check, its points, diagnosis and hint, in the text report's words) and, for every
//! scene, what the student drew beside what was expected and the difference, pixel for pixel.
//!
//! It is the diff report's page ([`crate::diff::shell`]: CSP with a hashed script, `data:`
//! PNGs, the heatmap of [`crate::diff::heatmap`]) made from one grading: the [`GradeReport`]
//! that `check` prints (embedded as JSON, so a test can prove the page and `--format json` are
//! the same object) and the images that grading compared ([`crate::grade::Outputs`]).
//! `live.rs` makes it follow each save; `preview.rs` shows thumbnails in a terminal.

pub mod html;
pub mod live;
pub mod particles;
pub mod preview;

use crate::course::{CompareMode, ExerciseSpec, SceneSpec};
use crate::diff::heatmap;
use crate::grade::{Outputs, SceneImage};
use crate::reference::References;
use crate::report::{CheckResult, GradeReport};
use crate::workspace::Workspace;
use anyhow::Context;
use image::RgbaImage;
use std::path::PathBuf;

/// What `check` and `watch` show besides the text report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct View {
    /// Write the page (`--page`).
    pub page: bool,
    /// Thumbnails in the terminal under failed scenes (`--preview`).
    pub preview: bool,
}

impl View {
    /// Whether the images of a grading must be kept.
    pub fn keeps_images(self) -> bool {
        self.page || self.preview
    }
}

/// One image of a row, or why there is none.
#[derive(Debug, Clone)]
pub struct Shot {
    /// `actual`, `expected`, `difference`, `marked` or `input`: the page's `data-kind`.
    pub kind: &'static str,
    /// The caption.
    pub label: String,
    /// The image.
    pub image: Result<RgbaImage, String>,
}

impl Shot {
    fn new(kind: &'static str, label: impl Into<String>, image: RgbaImage) -> Shot {
        Shot {
            kind,
            label: label.into(),
            image: Ok(image),
        }
    }

    fn absent(kind: &'static str, label: impl Into<String>, why: impl Into<String>) -> Shot {
        Shot {
            kind,
            label: label.into(),
            image: Err(why.into()),
        }
    }
}

/// A row of images side by side: a scene's final image, or one pass of a chain.
#[derive(Debug, Clone)]
pub struct Row {
    /// What the row shows (`final image`, `pass 2: blur_horizontal`).
    pub label: String,
    /// The check whose verdict the row illustrates, by name.
    pub check: Option<String>,
    /// A sentence under the row (what the marks mean).
    pub note: Option<String>,
    /// The images.
    pub shots: Vec<Shot>,
}

/// One scene's pictures.
#[derive(Debug, Clone)]
pub struct ScenePictures {
    /// The scene's name.
    pub name: String,
    /// Its time, for the strip of an animated exercise.
    pub time: f32,
    /// The rows, in order (for a post-processing chain: the chain's order, then the final
    /// image).
    pub rows: Vec<Row>,
}

/// Everything the page shows.
#[derive(Debug, Clone)]
pub struct Page {
    /// The report, as `check` prints it.
    pub report: GradeReport,
    /// Scenes of an animated exercise are shown as one time strip.
    pub animated: bool,
    /// Every scene's pictures, in report order (empty when nothing ran).
    pub scenes: Vec<ScenePictures>,
    /// Live pages carry their generation and reload when `page-status.js` names another.
    pub live: Option<live::Live>,
    /// The file's name (`ex2.html`).
    pub file: String,
}

/// The folder of the pages.
pub fn dir(workspace: &Workspace) -> PathBuf {
    workspace.kata().join("page")
}

/// The page's file name for a grading's output label (`ex2` → `ex2.html`).
pub fn file_name(label: &str) -> String {
    format!("{label}.html")
}

/// Builds the page of one grading.
pub fn build(
    report: &GradeReport,
    exercise: &ExerciseSpec,
    outputs: Option<&Outputs>,
    references: &References,
    label: &str,
) -> Page {
    let scenes = outputs
        .map(|o| {
            o.scenes
                .iter()
                .zip(&o.images)
                .zip(&o.expected)
                .map(|((scene, image), expected)| {
                    let particles_passed = report.checks.iter().any(|c| {
                        c.name == crate::check_id::CheckId::Particles(scene.name.clone())
                            && c.passed
                    });
                    scene_pictures(
                        exercise,
                        scene,
                        image,
                        expected,
                        references,
                        particles_passed,
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    Page {
        report: report.clone(),
        animated: exercise.animated,
        scenes,
        live: None,
        file: file_name(label),
    }
}

/// Writes a page into `target/kata/page/` (atomically: a live page never reads half a file)
/// and returns its absolute path.
pub fn write(workspace: &Workspace, page: &Page) -> anyhow::Result<PathBuf> {
    let dir = dir(workspace);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let path = dir.join(&page.file);
    let partial = dir.join(format!("{}.{}.partial", page.file, std::process::id()));
    std::fs::write(&partial, html::render(page)?)
        .with_context(|| format!("writing {}", partial.display()))?;
    std::fs::rename(&partial, &path).with_context(|| format!("writing {}", path.display()))?;
    Ok(path.canonicalize().unwrap_or(path))
}

/// The three images of a compared picture: yours, expected, and the heatmap between them.
fn compared(actual: &RgbaImage, expected: &RgbaImage, what: &str) -> Vec<Shot> {
    let (map, stats) = heatmap::heatmap(actual, expected);
    vec![
        Shot::new("actual", format!("yours: {what}"), actual.clone()),
        Shot::new("expected", format!("expected: {what}"), expected.clone()),
        Shot::new(
            "difference",
            format!(
                "difference: {} of {} pixels differ, by up to {} levels",
                stats.differing, stats.total, stats.max
            ),
            map,
        ),
    ]
}

fn scene_pictures(
    exercise: &ExerciseSpec,
    scene: &SceneSpec,
    image: &SceneImage,
    expected: &RgbaImage,
    references: &References,
    particles_passed: bool,
) -> ScenePictures {
    let scene_check = format!("scene:{}", scene.name);
    let mut rows = Vec::new();
    let output = match image {
        Ok(output) => output,
        Err(check) => {
            let why = first_sentence(check);
            let mut shots = vec![Shot::absent("actual", "yours", why)];
            if scene.compare != CompareMode::Points {
                shots.push(Shot::new("expected", "expected", expected.clone()));
            }
            rows.push(Row {
                label: "final image".into(),
                check: Some(scene_check),
                note: None,
                shots,
            });
            return ScenePictures {
                name: scene.name.clone(),
                time: scene.time,
                rows,
            };
        }
    };
    if scene.grades_stages() {
        rows.extend(chain_rows(exercise, scene, output, references));
    }
    match scene.compare {
        CompareMode::Points => {
            let mut shots = vec![Shot::new(
                "actual",
                "yours: the render",
                output.image.clone(),
            )];
            let mut note = None;
            match particles::view(scene, &output.outputs, particles_passed) {
                Ok(view) => {
                    shots.push(Shot::new(
                        "expected",
                        format!(
                            "expected: the CPU reference's particles after step {}",
                            view.step
                        ),
                        view.expected,
                    ));
                    shots.push(Shot::new(
                        "marked",
                        format!(
                            "yours after step {}: {} of {} particles out of tolerance",
                            view.step, view.disagree, view.count
                        ),
                        view.marked,
                    ));
                    note = Some(if view.disagree == 0 {
                        format!(
                            "Every particle matches the CPU reference after step {} (the check's \
                             tolerance).",
                            view.step
                        )
                    } else {
                        format!(
                            "Red rings: your particles that the particle check found out of \
                             tolerance after step {} (the first checkpoint that fails); green \
                             points: where the CPU reference has them. Grey: your other particles.",
                            view.step
                        )
                    });
                }
                Err(why) => shots.push(Shot::absent("expected", "expected", why)),
            }
            // The row's verdict is the particle check's: the marks illustrate it (the
            // render's own check heads the scene's section above).
            rows.push(Row {
                label: "your render, and your particles against the CPU reference".into(),
                check: Some(format!("particles:{}", scene.name)),
                note,
                shots,
            });
        }
        _ => rows.push(Row {
            label: if scene.chain.is_empty() {
                "final image".into()
            } else {
                "final image (your whole chain)".into()
            },
            check: Some(scene_check),
            note: None,
            shots: compared(&output.image, expected, "final image"),
        }),
    }
    ScenePictures {
        name: scene.name.clone(),
        time: scene.time,
        rows,
    }
}

/// Exercise 6: the framework's scene, then each pass in chain order, yours (run on the
/// reference's input) beside the reference's.
fn chain_rows(
    exercise: &ExerciseSpec,
    scene: &SceneSpec,
    output: &crate::grade::SceneOutput,
    references: &References,
) -> Vec<Row> {
    let mut rows = Vec::new();
    let load = |name: &str| {
        references
            .load(&exercise.id, name)
            .map_err(|e| format!("{e:#}"))
    };
    rows.push(Row {
        label: "the framework's scene (the chain's input)".into(),
        check: None,
        note: None,
        shots: vec![match load(&format!("{}.scene", scene.name)) {
            Ok(image) => Shot::new("input", "the scene the chain starts from", image),
            Err(why) => Shot::absent("input", "the scene", why),
        }],
    });
    for (k, pass) in scene.chain.iter().enumerate() {
        let yours = output
            .outputs
            .get(pass)
            .ok_or_else(|| "the pass's output did not come back".to_string())
            .and_then(|bytes| crate::images::from_raw(scene.width, scene.height, bytes.clone()));
        let shots = match (yours, load(&scene.stage_reference(k))) {
            (Ok(a), Ok(e)) => compared(&a, &e, pass),
            (a, e) => vec![
                shot_or_absent("actual", format!("yours: {pass}"), a),
                shot_or_absent("expected", format!("expected: {pass}"), e),
            ],
        };
        rows.push(Row {
            label: format!("pass {}: {pass}", k + 1),
            check: Some(format!("stage:{}:{pass}", scene.name)),
            note: (k > 0).then(|| {
                format!(
                    "Run on the reference's output of {}, so it is judged on its own.",
                    scene.chain[k - 1]
                )
            }),
            shots,
        });
    }
    rows
}

fn shot_or_absent(kind: &'static str, label: String, image: Result<RgbaImage, String>) -> Shot {
    match image {
        Ok(image) => Shot::new(kind, label, image),
        Err(why) => Shot::absent(kind, label, why),
    }
}

/// The first sentence of a check's message, for an image's placeholder.
fn first_sentence(check: &CheckResult) -> String {
    let message = check.message.lines().next().unwrap_or("");
    match message.find(". ") {
        Some(end) => message[..=end].to_string(),
        None => message.to_string(),
    }
}

/// What one grading showed besides its report.
#[derive(Debug, Clone, Default)]
pub struct Shown {
    /// The page written, if one was.
    pub page: Option<PathBuf>,
    /// Thumbnails to print under failed scenes: the scene check's title, and the escape
    /// sequence with a caption line.
    pub previews: Vec<(String, String)>,
    /// Why no thumbnails could be shown, and what to do instead (a terminal without images).
    pub preview_note: Option<String>,
}

impl Shown {
    /// Puts the thumbnails under their scenes in a text report.
    pub fn insert_previews(&self, text: &mut String) {
        for (title, sequence) in &self.previews {
            preview::insert_after_check(text, title, sequence);
        }
    }
}

/// After one grading: writes the page (`view.page`; live when `live` is given) and makes the
/// terminal thumbnails (`view.preview`, only when stdout is a terminal that shows images).
#[allow(clippy::too_many_arguments)]
pub fn show(
    workspace: &Workspace,
    exercise: &ExerciseSpec,
    report: &GradeReport,
    outputs: Option<&Outputs>,
    references: &References,
    label: &str,
    view: View,
    live: Option<live::Live>,
) -> anyhow::Result<Shown> {
    let mut shown = Shown::default();
    if view.page {
        let mut page = build(report, exercise, outputs, references, label);
        page.live = live;
        shown.page = Some(write(workspace, &page)?);
    }
    use std::io::IsTerminal;
    if view.preview && std::io::stdout().is_terminal() {
        match preview::detect(|k| std::env::var(k).ok()) {
            Some(protocol) => shown.previews = previews(report, outputs, protocol)?,
            None => {
                shown.preview_note = Some(match &shown.page {
                    Some(path) => format!(
                        "This terminal cannot show images (kitty, iTerm2, WezTerm and Ghostty \
                         can): open {} to see what you drew.",
                        path.display()
                    ),
                    None => format!(
                        "This terminal cannot show images (kitty, iTerm2, WezTerm and Ghostty \
                         can): run `cargo run -p harness -- check {} --page` and open the page \
                         it prints to see what you drew.",
                        report.exercise
                    ),
                })
            }
        }
    }
    Ok(shown)
}

/// Thumbnails of yours and the expected image for every failed scene that rendered.
fn previews(
    report: &GradeReport,
    outputs: Option<&Outputs>,
    protocol: preview::Protocol,
) -> anyhow::Result<Vec<(String, String)>> {
    let Some(outputs) = outputs else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for ((scene, image), expected) in outputs
        .scenes
        .iter()
        .zip(&outputs.images)
        .zip(&outputs.expected)
    {
        let Some(check) = report
            .checks
            .iter()
            .find(|c| c.name == crate::check_id::CheckId::Scene(scene.name.clone()))
        else {
            continue;
        };
        let Ok(output) = image else { continue };
        if check.passed {
            continue;
        }
        let mut images = vec![&output.image];
        let mut caption = "yours";
        if scene.compare != CompareMode::Points {
            images.push(expected);
            caption = "yours | expected";
        }
        let png = crate::images::png_bytes(&preview::thumbnail(&images, 128))?;
        let sequence = preview::escape_sequence(protocol, &png);
        out.push((check.title.clone(), format!("{sequence}\n{caption}")));
    }
    Ok(out)
}

/// Prints where the pages are and any note about previews: on stdout after a text report, on
/// stderr when stdout is a machine-readable format.
pub fn announce(shown: &[Shown], format: crate::render::Format) {
    for line in shown.iter().flat_map(|s| {
        s.page
            .iter()
            .map(|p| format!("page: {}", p.display()))
            .chain(s.preview_note.clone())
    }) {
        if format.is_machine_readable() {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    }
}
