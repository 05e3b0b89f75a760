//! Exercise 3 (course section 10): animate the triangle with a time uniform.
//!
//! This starts as Exercise 2's solution. Add the time uniform buffer, its bind group layout and
//! bind group, put the layout in the pipeline layout, write `frame.time` (seconds, supplied by
//! the grader) into the buffer every frame and bind the group. The grader renders at several
//! fixed times. Grade your work with `cargo run -p harness -- check ex3`.

use headless::{Exercise, Frame, Gpu, Target};
use std::process::ExitCode;
use wgpu::util::DeviceExt;

// Vertex data structure — must match the shader's VertexInput
#[repr(C)]
#[derive(Copy, Clone, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    color: [f32; 3],
}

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

// Three vertices forming a coloured triangle
#[rustfmt::skip]
const VERTICES: &[Vertex] = &[
    Vertex { position: [0.0, 0.5, 0.0], color: [1.0, 0.0, 0.0] }, // top — red
    Vertex { position: [-0.5, -0.5, 0.0], color: [0.0, 1.0, 0.0] }, // bottom-left — green
    Vertex { position: [0.5, -0.5, 0.0], color: [0.0, 0.0, 1.0] }, // bottom-right — blue
];

// kata:solution begin
/// Exercise 2's pipeline and vertex buffer, plus the time uniform and its bind group.
// kata:solution end
struct AnimatedTriangle {
    pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    // kata:solution begin
    time_buffer: wgpu::Buffer,
    time_bind_group: wgpu::BindGroup,
    // kata:solution end
}

impl Exercise for AnimatedTriangle {
    fn new(gpu: &Gpu, target: &Target) -> Self {
        let device = &gpu.device;
        // Create the shader module from WGSL source
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("Triangle Shader"),
            source: wgpu::ShaderSource::Wgsl(gpu.wgsl("shader.wgsl").into()),
            // kata:solution begin
        });
        // Create the uniform buffer (4 bytes for one f32)
        let time_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Time Uniform Buffer"),
            size: std::mem::size_of::<f32>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        // Create a bind group layout
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Time Bind Group Layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
            // kata:solution end
        });
        // kata:solution begin
        // Create the bind group
        let time_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("Time Bind Group"),
            layout: &bind_group_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: time_buffer.as_entire_binding(),
            }],
        });
        // Update the pipeline layout to include our bind group
        // kata:solution end
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            // kata:solution begin
            label: Some("Animated Pipeline Layout"),
            bind_group_layouts: &[&bind_group_layout],
            // kata:solution end
            push_constant_ranges: &[],
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            // kata:solution begin
            label: Some("Animated Triangle Pipeline"),
            // kata:solution end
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
        AnimatedTriangle {
            pipeline,
            vertex_buffer,
            // kata:solution begin
            time_buffer,
            time_bind_group,
            // kata:solution end
        }
    }

    // kata:solution begin
    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame) {
        // The grader supplies the time; the course computes it with `start_time.elapsed()`.
        gpu.queue
            .write_buffer(&self.time_buffer, 0, bytemuck::cast_slice(&[frame.time]));
        // kata:solution end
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
            // kata:solution begin
            pass.set_bind_group(0, &self.time_bind_group, &[]); // group 0
                                                                // kata:solution end
            pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
            pass.draw(0..3, 0..1); // 3 vertices, 1 instance
        }
        gpu.queue.submit(std::iter::once(encoder.finish()));
    }
}

fn main() -> ExitCode {
    headless::run::<AnimatedTriangle>()
}
