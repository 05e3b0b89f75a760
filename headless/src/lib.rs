//! The framework every shader-kata exercise and solution links: a headless GPU, an offscreen
//! target, readback, and the protocol that lets the grader run a submission in a child process.
//!
//! A student implements [`Exercise`] (build pipelines in `new`, record a frame in `render`) and
//! calls [`run`] from `main`. Under the grader, `run` follows the request the harness wrote (see
//! [`protocol`]); run by hand (`cargo run -p ex2`), it renders a preview PNG.

pub mod gpu;
pub mod protocol;
mod runner;
pub mod target;

pub use gpu::{AdapterChoice, Gpu, GpuError};
pub use protocol::Frame;
pub use runner::run;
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
}
