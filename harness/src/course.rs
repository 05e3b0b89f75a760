//! The course as data: exercises, their shaders and scenes, points and hints, from `course.toml`.

use anyhow::{bail, Context};
use headless::protocol::{Frame, PostRequest, SceneRequest, SimulationRequest, TargetFormat};

/// The file holding a simulation scene's initial particles, in the run's output folder.
pub fn initial_file(scene: &str) -> String {
    format!("{scene}.initial.bin")
}
use serde::Deserialize;

/// The course files, compiled in so that a submission cannot change what it is graded on:
/// `course.toml` (the format version) and one file per exercise, in course order.
const COURSE_TOML: &str = include_str!("../course/course.toml");
const EXERCISE_FILES: &[(&str, &str)] = &[
    ("ex1.toml", include_str!("../course/ex1.toml")),
    ("ex2.toml", include_str!("../course/ex2.toml")),
    ("ex3.toml", include_str!("../course/ex3.toml")),
    ("ex4.toml", include_str!("../course/ex4.toml")),
    ("ex5.toml", include_str!("../course/ex5.toml")),
    ("ex6.toml", include_str!("../course/ex6.toml")),
    ("ex7.toml", include_str!("../course/ex7.toml")),
];

/// Every exercise, in course order.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Course {
    /// Version of this file's shape.
    pub format_version: u32,
    /// The exercises, in course order.
    #[serde(rename = "exercise")]
    pub exercises: Vec<ExerciseSpec>,
}

/// One exercise.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExerciseSpec {
    /// Folder name under `exercises/` and `solutions/`, e.g. `ex2`.
    pub id: String,
    /// What the student builds.
    pub title: String,
    /// Where the course teaches it.
    pub section: String,
    /// The format of the offscreen target every scene renders into.
    pub target_format: TargetFormat,
    /// WGSL files the exercise has, with the entry points each must define.
    #[serde(default)]
    pub shaders: Vec<ShaderSpec>,
    /// The exercise animates with `frame.time`: scenes at different times must differ.
    #[serde(default)]
    pub animated: bool,
    /// Hints, from the gentlest to the most explicit.
    pub hints: Vec<String>,
    /// The graded situations.
    #[serde(rename = "scene")]
    pub scenes: Vec<SceneSpec>,
    /// How hidden variants are derived from `--hidden-seed` (see [`crate::hidden`]).
    pub hidden: HiddenSpec,
}

/// The rules for an exercise's hidden variants: scenes the student never sees, derived from a
/// seed, graded against the solution rendered on the fly.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HiddenSpec {
    /// How many hidden scenes a seed derives.
    pub count: usize,
    /// Target sizes to choose from (each a multiple of 64 wide); never a public scene's size, so
    /// that a copied reference image cannot fit.
    pub sizes: Vec<(u32, u32)>,
    /// For animated exercises: the range of times (seconds) to draw from.
    #[serde(default)]
    pub times: Option<(f32, f32)>,
    /// Points per hidden scene.
    pub points: f64,
}

/// A WGSL file of an exercise.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShaderSpec {
    /// File name inside the exercise folder.
    pub file: String,
    /// Entry points the course's Rust side uses.
    pub entry_points: Vec<EntryPointSpec>,
    /// A compute entry point that must guard its index with `arrayLength` (Exercise 5).
    #[serde(default)]
    pub length_guard: Option<String>,
}

/// An entry point an exercise requires.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EntryPointSpec {
    /// Function name, e.g. `vs_main`.
    pub name: String,
    /// `vertex`, `fragment` or `compute`.
    pub stage: Stage,
}

/// A shader stage as course.toml names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// `@vertex`.
    Vertex,
    /// `@fragment`.
    Fragment,
    /// `@compute`.
    Compute,
}

impl Stage {
    /// The naga stage.
    pub fn to_naga(self) -> naga::ShaderStage {
        match self {
            Stage::Vertex => naga::ShaderStage::Vertex,
            Stage::Fragment => naga::ShaderStage::Fragment,
            Stage::Compute => naga::ShaderStage::Compute,
        }
    }
}

/// How a scene's image is compared with its reference.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CompareMode {
    /// Every pixel must be one colour, the reference's, within `tolerance` levels.
    Colour,
    /// Canonical SSIM (lowest channel) at least `min_ssim`.
    Ssim,
    /// A particle scene: the image must show a point where each final particle is (graded from
    /// the submission's own buffer, so no reference image is needed).
    Points,
}

/// How a simulation scene's particle buffer is compared with the CPU reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SimulationMode {
    /// Compare every `every` steps, each interval starting from the GPU's own state.
    Lockstep,
    /// Compare once, after the last step, from the initial state.
    EndOfRun,
}

/// What a particle scene simulates (Exercise 5).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// How many particles.
    pub particles: u32,
    /// The seed of the initial state.
    pub seed: u64,
    /// The initial state's kind: `random`, or a hard case (see `particles::cases`).
    pub case: String,
    /// Seconds per step.
    pub dt: f32,
    /// Steps to run.
    pub steps: u32,
    /// The effects, by name, that the CPU reference composes (and nothing else).
    pub effects: Vec<String>,
    /// Lockstep or end of run.
    pub mode: SimulationMode,
    /// For lockstep: steps between comparisons.
    #[serde(default)]
    pub every: Option<u32>,
    /// Points for the particle buffer check.
    pub points: f64,
}

impl SimulationSpec {
    /// The steps after which the buffer is read back. In lockstep mode the first is always
    /// step 1: a one-step interval is where a wrong dt or bounce shows plainly, before bounces
    /// blur it, so its comparison names the cause best.
    pub fn checkpoints(&self) -> Vec<u32> {
        let mut steps = crate::simulation::policy(self).mode.checkpoints(self.steps);
        if self.mode == SimulationMode::Lockstep && steps.first() != Some(&1) {
            steps.insert(0, 1);
        }
        steps
    }

    /// The bonus effects' parameters for the listed effects (zero for the others).
    pub fn effect_params(&self) -> headless::Effects {
        let on = |name: &str| self.effects.iter().any(|e| e == name);
        headless::Effects {
            gravity: if on("gravity") { 9.8 } else { 0.0 },
            drag: if on("drag") { 0.5 } else { 0.0 },
            attractor: if on("attractor") {
                [0.25, -0.25]
            } else {
                [0.0, 0.0]
            },
            attractor_strength: if on("attractor") { 1.5 } else { 0.0 },
            _pad: [0.0; 3],
        }
    }
}

/// One graded situation.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Name, unique within the exercise; file stem of its reference.
    pub name: String,
    /// Target width (a multiple of 64).
    pub width: u32,
    /// Target height.
    pub height: u32,
    /// Seconds passed to `render` as `frame.time`.
    #[serde(default)]
    pub time: f32,
    /// Points for this scene.
    pub points: f64,
    /// How it is compared.
    pub compare: CompareMode,
    /// For `colour`: allowed difference per channel, in levels.
    #[serde(default)]
    pub tolerance: Option<u8>,
    /// For `ssim`: the pass mark.
    #[serde(default)]
    pub min_ssim: Option<f64>,
    /// A bonus scene (a course challenge): its points add to the score but not to `max_score`,
    /// and failing it does not fail the exercise.
    #[serde(default)]
    pub bonus: bool,
    /// For particle scenes: what to simulate.
    #[serde(default)]
    pub simulation: Option<SimulationSpec>,
    /// For bonus scenes: the variant passed to the student's code as `frame.variant`.
    #[serde(default)]
    pub variant: Option<String>,
    /// Named byte outputs the scene collects from `Exercise::output` and grades as facts
    /// (see `compare/facts.rs`), e.g. `["checkerboard"]`.
    #[serde(default)]
    pub outputs: Vec<String>,
    /// For post-processing scenes (Exercise 6): the passes the framework runs, in order (see
    /// `headless::post`). Only these are built; an empty chain builds none.
    #[serde(default)]
    pub chain: Vec<String>,
    /// Points for each pass of `chain`, graded on its own output (`stage:SCENE:PASS`).
    #[serde(default)]
    pub stage_points: f64,
    /// Derived from a hidden seed rather than listed in course.toml.
    #[serde(skip)]
    pub hidden: bool,
    /// Run the chain without grading its passes one by one (`bless`, which is making the
    /// references the isolated passes would be fed).
    #[serde(skip)]
    pub chained_only: bool,
}

impl SceneSpec {
    /// The request the runner receives for this scene.
    pub fn request(&self, format: TargetFormat) -> SceneRequest {
        SceneRequest {
            name: self.name.clone(),
            width: self.width,
            height: self.height,
            format,
            frame: Frame {
                time: self.time,
                variant: self.variant.clone(),
            },
            outputs: self.outputs.clone(),
            simulation: self.simulation.as_ref().map(|sim| SimulationRequest {
                initial: initial_file(&self.name),
                count: sim.particles,
                dt: sim.dt,
                steps: sim.steps,
                checkpoints: sim.checkpoints(),
                effects: sim.effect_params(),
            }),
            post: (!self.chain.is_empty()).then(|| PostRequest {
                chain: self.chain.clone(),
                isolate: self.grades_stages(),
            }),
        }
    }

    /// Whether each pass of the chain is graded on its own: for the public scenes, whose
    /// passes have references (a hidden scene is graded on its final image only).
    pub fn grades_stages(&self) -> bool {
        !self.chain.is_empty() && !self.hidden && !self.chained_only
    }

    /// Every reference this scene has, by name (`reference/EX/NAME.png`): none for a particle
    /// scene (graded from its own buffer); the scene's image; and for a post-processing chain
    /// also the framework's scene (`SCENE.scene`) and each pass's output but the last's.
    pub fn reference_names(&self) -> Vec<String> {
        if self.compare == CompareMode::Points {
            return Vec::new();
        }
        let mut names = Vec::new();
        if !self.chain.is_empty() {
            names.push(format!("{}.scene", self.name));
            names.extend((0..self.chain.len() - 1).map(|k| self.stage_reference(k)));
        }
        names.push(self.name.clone());
        names
    }

    /// The reference name of a pass's output: `SCENE.PASS`, except the last pass's, which is
    /// the scene's image itself (`SCENE`).
    pub fn stage_reference(&self, pass: usize) -> String {
        if pass + 1 == self.chain.len() {
            self.name.clone()
        } else {
            format!("{}.{}", self.name, self.chain[pass])
        }
    }
}

/// The text of `harness/course/EX.toml` compiled into this harness, for its hash in the
/// reference manifest ([`crate::integrity`]).
pub fn exercise_file(exercise: &str) -> Option<&'static str> {
    let name = format!("{exercise}.toml");
    EXERCISE_FILES
        .iter()
        .find(|(file, _)| *file == name)
        .map(|(_, body)| *body)
}

impl Course {
    /// The course compiled into this harness, checked for consistency.
    pub fn load() -> anyhow::Result<Course> {
        // The files are concatenated: each holds one `[[exercise]]` table.
        let mut text = COURSE_TOML.to_string();
        for (name, body) in EXERCISE_FILES {
            text.push_str(&format!("\n# --- {name}\n{body}"));
        }
        let course: Course = toml::from_str(&text).context("harness/course/*.toml")?;
        course.validate()?;
        Ok(course)
    }

    fn validate(&self) -> anyhow::Result<()> {
        for ex in &self.exercises {
            if ex.scenes.is_empty() {
                bail!("course.toml: {} has no scene", ex.id);
            }
            for &(w, h) in &ex.hidden.sizes {
                if w == 0 || h == 0 || w % 64 != 0 {
                    bail!("course.toml: {}: hidden size {w}x{h}: width must be a non-zero multiple of 64", ex.id);
                }
                if ex.scenes.iter().any(|s| (s.width, s.height) == (w, h)) {
                    bail!(
                        "course.toml: {}: hidden size {w}x{h} is a public scene's size",
                        ex.id
                    );
                }
            }
            for scene in &ex.scenes {
                if scene.width == 0 || scene.height == 0 || scene.width % 64 != 0 {
                    bail!(
                        "course.toml: {}/{}: width must be a non-zero multiple of 64",
                        ex.id,
                        scene.name
                    );
                }
                // Exercise 7's variants place the glyph: a typo would only show in the child.
                if ex.id == "ex7" {
                    if let Err(e) = headless::sdf::Placement::parse(scene.variant.as_deref()) {
                        bail!("course.toml: {}/{}: variant: {e}", ex.id, scene.name);
                    }
                }
                let ok = match scene.compare {
                    CompareMode::Colour => scene.tolerance.is_some(),
                    CompareMode::Ssim => scene.min_ssim.is_some(),
                    CompareMode::Points => scene.simulation.is_some(),
                };
                for (i, pass) in scene.chain.iter().enumerate() {
                    if headless::post::entry_point(pass).is_none() {
                        let known: Vec<&str> =
                            headless::post::PASSES.iter().map(|(p, _)| *p).collect();
                        bail!(
                            "course.toml: {}/{}: unknown pass `{pass}`; the passes are {}",
                            ex.id,
                            scene.name,
                            known.join(", ")
                        );
                    }
                    if scene.chain[..i].contains(pass) {
                        bail!(
                            "course.toml: {}/{}: pass `{pass}` is listed twice",
                            ex.id,
                            scene.name
                        );
                    }
                }
                if !ok {
                    bail!(
                        "course.toml: {}/{}: `colour` needs `tolerance`, `ssim` needs `min_ssim`, \
                         `points` needs a simulation",
                        ex.id,
                        scene.name
                    );
                }
            }
        }
        Ok(())
    }

    /// The exercise with this id, or an error listing the ids there are.
    pub fn exercise(&self, id: &str) -> anyhow::Result<&ExerciseSpec> {
        self.exercises.iter().find(|e| e.id == id).with_context(|| {
            let ids: Vec<&str> = self.exercises.iter().map(|e| e.id.as_str()).collect();
            format!(
                "there is no exercise '{id}'; the course has: {} (see `cargo run -p harness -- list`)",
                ids.join(", ")
            )
        })
    }
}
