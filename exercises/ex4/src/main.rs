//! Exercise 4 (course section 12): render a textured quad.
//!
//! A quad (two triangles, six vertices) in the centre of the target, from (-0.5, -0.5) to
//! (0.5, 0.5), showing a 256x256 checkerboard texture (cells of 32 pixels, 255 and 80 grey: the
//! course calls it "black-and-white") with Nearest filtering, on a dark grey (0.1, 0.1, 0.1)
//! background. As in Exercise 2, use `target.format` where the course uses `config.format`,
//! `target.view` for the surface texture's view, and `gpu.wgsl("shader.wgsl")` where the course
//! writes `include_str!("shader.wgsl")`. The grader also checks the bytes `make_checkerboard`
//! returns, through `output` below. Grade your work with `cargo run -p harness -- check ex4`.
//!
//! Bonus scenes (the section's challenge) pass `frame.variant` to `render`:
//! `Some("linear-filter")`: the quad enlarged to ±0.9, sampled with mag_filter and min_filter
//! Linear; `Some("repeat")`: the course's quad with UVs from 0 to 3 and address_mode_u and
//! address_mode_v Repeat. They add points but never fail the exercise.

use headless::{Exercise, Frame, Gpu, Target};
use std::process::ExitCode;

// TODO(ex4): the `Vertex` struct (#[repr(C)], bytemuck's Pod and Zeroable) with
// `position: [f32; 3]` and `uv: [f32; 2]`, its `layout()` (Float32x3 at offset 0 for
// @location(0), Float32x2 at offset 12 for @location(1)), and the six `VERTICES` of the quad
// (course section 12, step 3). UV (0, 0) is the texture's top-left corner.

/// Generate a checkerboard pattern as RGBA bytes.
fn make_checkerboard(width: u32, height: u32, cell_size: u32) -> Vec<u8> {
    // TODO(ex4): for every row y and every pixel x of it, push R, G, B (255 where
    // (x / cell_size + y / cell_size) is even, 80 elsewhere) and A = 255 (course section 12,
    // step 4).
    let _ = (width, height, cell_size);
    todo!("ex4: write make_checkerboard: RGBA bytes, 255 or 80 per cell, alpha 255 (course section 12, step 4)")
}

/// What the course keeps in `GpuState` besides the device.
struct TexturedQuad {
    // TODO(ex4): the render pipeline, the vertex buffer and the texture's bind group.
    /// What `make_checkerboard(256, 256, 32)` returned: the grader checks these bytes.
    checkerboard: Vec<u8>,
}

impl Exercise for TexturedQuad {
    fn new(gpu: &Gpu, target: &Target) -> Self {
        // Step 4: the texture's bytes; keep them in the struct for `output` below.
        let tex_data = make_checkerboard(256, 256, 32);
        // TODO(ex4): step 5: the 256x256 Rgba8UnormSrgb texture (TEXTURE_BINDING | COPY_DST),
        // `gpu.queue.write_texture` of `tex_data` (bytes_per_row: Some(4 * 256), rows_per_image:
        // Some(256)), its view and a Nearest sampler. Step 6: the bind group layout (the texture
        // at binding 0, a Filtering sampler at binding 1, both FRAGMENT) and the bind group.
        // Then Exercise 2's shader module, pipeline layout (with the bind group layout),
        // render pipeline (`Vertex::layout()`, `target.format`) and the vertex buffer.
        let _ = (gpu, target, tex_data);
        todo!("ex4: create the texture, its view and sampler, the bind group, the pipeline and the vertex buffer (course section 12, steps 5-6)")
    }

    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame) {
        // TODO(ex4): a render pass that clears `target.view` to (0.1, 0.1, 0.1, 1.0), sets the
        // pipeline, binds the bind group at group 0 and the vertex buffer, and draws 6 vertices;
        // then submit (course section 12, step 7).
        // Bonus: when `frame.variant` names a challenge (see the top of this file), draw that
        // instead: a sampler, a vertex buffer and a bind group of its own.
        let _ = (gpu, target, frame);
        todo!("ex4: record the render pass and draw the quad (course section 12, step 7)")
    }

    fn output(&mut self, _gpu: &Gpu, name: &str) -> Option<Vec<u8>> {
        // The grader checks make_checkerboard's bytes as a fact of their own: keep this.
        (name == "checkerboard").then(|| self.checkerboard.clone())
    }
}

fn main() -> ExitCode {
    headless::run::<TexturedQuad>()
}
