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
        // kata:solution begin
        // Create a command encoder to record GPU commands
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("Clear Encoder"),
            });
        // Begin a render pass that clears to cornflower blue
        {
            let _render_pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Clear Pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.392,
                            g: 0.584,
                            b: 0.929,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                ..Default::default()
            });
            // The render pass is dropped here, ending it
        }
        // Submit the commands to the GPU
        gpu.queue.submit(std::iter::once(encoder.finish()));
        // kata:solution end
    }
}

fn main() -> ExitCode {
    headless::run::<ClearScreen>()
}
