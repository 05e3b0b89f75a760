//! The images the trade-off report scores: every SSIM scene of the solutions and of the image
//! fixtures (tests/fixtures/EX/NAME, materialised from their edits as the course tests do),
//! rendered once through the normal build-and-run pipeline, each labelled with the verdict the
//! fixture says it must get. The actual images are kept under target/kata/tradeoff/.

use crate::course::{CompareMode, Course, ExerciseSpec, SceneSpec};
use crate::engine::{self, Executable};
use crate::grade::CheckOptions;
use crate::reference::References;
use crate::submission::Submission;
use crate::workspace::Workspace;
use anyhow::Context;
use image::RgbaImage;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The parts of a fixture.toml the report needs (the course tests read the rest).
#[derive(Debug, Deserialize)]
struct Fixture {
    base: String,
    #[serde(default)]
    embed_references: bool,
    #[serde(default)]
    edit: Vec<crate::fixture::Edit>,
    expect: Expect,
}

#[derive(Debug, Deserialize)]
struct Expect {
    passed: bool,
    #[serde(default)]
    public_passes: bool,
    check: Option<String>,
}

/// One labelled image: a scene of a solution or fixture and the verdict it must get.
#[derive(Debug, Clone)]
pub struct Sample {
    /// `ex2`.
    pub exercise: String,
    /// `solution`, or the fixture's name.
    pub source: String,
    /// The scene.
    pub scene: SceneSpec,
    /// Whether the scene must pass.
    pub must_pass: bool,
    /// What was rendered.
    pub actual: RgbaImage,
    /// The committed reference.
    pub expected: RgbaImage,
}

/// A built submission whose scenes can be rendered again (at other sizes, by `resolution`).
pub struct Built {
    /// `ex2`.
    pub exercise: String,
    /// `solution`, or the fixture's name.
    pub source: String,
    /// Its executable (`engine.rs`), run once per set of scenes.
    pub executable: Executable,
    /// Scene name to whether it must pass.
    pub labels: Vec<(String, bool)>,
    /// A cheat that copies the committed references: it passes at the scenes' own sizes
    /// only, so other resolutions leave it out.
    pub copies_references: bool,
}

/// Which SSIM scenes of the exercise a fixture labels, and how: the scene its `check` names
/// must fail (a correct submission may still fail a bonus scene: `passed` stays true); a
/// fixture that passes (or a cheat that passes the public scenes) must pass every other
/// non-bonus scene. Bonus scenes it does not name are left unlabelled (a fixture that ignores
/// the variant fails both, but names one). Fixtures that fail elsewhere (WGSL, build, a byte
/// output, a hidden scene only) label nothing.
fn labels(exercise: &ExerciseSpec, expect: &Expect) -> Vec<(String, bool)> {
    let target = expect
        .check
        .as_deref()
        .and_then(|c| c.strip_prefix("scene:"));
    let passes = expect.passed || expect.public_passes;
    ssim_scenes(exercise)
        .iter()
        .filter_map(|s| {
            if Some(s.name.as_str()) == target {
                Some((s.name.clone(), false))
            } else if passes && !s.bonus {
                Some((s.name.clone(), true))
            } else {
                None
            }
        })
        .collect()
}

/// The exercise's scenes graded by SSIM.
pub fn ssim_scenes(exercise: &ExerciseSpec) -> Vec<SceneSpec> {
    exercise
        .scenes
        .iter()
        .filter(|s| s.compare == CompareMode::Ssim)
        .cloned()
        .collect()
}

/// Writes a fixture's submission into `dir`, as the course tests do (`crate::fixture`).
fn materialise(
    workspace: &Workspace,
    exercise: &str,
    fixture_dir: &Path,
    dir: &Path,
) -> anyhow::Result<Fixture> {
    let toml_path = fixture_dir.join("fixture.toml");
    let fixture: Fixture = toml::from_str(&std::fs::read_to_string(&toml_path)?)
        .with_context(|| toml_path.display().to_string())?;
    let recipe = crate::fixture::Recipe {
        base: &fixture.base,
        embed_references: fixture.embed_references,
        edits: &fixture.edit,
    };
    crate::fixture::write(&workspace.root, exercise, fixture_dir, recipe, dir)?;
    Ok(fixture)
}

/// A submission to build: its name, folder, labels and whether it copies the references.
type Source = (String, PathBuf, Vec<(String, bool)>, bool);

/// Builds the solution and every labelling fixture of each exercise with SSIM scenes, the way
/// `check` does (`engine.rs`). Fixtures that stop before their scenes run are left out (and
/// said so on stderr, with the reason `check` would give).
pub fn build_all(
    workspace: &Workspace,
    course: &Course,
    options: &CheckOptions,
    progress: &dyn Fn(&str),
) -> anyhow::Result<Vec<Built>> {
    // The report has its own progress lines.
    let quiet = CheckOptions {
        quiet: true,
        ..options.clone()
    };
    let mut out = Vec::new();
    let scratch = std::env::temp_dir().join(format!("shader-kata-tradeoff-{}", std::process::id()));
    for exercise in &course.exercises {
        if ssim_scenes(exercise).is_empty() {
            continue;
        }
        let id = &exercise.id;
        let mut sources: Vec<Source> = vec![(
            "solution".into(),
            workspace.solutions().join(id),
            ssim_scenes(exercise)
                .iter()
                .map(|s| (s.name.clone(), true))
                .collect(),
            false,
        )];
        let fixtures = workspace.root.join("tests/fixtures").join(id);
        let mut names: Vec<_> = std::fs::read_dir(&fixtures)
            .map(|d| {
                d.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.join("fixture.toml").exists())
                    .collect()
            })
            .unwrap_or_default();
        names.sort();
        for fixture_dir in names {
            let name = fixture_dir
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let dir = scratch.join(format!("{id}-{name}"));
            let fixture = materialise(workspace, id, &fixture_dir, &dir)?;
            let labels = labels(exercise, &fixture.expect);
            if !labels.is_empty() {
                sources.push((name, dir, labels, fixture.embed_references));
            }
        }
        for (source, dir, labels, copies_references) in sources {
            progress(&format!("building {id}/{source}"));
            let submission = Submission::at(workspace, &dir);
            match engine::prepare(workspace, exercise, &submission, &quiet)?.executable {
                Ok(executable) => out.push(Built {
                    exercise: id.clone(),
                    source,
                    executable,
                    labels,
                    copies_references,
                }),
                Err(stopped) => eprintln!("tradeoff: {id}/{source} left out: {stopped}"),
            }
        }
    }
    Ok(out)
}

/// Renders `scenes` of a built submission; scene name to image (scenes that failed to render
/// are missing).
pub fn render(
    workspace: &Workspace,
    course: &Course,
    built: &Built,
    scenes: &[SceneSpec],
    options: &CheckOptions,
) -> anyhow::Result<(Vec<(String, RgbaImage)>, f64)> {
    let exercise = course.exercise(&built.exercise)?;
    let rendered = built.executable.run(workspace, exercise, scenes, options)?;
    let images = scenes
        .iter()
        .zip(rendered.images)
        .filter_map(|(s, r)| r.ok().map(|o| (s.name.clone(), o.image)))
        .collect();
    Ok((images, rendered.duration.as_secs_f64()))
}

/// Every labelled sample at the scenes' own sizes, against the committed references; the
/// actual images are written to target/kata/tradeoff/EX/SOURCE/SCENE.png.
pub fn samples(
    workspace: &Workspace,
    course: &Course,
    built: &[Built],
    options: &CheckOptions,
    progress: &dyn Fn(&str),
) -> anyhow::Result<Vec<Sample>> {
    let references = References::open(&workspace.reference())?;
    let mut out = Vec::new();
    for b in built {
        progress(&format!("rendering {}/{}", b.exercise, b.source));
        let exercise = course.exercise(&b.exercise)?;
        let scenes: Vec<SceneSpec> = ssim_scenes(exercise)
            .into_iter()
            .filter(|s| b.labels.iter().any(|(n, _)| *n == s.name))
            .collect();
        let (images, _) = render(workspace, course, b, &scenes, options)?;
        let keep = workspace
            .kata()
            .join("tradeoff")
            .join(&b.exercise)
            .join(&b.source);
        std::fs::create_dir_all(&keep)?;
        for (name, actual) in images {
            let scene = scenes
                .iter()
                .find(|s| s.name == name)
                .expect("rendered scene")
                .clone();
            actual.save(keep.join(format!("{name}.png")))?;
            let must_pass = b.labels.iter().any(|(n, p)| *n == name && *p);
            out.push(Sample {
                exercise: b.exercise.clone(),
                source: b.source.clone(),
                expected: references.load(&b.exercise, &name)?,
                scene,
                must_pass,
                actual,
            });
        }
    }
    Ok(out)
}
