//! Exercise 5 (course section 15): a particle simulation in a compute shader.
//!
//! The grader chooses the initial particles and passes them to `new`; it calls `step` once per
//! time step and reads your particle buffer back at checkpoints (through its own compute copy:
//! STORAGE | VERTEX is all the buffer needs), comparing it with a CPU simulation; then it calls
//! `render` and checks that every particle shows as a point where its position says.
//! Shaders: compute.wgsl (`cs_main`, bindings 0 and 1 as the course) and render.wgsl
//! (`vs_render`, `fs_render`; draw with PointList, the particle buffer as the vertex buffer).
//! Grade your work with `cargo run -p harness -- check ex5`.

use headless::{Effects, Gpu, Particle, Simulation, Target};
use std::process::ExitCode;

/// What the course keeps for the simulation.
struct Particles {
    // TODO(ex5): the particle buffer, the delta-time uniform buffer, the compute pipeline and
    // its bind group, the render pipeline, and the particle count.
}

impl Simulation for Particles {
    fn new(gpu: &Gpu, target: &Target, particles: &[Particle], _effects: &Effects) -> Self {
        // TODO(ex5): create the particle buffer from `particles` with STORAGE | VERTEX usage, a
        // 4-byte UNIFORM | COPY_DST buffer for delta_time, the compute pipeline (compute.wgsl,
        // cs_main) with a bind group (binding 0: particles, binding 1: delta_time), and the
        // render pipeline (render.wgsl; PointList; one vertex buffer of stride 16 with a
        // Float32x2 position at offset 0; `target.format`) (course section 15, steps 3-5).
        // Bonus scenes: `effects` holds their parameters; bind a 32-byte UNIFORM buffer of
        // bytemuck::bytes_of(effects) at binding 2 (see compute.wgsl for the struct).
        let _ = (gpu, target, particles);
        todo!("ex5: create the buffers and pipelines (course section 15, steps 3-5)")
    }

    fn step(&mut self, gpu: &Gpu, dt: f32) {
        // TODO(ex5): write dt into the delta_time buffer, then a compute pass that sets the
        // pipeline and bind group and dispatches (count + 63) / 64 workgroups; submit.
        let _ = (gpu, dt);
        todo!("ex5: one compute step (course section 15, step 6)")
    }

    fn render(&mut self, gpu: &Gpu, target: &Target) {
        // TODO(ex5): a render pass that clears target.view to black and draws the particles.
        let _ = (gpu, target);
        todo!("ex5: draw the particles (course section 15, step 6)")
    }

    fn particle_buffer(&self) -> &wgpu::Buffer {
        todo!("ex5: return the particle buffer")
    }
}

fn main() -> ExitCode {
    headless::run_simulation::<Particles>()
}
