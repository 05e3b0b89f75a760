//! Exercise 2 (course section 9): draw a coloured triangle.
//!
//! Red at the top (0.0, 0.5), green at the bottom left (-0.5, -0.5), blue at the bottom right
//! (0.5, -0.5), on a dark grey (0.1, 0.1, 0.1) background. The grader gives you an offscreen
//! `Target`: use `target.format` where the course uses `config.format`, and `target.view` where
//! it uses the surface texture's view. Load the shader with `gpu.wgsl("shader.wgsl")` where the
//! course writes `include_str!("shader.wgsl")`: the grader reads it at run time, so a WGSL-only
//! edit needs no rebuild. Grade your work with `cargo run -p harness -- check ex2`.

use headless::{Exercise, Frame, Gpu, Target};
use std::process::ExitCode;

// TODO(ex2): the `Vertex` struct (#[repr(C)], bytemuck's Pod and Zeroable) with `position` and
// `color`, its `layout()` matching the shader's @location(0) and @location(1), and the three
// `VERTICES` (course section 9, step 3).

/// What the course keeps in `GpuState` besides the device.
struct Triangle {
    // TODO(ex2): the render pipeline and the vertex buffer.
}

impl Exercise for Triangle {
    fn new(gpu: &Gpu, target: &Target) -> Self {
        // TODO(ex2): create the shader module, the pipeline layout, the render pipeline (entry
        // points vs_main and fs_main, the vertex layout, `target.format`) and the vertex buffer.
        let _ = (gpu, target);
        todo!("ex2: create the render pipeline and the vertex buffer (course section 9, step 3)")
    }

    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {
        // TODO(ex2): a render pass that clears `target.view` to (0.1, 0.1, 0.1, 1.0), sets the
        // pipeline and the vertex buffer, and draws 3 vertices; then submit.
        let _ = (gpu, target);
        todo!("ex2: record the render pass and the draw call (course section 9, step 3)")
    }
}

fn main() -> ExitCode {
    headless::run::<Triangle>()
}
