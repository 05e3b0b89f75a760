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
// kata:solution begin
use wgpu::util::DeviceExt;
// kata:solution end

// kata:solution begin
/// Invocations per workgroup: must match `@workgroup_size(64)` in compute.wgsl.
const WORKGROUP_SIZE: u32 = 64;

/// The compute pipeline that steps the particles and the render pipeline that draws them, with
/// the one buffer they share.
// kata:solution end
struct Particles {
    // kata:solution begin
    count: u32,
    particle_buffer: wgpu::Buffer,
    dt_buffer: wgpu::Buffer,
    compute_pipeline: wgpu::ComputePipeline,
    compute_bind_group: wgpu::BindGroup,
    render_pipeline: wgpu::RenderPipeline,
    // kata:solution end
}

impl Simulation for Particles {
    // kata:solution begin
    fn new(gpu: &Gpu, target: &Target, particles: &[Particle], effects: &Effects) -> Self {
        let device = &gpu.device;
        // STORAGE for the compute shader, VERTEX for the render pass: one buffer, no copies.
        let particle_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Particle Buffer"),
            contents: bytemuck::cast_slice(particles),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX,
        });
        let dt_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Delta Time Buffer"),
            size: 4,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let effects_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Effects Buffer"),
            contents: bytemuck::bytes_of(effects),
            usage: wgpu::BufferUsages::UNIFORM,
        });

        let compute_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("Compute Shader"),
            source: wgpu::ShaderSource::Wgsl(gpu.wgsl("compute.wgsl").into()),
        });
        let compute_pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("Compute Pipeline"),
            layout: None,
            module: &compute_shader,
            entry_point: Some("cs_main"),
            compilation_options: Default::default(),
            cache: None,
        });
        let compute_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Compute Bind Group"),
            layout: &compute_pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: particle_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: dt_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: effects_buffer.as_entire_binding(),
                },
            ],
        });

        let render_shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("Render Shader"),
            source: wgpu::ShaderSource::Wgsl(gpu.wgsl("render.wgsl").into()),
        });
        let render_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Render Pipeline"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &render_shader,
                entry_point: Some("vs_render"),
                // The particle buffer read as vertices: position at offset 0, one per particle.
                buffers: &[wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Particle>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &[wgpu::VertexAttribute {
                        format: wgpu::VertexFormat::Float32x2,
                        offset: 0,
                        shader_location: 0,
                    }],
                }],
                compilation_options: Default::default(),
            },
            fragment: Some(wgpu::FragmentState {
                module: &render_shader,
                entry_point: Some("fs_render"),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target.format,
                    blend: Some(wgpu::BlendState::REPLACE),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
                compilation_options: Default::default(),
            }),
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::PointList,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview: None,
            cache: None,
        });
        Particles {
            count: particles.len() as u32,
            particle_buffer,
            dt_buffer,
            compute_pipeline,
            compute_bind_group,
            render_pipeline,
        }
        // kata:solution end
    }

    fn step(&mut self, gpu: &Gpu, dt: f32) {
        // kata:solution begin
        gpu.queue
            .write_buffer(&self.dt_buffer, 0, bytemuck::bytes_of(&dt));
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut cpass = encoder.begin_compute_pass(&Default::default());
            cpass.set_pipeline(&self.compute_pipeline);
            cpass.set_bind_group(0, &self.compute_bind_group, &[]);
            // Round up: (10000 + 63) / 64 = 157 groups, 10048 invocations.
            cpass.dispatch_workgroups(self.count.div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        gpu.queue.submit(std::iter::once(encoder.finish()));
        // kata:solution end
    }

    fn render(&mut self, gpu: &Gpu, target: &Target) {
        // kata:solution begin
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut rpass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Particle Pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            rpass.set_pipeline(&self.render_pipeline);
            rpass.set_vertex_buffer(0, self.particle_buffer.slice(..));
            rpass.draw(0..self.count, 0..1);
        }
        gpu.queue.submit(std::iter::once(encoder.finish()));
        // kata:solution end
    }

    fn particle_buffer(&self) -> &wgpu::Buffer {
        // kata:solution begin
        &self.particle_buffer
        // kata:solution end
    }
}

fn main() -> ExitCode {
    headless::run_simulation::<Particles>()
}
