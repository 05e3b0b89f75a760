//! The framework every shader-kata exercise and solution links: a headless GPU, an offscreen
//! target, readback, and the protocol that lets the grader run a submission in a child process.
//!
//! A student implements [`Exercise`] (build pipelines in `new`, record a frame in `render`) and
//! calls [`run`] from `main`. Under the grader, `run` follows the request the harness wrote (see
//! [`protocol`]); run by hand (`cargo run -p ex2`), it renders nothing and says to grade it
//! with `cargo run -p harness -- check ex2`, whose images (`target/kata/out/EX/`) are the
//! preview.

pub mod gpu;
pub mod particles;
pub mod post;
pub mod protocol;
mod runner;
pub mod sdf;
pub mod target;

pub use gpu::{AdapterChoice, Gpu, GpuError};
pub use particles::{Effects, Particle};
pub use protocol::Frame;
pub use runner::{run, run_simulation};
pub use target::Target;

/// What a student writes for an exercise.
///
/// The framework calls `new` once per scene, then `render` once, then reads the target back.
/// Everything the course does on a window surface happens here on [`Target`], an offscreen
/// texture with the format the exercise's scene asks for.
pub trait Exercise {
    /// Build what the exercise needs: shader modules, pipelines, buffers, bind groups.
    fn new(gpu: &Gpu, target: &Target) -> Self
    where
        Self: Sized;

    /// Record and submit the commands that draw one frame into `target.view`.
    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame);

    /// Bytes a scene asks for by name besides the image, graded as facts (Exercise 4's
    /// `checkerboard`: the texture data `make_checkerboard` produced). `None` for a name the
    /// exercise does not know.
    fn output(&mut self, _gpu: &Gpu, _name: &str) -> Option<Vec<u8>> {
        None
    }
}

/// What a student writes for a particle simulation (Exercise 5): a compute pass stepped by the
/// framework, and a render pass that draws the particles.
///
/// The framework calls `new` with the initial particles the scene chose, `step` once per step,
/// reads `particle_buffer` back at the scene's checkpoints (through its own compute copy, so
/// STORAGE | VERTEX is enough), then calls `render` and reads the target back.
pub trait Simulation {
    /// Create the particle buffer from `particles`, the uniform(s), pipelines and bind groups.
    /// `effects` holds the bonus scenes' parameters (all zero in the course's own scenes).
    fn new(gpu: &Gpu, target: &Target, particles: &[Particle], effects: &Effects) -> Self
    where
        Self: Sized;

    /// Advance the simulation by one step of `dt` seconds: write `delta_time`, dispatch the
    /// compute pass, submit.
    fn step(&mut self, gpu: &Gpu, dt: f32);

    /// Draw the particles into `target.view`.
    fn render(&mut self, gpu: &Gpu, target: &Target);

    /// The buffer the compute shader updates (`@group(0) @binding(0)`).
    fn particle_buffer(&self) -> &wgpu::Buffer;
}
