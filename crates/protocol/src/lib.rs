//! The runner protocol: what the harness asks a submission's process to render, and what that
//! process reports back. Both sides link this file, so they cannot disagree on the shape.
//!
//! The harness writes a [`Request`] as JSON and passes its path in `KATA_REQUEST`. The child
//! renders each scene, writes the raw pixels of scene `N` to `output_dir/N.rgba` (tightly packed
//! RGBA8, top row first) and rewrites `output_dir/response.json` ([`Response`]) after every
//! scene, so a child killed half-way still leaves the scenes it finished. The child never scores
//! anything: the harness reads the raw outputs, validates them and grades.
//!
//! There is no wgpu here, so the grader reads the protocol without linking it; the framework's
//! conversions to wgpu's types are in `headless::protocol`, which re-exports this crate.

use bytemuck::{Pod, Zeroable};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::PathBuf;

/// Bumped whenever [`Request`] or [`Response`] changes shape.
pub const PROTOCOL_VERSION: u32 = 3;

/// The environment variable that carries the request file's path to the child.
pub const REQUEST_ENV: &str = "KATA_REQUEST";

/// The name of the response file inside the output directory.
pub const RESPONSE_FILE: &str = "response.json";

/// The pixel formats an exercise's target can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetFormat {
    /// Bytes are stored as written: a clear colour of 0.392 becomes byte 100.
    Rgba8Unorm,
    /// Shader outputs are linear and stored sRGB-encoded, like most window surfaces.
    Rgba8UnormSrgb,
}

/// The per-frame values a scene supplies to `Exercise::render`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Seconds since the animation started: what the course computes with `Instant::elapsed`.
    pub time: f32,
    /// Which variant of the exercise a bonus scene asks for (e.g. `linear-filter`, `repeat`),
    /// as the exercise's course file names it; `None` for the exercise as the course states it.
    #[serde(default)]
    pub variant: Option<String>,
}

/// One scene to render.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRequest {
    /// The scene's name; also the stem of its output file.
    pub name: String,
    /// Target width in pixels (a multiple of 64 keeps readback rows aligned).
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
    /// Target format.
    pub format: TargetFormat,
    /// What `render` receives.
    pub frame: Frame,
    /// Named byte outputs to collect from `Exercise::output` after rendering (e.g. Exercise 4's
    /// `checkerboard`), each written to `SCENE.NAME.bin`.
    #[serde(default)]
    pub outputs: Vec<String>,
    /// For a particle simulation (Exercise 5): what to simulate.
    #[serde(default)]
    pub simulation: Option<SimulationRequest>,
    /// For a post-processing scene (Exercise 6): the passes to run.
    #[serde(default)]
    pub post: Option<PostRequest>,
}

/// A post-processing chain to run (Exercise 6): the framework draws its own scene into a
/// texture, then runs the student's fragment shaders as full-screen passes, in this order, the
/// last one into the target. See `headless::post`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PostRequest {
    /// Pass names in order (`threshold`, `blur_h`, `blur_v`, `composite`, `vignette`).
    pub chain: Vec<String>,
    /// Run every pass after the first once more on its own, fed from the file
    /// `SCENE.PASS.input.rgba` (the reference's output of the pass before), and report that as
    /// the pass's output: so a wrong threshold does not make a correct blur look wrong.
    /// Without it each pass's output is the chained one.
    #[serde(default)]
    pub isolate: bool,
}

/// A particle simulation to run: the initial state, the steps, and when to read it back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationRequest {
    /// File (in the output directory) holding the initial particles as raw `Particle`s.
    pub initial: String,
    /// How many particles it holds.
    pub count: u32,
    /// Seconds per step, the value of the `delta_time` uniform.
    pub dt: f32,
    /// Steps to run.
    pub steps: u32,
    /// Steps after which the particle buffer is read back to `SCENE.stepN.bin` (ascending;
    /// the last is normally `steps`).
    pub checkpoints: Vec<u32>,
    /// The bonus effects' parameters (zero when the scene lists none).
    pub effects: Effects,
}

/// What the harness asks the child to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Request {
    /// [`PROTOCOL_VERSION`] of the harness that wrote it.
    pub protocol: u32,
    /// The exercise id ("ex2").
    pub exercise: String,
    /// The adapter to render on.
    pub adapter: AdapterChoice,
    /// Where `Gpu::wgsl` reads shader files from.
    pub shader_dir: PathBuf,
    /// Where outputs and the response go.
    pub output_dir: PathBuf,
    /// The scenes, rendered in order.
    pub scenes: Vec<SceneRequest>,
}

/// The adapter a run used, as recorded in every report.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AdapterReport {
    /// e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// e.g. "llvmpipe".
    pub driver: String,
    /// e.g. "Mesa 22.3.6 (LLVM 15.0.6)".
    pub driver_info: String,
    /// e.g. "Vulkan".
    pub backend: String,
    /// e.g. "Cpu" or "DiscreteGpu".
    pub device_type: String,
}

/// How one scene went in the child.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum SceneOutcome {
    /// The scene rendered and its pixels are in `file`. `gpu_errors` may still be non-empty:
    /// wgpu validation errors do not stop a frame, they make its objects invalid.
    Rendered {
        /// The pixel file, relative to the output directory.
        file: String,
        /// wgpu validation errors raised while building or rendering this scene.
        gpu_errors: Vec<String>,
        /// Named outputs and simulation checkpoints that were written, in request order.
        #[serde(default)]
        outputs: Vec<OutputFile>,
    },
    /// The student's `new` or `render` panicked.
    Panicked {
        /// The panic message.
        message: String,
        /// `file:line:column` of the panic, when known.
        location: Option<String>,
        /// wgpu validation errors raised before the panic.
        gpu_errors: Vec<String>,
    },
}

/// A byte output the child wrote.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OutputFile {
    /// The output's name (`checkerboard`, `step100`).
    pub name: String,
    /// The file, relative to the output directory.
    pub file: String,
}

/// One scene's entry in the response.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneResponse {
    /// The scene's name, as requested.
    pub name: String,
    /// What happened.
    #[serde(flatten)]
    pub outcome: SceneOutcome,
}

/// What the child reports back. A scene missing from `scenes` never finished.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Response {
    /// [`PROTOCOL_VERSION`] of the framework the submission was built with.
    pub protocol: u32,
    /// The adapter it rendered on, or `None` if none could be opened.
    pub adapter: Option<AdapterReport>,
    /// Why no GPU could be opened, when `adapter` is `None`.
    pub gpu_error: Option<String>,
    /// The scenes that finished, in order.
    pub scenes: Vec<SceneResponse>,
}

/// Which Vulkan adapter to grade on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AdapterChoice {
    /// Mesa's lavapipe (llvmpipe), the CPU Vulkan driver the references are made on.
    Lavapipe,
    /// The first adapter whose name contains this text, case-insensitively ("nvidia", "h100").
    Named(String),
}

impl AdapterChoice {
    /// Parses the `--adapter` / `KATA_ADAPTER` value: `lavapipe` (the default) or a name fragment.
    pub fn parse(text: &str) -> AdapterChoice {
        match text.trim() {
            "" | "lavapipe" | "llvmpipe" => AdapterChoice::Lavapipe,
            other => AdapterChoice::Named(other.to_string()),
        }
    }
}

impl fmt::Display for AdapterChoice {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AdapterChoice::Lavapipe => write!(f, "lavapipe"),
            AdapterChoice::Named(part) => write!(f, "an adapter named like '{part}'"),
        }
    }
}

/// One particle, laid out as the course's WGSL `struct Particle { position: vec2<f32>,
/// velocity: vec2<f32> }` (16 bytes, no padding).
#[repr(C)]
#[derive(Debug, Copy, Clone, PartialEq, Pod, Zeroable, Serialize, Deserialize)]
pub struct Particle {
    /// Position in clip space; the walls are at -1 and 1.
    pub position: [f32; 2],
    /// Velocity in clip-space units per second.
    pub velocity: [f32; 2],
}

/// The bonus effects' parameters, bound as a uniform at `@group(0) @binding(2)` for the scenes
/// that list them (zero when a scene does not). Laid out as WGSL
/// `struct Effects { gravity: f32, drag: f32, attractor: vec2<f32>, attractor_strength: f32 }`
/// padded to 32 bytes.
#[repr(C)]
#[derive(Debug, Copy, Clone, Default, PartialEq, Pod, Zeroable, Serialize, Deserialize)]
pub struct Effects {
    /// Downward acceleration (the course's challenge uses 9.8).
    pub gravity: f32,
    /// Fraction of velocity lost per second.
    pub drag: f32,
    /// Where the attractor stands (the mouse of the course's challenge).
    pub attractor: [f32; 2],
    /// Its pull, in units per second squared at distance 1.
    pub attractor_strength: f32,
    /// Padding to the uniform's 16-byte alignment.
    pub _pad: [f32; 3],
}
