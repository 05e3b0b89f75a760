//! Exercise 1 (course section 5): clear the target to cornflower blue.
//!
//! The grader gives you an offscreen `Target` instead of a window surface: render into
//! `target.view` where the course renders into the surface texture's view.
//! Grade your work with `cargo run -p harness -- check ex1`.

use headless::{Exercise, Frame, Gpu, Target};
use std::process::ExitCode;

/// Exercise 1 needs no pipeline: a render pass that clears is the whole frame.
struct ClearScreen;

impl Exercise for ClearScreen {
    fn new(_gpu: &Gpu, _target: &Target) -> Self {
        ClearScreen
    }

    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {
        // TODO(ex1): create a command encoder with `gpu.device`, begin a render pass on
        // `target.view` whose load op clears to cornflower blue (r 0.392, g 0.584, b 0.929,
        // a 1.0) and stores, end the pass, and submit the encoder with `gpu.queue`.
        let _ = (gpu, target);
        todo!("ex1: clear the target to cornflower blue (course section 5, step 2)")
    }
}

fn main() -> ExitCode {
    headless::run::<ClearScreen>()
}
