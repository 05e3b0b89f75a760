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
// kata:solution begin
use wgpu::util::DeviceExt;

// Vertex data structure — must match the shader's VertexInput
#[repr(C)]
#[derive(Copy, Clone, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    color: [f32; 3],
}
// kata:solution end

// kata:solution begin
impl Vertex {
    /// Describe the memory layout for the GPU.
    fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 0,
                    shader_location: 0, // @location(0) position
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 12,
                    shader_location: 1, // @location(1) color
                },
            ],
        }
    }
}
// kata:solution end

// kata:solution begin
// Three vertices forming a coloured triangle
#[rustfmt::skip]
const VERTICES: &[Vertex] = &[
    Vertex { position: [0.0, 0.5, 0.0], color: [1.0, 0.0, 0.0] }, // top — red
    Vertex { position: [-0.5, -0.5, 0.0], color: [0.0, 1.0, 0.0] }, // bottom-left — green
    Vertex { position: [0.5, -0.5, 0.0], color: [0.0, 0.0, 1.0] }, // bottom-right — blue
];

/// What the course keeps in `GpuState` besides the device: the pipeline and the vertex buffer.
// kata:solution end
struct Triangle {
    // kata:solution begin
    pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    // kata:solution end
}

impl Exercise for Triangle {
    fn new(gpu: &Gpu, target: &Target) -> Self {
        // kata:solution begin
        let device = &gpu.device;
        // Create the shader module from WGSL source
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("Triangle Shader"),
            source: wgpu::ShaderSource::Wgsl(gpu.wgsl("shader.wgsl").into()),
        });
        // Create the render pipeline
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("Pipeline Layout"),
            bind_group_layouts: &[],
            push_constant_ranges: &[],
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Triangle Pipeline"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                buffers: &[Vertex::layout()],
                compilation_options: Default::default(),
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target.format,
                    blend: Some(wgpu::BlendState::REPLACE),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
                compilation_options: Default::default(),
            }),
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                strip_index_format: None,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Back),
                unclipped_depth: false,
                polygon_mode: wgpu::PolygonMode::Fill,
                conservative: false,
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview: None,
            cache: None,
        });
        // Create the vertex buffer
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Vertex Buffer"),
            contents: bytemuck::cast_slice(VERTICES),
            usage: wgpu::BufferUsages::VERTEX,
        });
        Triangle {
            pipeline,
            vertex_buffer,
        }
        // kata:solution end
    }

    fn render(&mut self, gpu: &Gpu, target: &Target, _frame: &Frame) {
        // kata:solution begin
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Triangle Pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 0.1,
                            g: 0.1,
                            b: 0.1,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                ..Default::default()
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
            pass.draw(0..3, 0..1); // 3 vertices, 1 instance
        }
        gpu.queue.submit(std::iter::once(encoder.finish()));
        // kata:solution end
    }
}

fn main() -> ExitCode {
    headless::run::<Triangle>()
}
