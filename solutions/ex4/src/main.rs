//! Exercise 4 (course section 12): render a textured quad.
//!
// kata:solution begin
//! The course's code, on the grader's offscreen `Target`. Besides the course's quad, the grader's
//! bonus scenes ask for the section's two challenges through `frame.variant`: `linear-filter`
//! (the quad enlarged to ±0.9, sampled with Linear filtering) and `repeat` (UVs from 0 to 3 with
//! the Repeat address mode).
// kata:solution end

use headless::{Exercise, Frame, Gpu, Target};
use std::process::ExitCode;
// kata:solution begin
use wgpu::util::DeviceExt;
// kata:solution end

// kata:solution begin
// Vertex data structure — must match the shader's VertexInput
#[repr(C)]
#[derive(Copy, Clone, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    uv: [f32; 2],
}
// kata:solution end

// kata:solution begin
impl Vertex {
    /// Describe the memory layout for the GPU: position at offset 0, uv at offset 12.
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
                    format: wgpu::VertexFormat::Float32x2,
                    offset: 12,
                    shader_location: 1, // @location(1) uv
                },
            ],
        }
    }
}

// Two triangles forming a quad
#[rustfmt::skip]
const VERTICES: &[Vertex] = &[
    // Triangle 1 (top-left half)
    Vertex { position: [-0.5, 0.5, 0.0], uv: [0.0, 0.0] }, // top-left
    Vertex { position: [-0.5, -0.5, 0.0], uv: [0.0, 1.0] }, // bottom-left
    Vertex { position: [0.5, 0.5, 0.0], uv: [1.0, 0.0] }, // top-right
    // Triangle 2 (bottom-right half)
    Vertex { position: [0.5, 0.5, 0.0], uv: [1.0, 0.0] }, // top-right
    Vertex { position: [-0.5, -0.5, 0.0], uv: [0.0, 1.0] }, // bottom-left
    Vertex { position: [0.5, -0.5, 0.0], uv: [1.0, 1.0] }, // bottom-right
];

/// Generate a checkerboard pattern as RGBA bytes: cells of `cell_size` pixels, light (255) where
/// the cell's column plus row is even, dark grey (80) elsewhere, opaque.
// The course's code as printed (`% 2 == 0`, not `is_multiple_of(2)`).
#[allow(clippy::manual_is_multiple_of)]
// kata:solution end
fn make_checkerboard(width: u32, height: u32, cell_size: u32) -> Vec<u8> {
    // kata:solution begin
    let mut pixels = Vec::with_capacity((width * height * 4) as usize);
    for y in 0..height {
        for x in 0..width {
            let is_white = ((x / cell_size) + (y / cell_size)) % 2 == 0;
            let val = if is_white { 255u8 } else { 80u8 };
            pixels.push(val); // R
            pixels.push(val); // G
            pixels.push(val); // B
            pixels.push(255); // A
        }
    }
    pixels
    // kata:solution end
}

// kata:solution begin
/// What the course keeps in `GpuState`: the pipeline, the quad and its texture's bind group;
/// the view and layout again for the challenges, and the checkerboard's bytes for the grader.
// kata:solution end
struct TexturedQuad {
    // kata:solution begin
    pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    bind_group_layout: wgpu::BindGroupLayout,
    texture_view: wgpu::TextureView,
    // kata:solution end
    /// What `make_checkerboard(256, 256, 32)` returned: the grader checks these bytes.
    checkerboard: Vec<u8>,
}

impl Exercise for TexturedQuad {
    fn new(gpu: &Gpu, target: &Target) -> Self {
        // kata:solution begin
        let device = &gpu.device;
        let queue = &gpu.queue;
        // Create the shader module from WGSL source
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("Textured Quad Shader"),
            source: wgpu::ShaderSource::Wgsl(gpu.wgsl("shader.wgsl").into()),
        });

        // Step 5: create the texture, view, and sampler
        let tex_size = 256u32;
        let tex_data = make_checkerboard(tex_size, tex_size, 32);
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("Checkerboard Texture"),
            size: wgpu::Extent3d {
                width: tex_size,
                height: tex_size,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &tex_data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * tex_size),
                rows_per_image: Some(tex_size),
            },
            wgpu::Extent3d {
                width: tex_size,
                height: tex_size,
                depth_or_array_layers: 1,
            },
        );
        let texture_view = texture.create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("Checkerboard Sampler"),
            mag_filter: wgpu::FilterMode::Nearest, // crisp pixels for checkerboard
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });

        // Step 6: bind group setup
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Texture Bind Group Layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let bind_group = texture_bind_group(device, &bind_group_layout, &texture_view, &sampler);

        // The render pipeline: Exercise 2's, with the texture's layout and the new vertex layout
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("Pipeline Layout"),
            bind_group_layouts: &[&bind_group_layout],
            push_constant_ranges: &[],
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Textured Quad Pipeline"),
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
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Vertex Buffer"),
            contents: bytemuck::cast_slice(VERTICES),
            usage: wgpu::BufferUsages::VERTEX,
        });
        TexturedQuad {
            pipeline,
            vertex_buffer,
            bind_group,
            bind_group_layout,
            texture_view,
            checkerboard: tex_data,
        }
        // kata:solution end
    }

    fn render(&mut self, gpu: &Gpu, target: &Target, frame: &Frame) {
        // kata:solution begin
        // A bonus scene names one of the course's challenges; it gets its own quad and sampler.
        let challenge = frame
            .variant
            .as_deref()
            .and_then(|variant| self.challenge(gpu, variant));
        let (vertex_buffer, bind_group) = match &challenge {
            Some((vertex_buffer, bind_group)) => (vertex_buffer, bind_group),
            None => (&self.vertex_buffer, &self.bind_group),
        };
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("Textured Quad Pass"),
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
            // Step 7: draw the quad
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.set_vertex_buffer(0, vertex_buffer.slice(..));
            pass.draw(0..6, 0..1); // 6 vertices = 2 triangles = 1 quad
        }
        gpu.queue.submit(std::iter::once(encoder.finish()));
        // kata:solution end
    }

    fn output(&mut self, _gpu: &Gpu, name: &str) -> Option<Vec<u8>> {
        // The grader checks make_checkerboard's bytes as a fact of their own: keep this.
        (name == "checkerboard").then(|| self.checkerboard.clone())
    }
    // kata:solution begin
}

impl TexturedQuad {
    /// The vertex buffer and bind group of one of the course's challenges, by the name the
    /// grader's bonus scene gives it; `None` for a name this code does not know.
    fn challenge(&self, gpu: &Gpu, variant: &str) -> Option<(wgpu::Buffer, wgpu::BindGroup)> {
        let (sampler, vertices): (wgpu::SamplerDescriptor, Vec<Vertex>) = match variant {
            // "change the sampler's mag_filter from Nearest to Linear and see how the
            // checkerboard edges become blurred when the quad is large"
            "linear-filter" => (
                wgpu::SamplerDescriptor {
                    label: Some("Linear Sampler"),
                    mag_filter: wgpu::FilterMode::Linear,
                    min_filter: wgpu::FilterMode::Linear,
                    ..Default::default()
                },
                VERTICES
                    .iter()
                    .map(|v| Vertex {
                        position: [v.position[0] * 1.8, v.position[1] * 1.8, v.position[2]],
                        uv: v.uv,
                    })
                    .collect(),
            ),
            // "set address_mode_u and address_mode_v to Repeat, and change the UVs to go from 0
            // to 3"
            "repeat" => (
                wgpu::SamplerDescriptor {
                    label: Some("Repeat Sampler"),
                    address_mode_u: wgpu::AddressMode::Repeat,
                    address_mode_v: wgpu::AddressMode::Repeat,
                    mag_filter: wgpu::FilterMode::Nearest,
                    min_filter: wgpu::FilterMode::Nearest,
                    ..Default::default()
                },
                VERTICES
                    .iter()
                    .map(|v| Vertex {
                        position: v.position,
                        uv: [v.uv[0] * 3.0, v.uv[1] * 3.0],
                    })
                    .collect(),
            ),
            _ => return None,
        };
        let device = &gpu.device;
        let sampler = device.create_sampler(&sampler);
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Challenge Vertex Buffer"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let bind_group = texture_bind_group(
            device,
            &self.bind_group_layout,
            &self.texture_view,
            &sampler,
        );
        Some((vertex_buffer, bind_group))
    }
}

/// The course's texture bind group: the view at binding 0, the sampler at binding 1.
fn texture_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    texture_view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("Texture Bind Group"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(texture_view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(sampler),
            },
        ],
    })
    // kata:solution end
}

fn main() -> ExitCode {
    headless::run::<TexturedQuad>()
}
