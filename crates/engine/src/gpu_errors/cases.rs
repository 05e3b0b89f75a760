//! The wgpu mistakes of this course, each made for real on lavapipe: the table the translations
//! are tested against. Every case records the uncaptured errors its calls raise, exactly as
//! the runner's child does (`headless::runner`), so the texts are wgpu's own.

use std::sync::{Arc, Mutex};

use headless::{AdapterChoice, Gpu};
use wgpu::util::DeviceExt;

const SHADER: &str = "
struct Globals { time: f32, pad: vec3<f32> }
@group(0) @binding(0) var<uniform> globals: Globals;
struct VertexInput { @location(0) position: vec3<f32>, @location(1) color: vec3<f32> }
@vertex fn vs_main(in: VertexInput) -> @builtin(position) vec4<f32> {
    return vec4f(in.position * globals.time, 1.0);
}
@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4f(1.0); }
";

const NO_BINDINGS: &str = "
@vertex fn vs_main(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> { return vec4f(p, 1.0); }
@fragment fn fs_main() -> @location(0) vec4<f32> { return vec4f(1.0); }
";

const TWO_INPUTS: &str = "
struct VertexInput { @location(0) position: vec3<f32>, @location(1) color: vec3<f32> }
struct VertexOutput { @builtin(position) clip: vec4<f32>, @location(0) color: vec3<f32> }
@vertex fn vs_main(in: VertexInput) -> VertexOutput { return VertexOutput(vec4f(in.position, 1.0), in.color); }
@fragment fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> { return vec4f(in.color, 1.0); }
";

/// One mistake: its name and what it does.
pub struct Case {
    pub name: &'static str,
    pub make: fn(&Gpu),
}

fn attrs() -> [wgpu::VertexAttribute; 2] {
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3]
}

fn module(gpu: &Gpu, src: &str) -> wgpu::ShaderModule {
    gpu.device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shader"),
            source: wgpu::ShaderSource::Wgsl(src.into()),
        })
}

fn layout_entry(
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn bgl(gpu: &Gpu, entry: wgpu::BindGroupLayoutEntry) -> wgpu::BindGroupLayout {
    gpu.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("Uniform Layout"),
            entries: &[entry],
        })
}

struct PipelineParts<'a> {
    src: &'a str,
    layouts: &'a [&'a wgpu::BindGroupLayout],
    attributes: &'a [wgpu::VertexAttribute],
    stride: u64,
    vs: &'a str,
    format: wgpu::TextureFormat,
}

impl Default for PipelineParts<'_> {
    fn default() -> Self {
        PipelineParts {
            src: NO_BINDINGS,
            layouts: &[],
            attributes: &[],
            stride: 24,
            vs: "vs_main",
            format: wgpu::TextureFormat::Rgba8UnormSrgb,
        }
    }
}

fn pipeline(gpu: &Gpu, parts: PipelineParts) -> wgpu::RenderPipeline {
    let shader = module(gpu, parts.src);
    let layout = gpu
        .device
        .create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("Pipeline Layout"),
            bind_group_layouts: parts.layouts,
            push_constant_ranges: &[],
        });
    let default_attrs = attrs();
    let attributes = if parts.attributes.is_empty() {
        &default_attrs[..]
    } else {
        parts.attributes
    };
    gpu.device
        .create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("Triangle Pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some(parts.vs),
                buffers: &[wgpu::VertexBufferLayout {
                    array_stride: parts.stride,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes,
                }],
                compilation_options: Default::default(),
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                targets: &[Some(parts.format.into())],
                compilation_options: Default::default(),
            }),
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            multiview: None,
            cache: None,
        })
}

fn target(gpu: &Gpu, usage: wgpu::TextureUsages) -> wgpu::Texture {
    gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("Target"),
        size: wgpu::Extent3d {
            width: 64,
            height: 64,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage,
        view_formats: &[],
    })
}

/// Records one render pass on a 64x64 target with `draw`, and submits it.
fn pass(gpu: &Gpu, draw: impl FnOnce(&mut wgpu::RenderPass<'_>)) {
    let texture = target(gpu, wgpu::TextureUsages::RENDER_ATTACHMENT);
    let view = texture.create_view(&Default::default());
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("Triangle Pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &view,
                resolve_target: None,
                ops: Default::default(),
            })],
            ..Default::default()
        });
        draw(&mut pass);
    }
    gpu.queue.submit([encoder.finish()]);
}

fn vertex_buffer(gpu: &Gpu, vertices: usize) -> wgpu::Buffer {
    gpu.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("Vertex Buffer"),
            contents: &vec![0u8; 24 * vertices],
            usage: wgpu::BufferUsages::VERTEX,
        })
}

fn uniform(gpu: &Gpu, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
    gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("Uniform Buffer"),
        size,
        usage,
        mapped_at_creation: false,
    })
}

fn bind_group(gpu: &Gpu, layout: &wgpu::BindGroupLayout, buffer: &wgpu::Buffer) -> wgpu::BindGroup {
    gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("Uniform Bind Group"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    })
}

const UNIFORM: wgpu::BufferBindingType = wgpu::BufferBindingType::Uniform;
const VERTEX: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX;

/// The table: one entry per mistake.
pub const CASES: &[Case] = &[
    Case {
        name: "entry_point_misspelled",
        make: |gpu| {
            pipeline(
                gpu,
                PipelineParts {
                    vs: "vs_mian",
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "layout_missing_binding",
        make: |gpu| {
            pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "binding_type_mismatch",
        make: |gpu| {
            let l = bgl(
                gpu,
                layout_entry(VERTEX, wgpu::BufferBindingType::Storage { read_only: true }),
            );
            pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    layouts: &[&l],
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "binding_visibility",
        make: |gpu| {
            let l = bgl(gpu, layout_entry(wgpu::ShaderStages::FRAGMENT, UNIFORM));
            pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    layouts: &[&l],
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "vertex_attribute_missing",
        make: |gpu| {
            let a = wgpu::vertex_attr_array![0 => Float32x3];
            pipeline(
                gpu,
                PipelineParts {
                    src: TWO_INPUTS,
                    attributes: &a,
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "attribute_beyond_stride",
        make: |gpu| {
            pipeline(
                gpu,
                PipelineParts {
                    stride: 12,
                    ..Default::default()
                },
            );
        },
    },
    Case {
        name: "target_format_mismatch",
        make: |gpu| {
            let p = pipeline(
                gpu,
                PipelineParts {
                    format: wgpu::TextureFormat::Rgba8Unorm,
                    ..Default::default()
                },
            );
            let vb = vertex_buffer(gpu, 3);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..3, 0..1);
            });
        },
    },
    Case {
        name: "bind_group_missing",
        make: |gpu| {
            let l = bgl(gpu, layout_entry(VERTEX, UNIFORM));
            let p = pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    layouts: &[&l],
                    ..Default::default()
                },
            );
            let vb = vertex_buffer(gpu, 3);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..3, 0..1);
            });
        },
    },
    Case {
        name: "bind_group_layout_mismatch",
        make: |gpu| {
            let l = bgl(gpu, layout_entry(VERTEX, UNIFORM));
            let other = bgl(
                gpu,
                layout_entry(wgpu::ShaderStages::VERTEX_FRAGMENT, UNIFORM),
            );
            let p = pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    layouts: &[&l],
                    ..Default::default()
                },
            );
            let u = uniform(gpu, 16, wgpu::BufferUsages::UNIFORM);
            let g = bind_group(gpu, &other, &u);
            let vb = vertex_buffer(gpu, 3);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_bind_group(0, &g, &[]);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..3, 0..1);
            });
        },
    },
    Case {
        name: "uniform_buffer_too_small",
        make: |gpu| {
            let l = bgl(gpu, layout_entry(VERTEX, UNIFORM));
            let p = pipeline(
                gpu,
                PipelineParts {
                    src: SHADER,
                    layouts: &[&l],
                    ..Default::default()
                },
            );
            let u = uniform(gpu, 4, wgpu::BufferUsages::UNIFORM);
            let g = bind_group(gpu, &l, &u);
            let vb = vertex_buffer(gpu, 3);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_bind_group(0, &g, &[]);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..3, 0..1);
            });
        },
    },
    Case {
        name: "buffer_usage_missing_uniform",
        make: |gpu| {
            let l = bgl(gpu, layout_entry(VERTEX, UNIFORM));
            let u = uniform(gpu, 16, wgpu::BufferUsages::COPY_DST);
            bind_group(gpu, &l, &u);
        },
    },
    Case {
        // A uniform buffer where the layout (here written out; from a `var<storage>` with
        // `layout: None`) says storage: the hint offers the shader's declaration first.
        name: "buffer_usage_missing_storage_of_a_uniform",
        make: |gpu| {
            let storage = wgpu::BufferBindingType::Storage { read_only: true };
            let l = bgl(gpu, layout_entry(wgpu::ShaderStages::COMPUTE, storage));
            let u = uniform(
                gpu,
                16,
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::UNIFORM,
            );
            bind_group(gpu, &l, &u);
        },
    },
    Case {
        name: "buffer_usage_missing_copy_dst",
        make: |gpu| {
            let u = uniform(gpu, 16, wgpu::BufferUsages::UNIFORM);
            gpu.queue.write_buffer(&u, 0, &[0u8; 16]);
        },
    },
    Case {
        name: "vertex_buffer_not_set",
        make: |gpu| {
            let p = pipeline(gpu, PipelineParts::default());
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.draw(0..3, 0..1);
            });
        },
    },
    Case {
        name: "draw_beyond_vertex_buffer",
        make: |gpu| {
            let p = pipeline(gpu, PipelineParts::default());
            let vb = vertex_buffer(gpu, 3);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw(0..6, 0..1);
            });
        },
    },
    Case {
        name: "draw_beyond_index_buffer",
        make: |gpu| {
            let p = pipeline(gpu, PipelineParts::default());
            let vb = vertex_buffer(gpu, 4);
            pass(gpu, |pass| {
                pass.set_pipeline(&p);
                pass.set_vertex_buffer(0, vb.slice(..));
                pass.draw_indexed(0..6, 0, 0..1);
            });
        },
    },
    Case {
        name: "bytes_per_row_unaligned",
        make: |gpu| {
            let t = target(
                gpu,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            let b = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("Readback"),
                size: 64 * 64 * 4,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            encoder.copy_texture_to_buffer(
                t.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &b,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(64 * 4 + 4),
                        rows_per_image: None,
                    },
                },
                t.size(),
            );
            gpu.queue.submit([encoder.finish()]);
        },
    },
    Case {
        name: "bytes_per_row_too_small",
        make: |gpu| {
            let t = target(
                gpu,
                wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
            );
            gpu.queue.write_texture(
                t.as_image_copy(),
                &vec![0u8; 64 * 64 * 4],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(64),
                    rows_per_image: None,
                },
                t.size(),
            );
        },
    },
    Case {
        name: "texture_usage_missing_copy_dst",
        make: |gpu| {
            let t = target(gpu, wgpu::TextureUsages::TEXTURE_BINDING);
            gpu.queue.write_texture(
                t.as_image_copy(),
                &vec![0u8; 64 * 64 * 4],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(256),
                    rows_per_image: None,
                },
                t.size(),
            );
        },
    },
];

/// Runs one case on lavapipe and returns the errors wgpu raised, as the child records them.
pub fn raise(gpu: &Gpu, case: &Case) -> Vec<String> {
    let errors = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&errors);
    gpu.device.on_uncaptured_error(Box::new(move |e| {
        sink.lock().unwrap().push(e.to_string());
    }));
    (case.make)(gpu);
    gpu.device.poll(wgpu::Maintain::Wait);
    let out = std::mem::take(&mut *errors.lock().unwrap());
    out
}

/// The lavapipe device the table runs on.
pub fn device() -> Gpu {
    Gpu::new(&AdapterChoice::Lavapipe, std::env::temp_dir()).expect("lavapipe")
}
