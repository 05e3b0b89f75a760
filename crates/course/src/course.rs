//! The course as data: exercises, their shaders and scenes, points and hints, from `course.toml`.

use anyhow::{bail, Context};
use headless::protocol::{Frame, PostRequest, SceneRequest, SimulationRequest, TargetFormat};

/// The file holding a simulation scene's initial particles, in the run's output folder.
pub fn initial_file(scene: &str) -> String {
    format!("{scene}.initial.bin")
}
use serde::{Deserialize, Serialize};

/// The course files as this harness was compiled, the fallback where the graded workspace has
/// no `harness/course/` folder ([`Course::load`]): `course.toml` (the format version) and every
/// other `*.toml` there, one exercise each (`EXERCISE_FILES`, found by this crate's `build.rs`).
const COURSE_TOML: &str = include_str!("../../../harness/course/course.toml");
include!(concat!(env!("OUT_DIR"), "/course_files.rs"));

/// The lowercase hex SHA-256 of `bytes`: the hashes of the reference manifest.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The course folder inside a workspace.
pub const COURSE_DIR: &str = "harness/course";

/// The course's files as read: `course.toml`'s text and every exercise file's (name, text), in
/// course order, with where they came from.
pub struct CourseFiles {
    /// `course.toml`.
    pub head: String,
    /// Every other `*.toml`, one exercise each, in course order.
    pub exercises: Vec<(String, String)>,
    /// The folder they were read from; `None` for the compiled-in copy.
    pub folder: Option<std::path::PathBuf>,
}

impl CourseFiles {
    /// The course of the workspace at `root`: its `harness/course/` folder when it has one
    /// (so that an instructor's new or edited exercise needs no rebuild of the harness), else
    /// the copy compiled into this harness.
    pub fn of_workspace(root: &std::path::Path) -> anyhow::Result<CourseFiles> {
        let folder = root.join(COURSE_DIR);
        if !folder.join("course.toml").is_file() {
            return Ok(CourseFiles::compiled_in());
        }
        let read = |path: &std::path::Path| {
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
        };
        let head = read(&folder.join("course.toml"))?;
        let mut exercises = Vec::new();
        for entry in
            std::fs::read_dir(&folder).with_context(|| format!("reading {}", folder.display()))?
        {
            let entry = entry?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.ends_with(".toml") && name != "course.toml" {
                exercises.push((name, read(&entry.path())?));
            }
        }
        exercises.sort_by(|(a, _), (b, _)| course_order(a, b));
        Ok(CourseFiles {
            head,
            exercises,
            folder: Some(folder),
        })
    }

    /// The course compiled into this harness.
    pub fn compiled_in() -> CourseFiles {
        let mut exercises: Vec<(String, String)> = EXERCISE_FILES
            .iter()
            .map(|(name, body)| (name.to_string(), body.to_string()))
            .collect();
        exercises.sort_by(|(a, _), (b, _)| course_order(a, b));
        CourseFiles {
            head: COURSE_TOML.to_string(),
            exercises,
            folder: None,
        }
    }
}

/// Course order of two exercise files: by the number in the name (ex2 before ex10), then by name.
fn course_order(a: &str, b: &str) -> std::cmp::Ordering {
    let number = |name: &str| -> u64 {
        let digits: String = name.chars().filter(char::is_ascii_digit).collect();
        digits.parse().unwrap_or(u64::MAX)
    };
    number(a).cmp(&number(b)).then(a.cmp(b))
}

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
    /// Whose Rust draws: absent when the student writes it (the `interface:` checks then read
    /// it against the shaders); `post` or `sdf` when `src/main.rs` is the framework's one-line
    /// runner (exercises 6 and 7), which has no student layout to compare with.
    #[serde(default)]
    pub framework: Option<Framework>,
    /// The families of image diagnoses that apply beyond the general ones (which every `ssim`
    /// scene gets): `texture` (a textured quad, `compare/texture.rs`), `sdf` (a signed distance
    /// field glyph and its edge band, `compare/sdf.rs`).
    #[serde(default)]
    pub diagnoses: Vec<DiagnosisFamily>,
    /// Hints, from the gentlest to the most explicit.
    pub hints: Vec<String>,
    /// Hints in this exercise's own words (its constants, entry points, fields), by diagnosis:
    /// each replaces the generic hint of a failed scene with that diagnosis. The shared image
    /// comparators name no exercise's code; an exercise names its own here
    /// (`crate::vocabulary::HINTABLE` lists the diagnoses a hint may be given for).
    #[serde(default)]
    pub diagnosis_hints: std::collections::BTreeMap<String, String>,
    /// The graded situations.
    #[serde(rename = "scene")]
    pub scenes: Vec<SceneSpec>,
    /// How hidden variants are derived from `--hidden-seed` (see the engine's `hidden` module);
    /// without an `[exercise.hidden]` table, none are.
    #[serde(default)]
    pub hidden: HiddenSpec,
}

/// The framework runner an exercise's `src/main.rs` is (see [`ExerciseSpec::framework`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Framework {
    /// `headless::post::run()`: the post-processing chain (Exercise 6).
    Post,
    /// `headless::sdf::run()`: the signed distance field quad (Exercise 7); a scene's variant
    /// is the glyph's placement.
    Sdf,
}

/// A family of image diagnoses an exercise's TOML switches on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DiagnosisFamily {
    /// A textured quad: filters, V flips, transfer of the texture's format (`compare/texture.rs`).
    Texture,
    /// A signed distance field glyph: the edge band and its mistakes (`compare/sdf.rs`).
    Sdf,
}

impl ExerciseSpec {
    /// Whether the shaders are checked against the student's Rust (`interface:` checks): when
    /// the student writes the Rust.
    pub fn interface_checked(&self) -> bool {
        self.framework.is_none()
    }

    /// Whether a family of diagnoses applies.
    pub fn diagnoses(&self, family: DiagnosisFamily) -> bool {
        self.diagnoses.contains(&family)
    }

    /// SHA-256 of what decides the exercise's references: target format, shaders and their
    /// entry points, and each scene's size, time, variant, comparison, chain and simulation.
    /// Titles, hints, points and pass marks are left out: editing them changes no reference, so
    /// it needs no re-bless. Recorded in `reference/manifest.json` at bless time.
    pub fn reference_fingerprint(&self) -> String {
        let scenes: Vec<serde_json::Value> = self
            .scenes
            .iter()
            .map(|s| {
                serde_json::json!({
                    "name": s.name,
                    "width": s.width,
                    "height": s.height,
                    "time": s.time.to_bits(),
                    "variant": s.variant,
                    "compare": format!("{:?}", s.compare),
                    "chain": s.chain,
                    "simulation": s.simulation.as_ref().map(|sim| serde_json::json!({
                        "particles": sim.particles,
                        "seed": sim.seed,
                        "case": sim.case,
                        "dt": sim.dt.to_bits(),
                        "steps": sim.steps,
                        "effects": sim.effects,
                    })),
                })
            })
            .collect();
        let shaders: Vec<serde_json::Value> = self
            .shaders
            .iter()
            .map(|sh| {
                serde_json::json!({
                    "file": sh.file,
                    "entry_points": sh.entry_points.iter()
                        .map(|e| format!("{}:{:?}", e.name, e.stage)).collect::<Vec<_>>(),
                })
            })
            .collect();
        let decided = serde_json::json!({
            "id": self.id,
            "target_format": format!("{:?}", self.target_format),
            "shaders": shaders,
            "scenes": scenes,
        });
        sha256_hex(decided.to_string().as_bytes())
    }
}

/// The rules for an exercise's hidden variants: scenes the student never sees, derived from a
/// seed, graded against the solution rendered on the fly.
#[derive(Debug, Clone, Default, Deserialize)]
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
    /// The initial state's kind: `random`, or a hard case (see `particles::initial`).
    pub case: crate::particles::initial::InitialCase,
    /// Seconds per step.
    pub dt: f32,
    /// Steps to run.
    pub steps: u32,
    /// The effects, by name, that the CPU reference composes (and nothing else).
    pub effects: Vec<crate::particles::effects::EffectName>,
    /// Lockstep or end of run.
    pub mode: SimulationMode,
    /// For lockstep: steps between comparisons.
    #[serde(default)]
    pub every: Option<u32>,
    /// Points for the particle buffer check.
    pub points: f64,
}

impl SimulationSpec {
    /// How the particle buffer is compared with the CPU reference: at every `every`-th step
    /// (lockstep) or once at the end of the run.
    pub fn policy(&self) -> crate::particles::policy::Policy {
        use crate::particles::policy::Policy;
        match self.mode {
            SimulationMode::Lockstep => Policy::lockstep(self.every.unwrap_or(1)),
            SimulationMode::EndOfRun => Policy::end_of_run(),
        }
    }

    /// The steps after which the buffer is read back. In lockstep mode the first is always
    /// step 1: a one-step interval is where a wrong dt or bounce shows plainly, before bounces
    /// blur it, so its comparison names the cause best.
    pub fn checkpoints(&self) -> Vec<u32> {
        let mut steps = self.policy().mode.checkpoints(self.steps);
        if self.mode == SimulationMode::Lockstep && steps.first() != Some(&1) {
            steps.insert(0, 1);
        }
        steps
    }

    /// The bonus effects' parameters for the listed effects (zero for the others).
    pub fn effect_params(&self) -> headless::Effects {
        use crate::particles::effects::EffectName;
        let on = |name: EffectName| self.effects.contains(&name);
        headless::Effects {
            gravity: if on(EffectName::Gravity) { 9.8 } else { 0.0 },
            drag: if on(EffectName::Drag) { 0.5 } else { 0.0 },
            attractor: if on(EffectName::Attractor) {
                [0.25, -0.25]
            } else {
                [0.0, 0.0]
            },
            attractor_strength: if on(EffectName::Attractor) { 1.5 } else { 0.0 },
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
    /// Points for each of `outputs`, graded as a fact (`output:SCENE:NAME`).
    #[serde(default)]
    pub output_points: f64,
    /// Derived from a hidden seed rather than listed in course.toml.
    #[serde(skip)]
    pub hidden: bool,
    /// Run the chain without grading its passes one by one (`bless`, which is making the
    /// references the isolated passes would be fed).
    #[serde(skip)]
    pub chained_only: bool,
}

/// The pass mark of an `ssim` scene that names none.
pub const DEFAULT_MIN_SSIM: f64 = 0.95;

/// The levels per channel a `colour` scene allows when it names none.
pub const DEFAULT_TOLERANCE: u8 = 2;

impl SceneSpec {
    /// The pass mark of an `ssim` scene: its `min_ssim`, else [`DEFAULT_MIN_SSIM`]. Every
    /// reader of the pass mark (grading, bless's margin, the trade-off report) asks here.
    pub fn pass_mark(&self) -> f64 {
        self.min_ssim.unwrap_or(DEFAULT_MIN_SSIM)
    }

    /// The levels per channel a `colour` scene allows: its `tolerance`, else
    /// [`DEFAULT_TOLERANCE`].
    pub fn colour_tolerance(&self) -> u8 {
        self.tolerance.unwrap_or(DEFAULT_TOLERANCE)
    }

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

/// The text of `harness/course/EX.toml` as [`Course::load`] reads it, for its hash in the
/// reference manifest (the engine's `integrity` module).
pub fn exercise_file(exercise: &str) -> Option<String> {
    let name = format!("{exercise}.toml");
    let files = CourseFiles::of_workspace(&crate::workspace::Workspace::locate().root).ok()?;
    files
        .exercises
        .into_iter()
        .find(|(file, _)| *file == name)
        .map(|(_, body)| body)
}

/// The `[[exercise]]` tables of one course file, as the file holds them.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExerciseFile {
    exercise: Vec<ExerciseSpec>,
}

/// Parses one course file: a misspelt field or name (an effect, a hard case, a comparison) is an
/// error that names the file and toml's line and column.
fn parse_exercise_file(name: &str, body: &str) -> anyhow::Result<ExerciseFile> {
    toml::from_str(body).with_context(|| format!("harness/course/{name}"))
}

impl Course {
    /// The course of the workspace being graded ([`crate::workspace::Workspace::locate`]),
    /// read from its `harness/course/` at run time (the compiled-in copy where that folder is
    /// absent), checked for consistency. Why at run time, and why a submission still cannot
    /// change it: ARCHITECTURE.md, "The course as data".
    pub fn load() -> anyhow::Result<Course> {
        Course::from_files(&CourseFiles::of_workspace(
            &crate::workspace::Workspace::locate().root,
        )?)
    }

    /// The course these files hold, checked for consistency. Errors name the file (and, for a
    /// parse error, the line).
    pub fn from_files(files: &CourseFiles) -> anyhow::Result<Course> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Head {
            format_version: u32,
        }
        let head: Head = toml::from_str(&files.head).context("harness/course/course.toml")?;
        let mut exercises = Vec::new();
        // Each file is parsed on its own, so that an error names its file and line.
        for (name, body) in &files.exercises {
            let file = parse_exercise_file(name, body)?;
            let [exercise] = <[ExerciseSpec; 1]>::try_from(file.exercise).map_err(|found| {
                anyhow::anyhow!(
                    "harness/course/{name} holds {} [[exercise]] tables; a course file holds one",
                    found.len()
                )
            })?;
            if format!("{}.toml", exercise.id) != *name {
                bail!(
                    "harness/course/{name} holds exercise `{}`: a course file is named for its \
                     exercise (rename it to {}.toml, or change its id)",
                    exercise.id,
                    exercise.id
                );
            }
            exercises.push(exercise);
        }
        let course = Course {
            format_version: head.format_version,
            exercises,
        };
        course.validate()?;
        Ok(course)
    }

    fn validate(&self) -> anyhow::Result<()> {
        for ex in &self.exercises {
            if ex.scenes.is_empty() {
                bail!("course.toml: {} has no scene", ex.id);
            }
            let hintable = crate::vocabulary::HINTABLE;
            if let Some(code) = ex
                .diagnosis_hints
                .keys()
                .find(|code| !hintable.contains(&code.as_str()))
            {
                bail!(
                    "harness/course/{}.toml: diagnosis_hints: `{code}` is not a diagnosis the \
                     shared image comparators make, so its hint would never show; they are {}",
                    ex.id,
                    hintable.join(", ")
                );
            }
            if ex.hidden.count > 0 && ex.hidden.sizes.is_empty() {
                bail!(
                    "harness/course/{}.toml: [exercise.hidden] asks for {} hidden scenes but                      lists no sizes to draw them from: add sizes = [[W, H], ...]",
                    ex.id,
                    ex.hidden.count
                );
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
                // Duplicates and an empty list are the effect parser's other refusals.
                if let Some(sim) = &scene.simulation {
                    if let Err(e) = crate::particles::effects::EffectSet::parse(&sim.effects) {
                        bail!("course.toml: {}/{}: {e}", ex.id, scene.name);
                    }
                }
                for output in &scene.outputs {
                    if !crate::vocabulary::FACTS.contains(&output.as_str()) {
                        bail!(
                            "course.toml: {}/{}: output `{output}` has no fact to grade it; the facts are {}",
                            ex.id,
                            scene.name,
                            crate::vocabulary::FACTS.join(", ")
                        );
                    }
                }
                if scene.name.contains(':') || scene.name.contains('/') {
                    bail!(
                        "course.toml: {}/{}: a scene's name cannot hold `:` or `/`",
                        ex.id,
                        scene.name
                    );
                }
                // Exercise 7's variants place the glyph: a typo would only show in the child.
                if ex.framework == Some(Framework::Sdf) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// ex5's course file with one effect misspelt, as a course author might.
    fn misspelt_ex5() -> (usize, String) {
        let (_, body) = EXERCISE_FILES
            .iter()
            .find(|(name, _)| *name == "ex5.toml")
            .expect("ex5.toml is compiled in");
        let line = body
            .lines()
            .position(|l| l.trim() == r#"effects = ["integrate", "bounce"]"#)
            .expect("ex5 lists integrate and bounce");
        let edited: Vec<String> = body
            .lines()
            .enumerate()
            .map(|(i, l)| match i == line {
                true => l.replace("\"bounce\"", "\"bounse\""),
                false => l.to_string(),
            })
            .collect();
        (line + 1, edited.join("\n"))
    }

    #[test]
    fn a_misspelt_effect_is_refused_at_load_with_its_file_line_and_the_effects() {
        let (line, body) = misspelt_ex5();
        let Err(e) = parse_exercise_file("ex5.toml", &body) else {
            panic!("a course file with effect `bounse` loaded");
        };
        let e = format!("{e:#}");
        for says in [
            "harness/course/ex5.toml",
            &format!("line {line}"),
            "unknown particle effect `bounse` (did you mean `bounce`?)",
            "the effects are: integrate, bounce, gravity, drag, attractor",
        ] {
            assert!(e.contains(says), "{says:?} not in:\n{e}");
        }
    }

    #[test]
    fn a_course_file_without_hidden_rules_has_no_hidden_scenes() {
        // An instructor's first course file need not know about hidden variants (the trial of
        // 2026-12-16: a missing `[exercise.hidden]` refused every command).
        let (_, body) = EXERCISE_FILES
            .iter()
            .find(|(name, _)| *name == "ex2.toml")
            .expect("ex2.toml is compiled in");
        let start = body
            .find("[exercise.hidden]")
            .expect("ex2 has hidden rules");
        let end = start + body[start..].find("\n\n").expect("a blank line after them");
        let without = format!("{}{}", &body[..start], &body[end..]);
        assert!(!without.contains("[exercise.hidden]"));
        let file = parse_exercise_file("ex2.toml", &without).unwrap();
        assert_eq!(file.exercise[0].hidden.count, 0);
        assert!(file.exercise[0].hidden.sizes.is_empty());
    }

    #[test]
    fn a_misspelt_initial_state_is_refused_at_load() {
        let (_, body) = EXERCISE_FILES
            .iter()
            .find(|(name, _)| *name == "ex5.toml")
            .expect("ex5.toml is compiled in");
        let body = body.replacen(r#"case = "walls""#, r#"case = "wall""#, 1);
        let e = format!(
            "{:#}",
            parse_exercise_file("ex5.toml", &body).err().unwrap()
        );
        assert!(e.contains("harness/course/ex5.toml"), "{e}");
        assert!(e.contains("line "), "{e}");
        assert!(
            e.contains("unknown initial state `wall`; there are: random, walls, subnormals"),
            "{e}"
        );
    }

    #[test]
    fn the_course_s_names_read_back_as_they_were_written() {
        // The reference fingerprint serialises effects and cases: typed, they must print as the
        // course file wrote them, or every reference would need a re-bless.
        let course = Course::load().unwrap();
        let ex5 = course.exercise("ex5").unwrap();
        let (_, body) = EXERCISE_FILES
            .iter()
            .find(|(name, _)| *name == "ex5.toml")
            .unwrap();
        for scene in &ex5.scenes {
            let sim = scene.simulation.as_ref().unwrap();
            let written = format!(
                "effects = [{}]",
                sim.effects
                    .iter()
                    .map(|e| format!("\"{e}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            assert!(body.contains(&written), "{}: {written}", scene.name);
            assert!(
                body.contains(&format!("case = \"{}\"", sim.case)),
                "{}",
                scene.name
            );
            assert_eq!(
                serde_json::json!(sim.effects),
                serde_json::json!(sim.effects.iter().map(|e| e.as_str()).collect::<Vec<_>>())
            );
        }
    }
}
