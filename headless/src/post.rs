//! Exercise 6's framework: render-to-texture and full-screen passes, building only the passes a
//! scene declares.
//!
//! The student writes the fragment shaders (`bloom.wgsl`); the framework owns everything else
//! (course section 16): it draws its own scene (`shaders/bloom_scene.wgsl`) into a texture,
//! then runs the scene's chain of passes, each a full-screen triangle (`shaders/fullscreen.wgsl`)
//! sampling the previous pass's texture, the last one into the target.
//!
//! Every pass binds the same layout, so a student's shader may use any of its names:
//!
//! | binding | WGSL                                          | holds                         |
//! |---------|-----------------------------------------------|-------------------------------|
//! | 0       | `var scene_texture: texture_2d<f32>`          | the framework's scene         |
//! | 1       | `var samp: sampler`                           | linear, clamped to the edge   |
//! | 2       | `var source: texture_2d<f32>`                 | the previous pass's output    |
//! | 3       | `var bloom_texture: texture_2d<f32>`          | the same (composite's name)   |
//! | 4       | `var<uniform> bloom_intensity: f32`           | [`BLOOM_INTENSITY`]           |
//!
//! Nothing is created for a pass the chain leaves out: no shader module when the chain is
//! empty, no pipeline for a pass not listed, one texture per pass. [`Tally`] counts what was
//! created, and the tests hold it to that.

use crate::protocol::{OutputFile, SceneRequest, TargetFormat, ToWgpu};
use crate::{Gpu, Target};
use std::path::Path;

/// The student's file.
pub const SHADER_FILE: &str = "bloom.wgsl";

/// The value of `bloom_intensity`. Not 1.0, so that a composite that ignores it shows.
pub const BLOOM_INTENSITY: f32 = 0.4;

/// The passes a chain may name, with the entry point each runs.
pub const PASSES: [(&str, &str); 5] = [
    ("threshold", "threshold"),
    ("blur_h", "blur_horizontal"),
    ("blur_v", "blur_vertical"),
    ("composite", "composite"),
    ("vignette", "vignette"),
];

/// The entry point of a pass, or `None` for a name that is not a pass.
pub fn entry_point(pass: &str) -> Option<&'static str> {
    PASSES.iter().find(|(p, _)| *p == pass).map(|(_, e)| *e)
}

/// The format of the scene and of every intermediate texture: values are stored as the shader
/// returns them (no sRGB encoding between passes), eight bits a channel.
const INTERMEDIATE: TargetFormat = TargetFormat::Rgba8Unorm;

const FULLSCREEN_WGSL: &str = include_str!("../../shaders/fullscreen.wgsl");
const SCENE_WGSL: &str = include_str!("../../shaders/bloom_scene.wgsl");

/// What a chain created, for the tests that hold the framework to building only what a scene
/// declares.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Tally {
    /// The passes a pipeline was built for, in chain order.
    pub pipelines: Vec<String>,
    /// Textures created besides the target.
    pub textures: usize,
    /// Render passes recorded, the framework's scene included.
    pub render_passes: usize,
    /// Whether the student's shader module was created at all.
    pub student_module: bool,
}

/// One pass of a chain, built.
struct Pass {
    name: String,
    pipeline: wgpu::RenderPipeline,
}

/// A scene's chain, built: the framework's scene pipeline and one pipeline per declared pass.
pub struct Chain {
    scene_pipeline: wgpu::RenderPipeline,
    scene_bind_group: wgpu::BindGroup,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    intensity: wgpu::Buffer,
    passes: Vec<Pass>,
    /// What was created so far.
    pub tally: Tally,
}

/// What running a chain produced besides the target: the scene and each pass's output, as
/// tightly packed RGBA8 rows, by name (`scene`, then the pass names).
pub type Stages = Vec<(String, Vec<u8>)>;

/// Where an isolated pass's input comes from: the pass's name to its input texture's bytes.
pub type InputSource<'a> = &'a dyn Fn(&str) -> std::io::Result<Vec<u8>>;

impl Chain {
    /// Builds the scene pipeline and one pipeline per pass of `chain`, for targets of
    /// `width` x `height` whose last pass writes `target_format`.
    ///
    /// An unknown pass name is an error (the harness validates chains, so this only fires on a
    /// hand-written request).
    pub fn new(
        gpu: &Gpu,
        chain: &[String],
        width: u32,
        height: u32,
        target_format: wgpu::TextureFormat,
    ) -> Result<Chain, String> {
        for pass in chain {
            if entry_point(pass).is_none() {
                return Err(format!("unknown post-processing pass `{pass}`"));
            }
        }
        let device = &gpu.device;
        let fullscreen = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("framework: fullscreen.wgsl"),
            source: wgpu::ShaderSource::Wgsl(FULLSCREEN_WGSL.into()),
        });
        let (scene_pipeline, scene_bind_group) = scene_pipeline(
            gpu,
            &fullscreen,
            width,
            height,
            chain.is_empty(),
            target_format,
        );
        let layout = pass_layout(device);
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("framework: samp"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        // 16 bytes: a uniform binding is padded to 16 on some backends.
        let mut intensity_bytes = [0u8; 16];
        intensity_bytes[..4].copy_from_slice(&BLOOM_INTENSITY.to_le_bytes());
        let intensity = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("framework: bloom_intensity"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        gpu.queue.write_buffer(&intensity, 0, &intensity_bytes);

        let mut tally = Tally::default();
        let mut passes = Vec::new();
        if !chain.is_empty() {
            let student = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(SHADER_FILE),
                source: wgpu::ShaderSource::Wgsl(gpu.wgsl(SHADER_FILE).into()),
            });
            tally.student_module = true;
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("framework: post-processing pass layout"),
                bind_group_layouts: &[&layout],
                push_constant_ranges: &[],
            });
            for (i, pass) in chain.iter().enumerate() {
                let format = if i + 1 == chain.len() {
                    target_format
                } else {
                    INTERMEDIATE.to_wgpu()
                };
                let entry = entry_point(pass).expect("checked above");
                let pipeline = fullscreen_pipeline(
                    device,
                    pass,
                    Some(&pipeline_layout),
                    &fullscreen,
                    &student,
                    entry,
                    format,
                );
                tally.pipelines.push(pass.clone());
                passes.push(Pass {
                    name: pass.clone(),
                    pipeline,
                });
            }
        }
        Ok(Chain {
            scene_pipeline,
            scene_bind_group,
            layout,
            sampler,
            intensity,
            passes,
            tally,
        })
    }

    /// Draws the scene and runs every pass, the last into `target`. Returns each stage's output
    /// (the scene, then each pass; the last pass's is the target's).
    ///
    /// With `isolated_input`, every pass after the first is run a second time on its own, on
    /// the texture `isolated_input(pass)` returns (the reference's output of the pass before),
    /// and that run's output is reported as the pass's: each pass is then judged on a correct
    /// input, whatever the passes before it did.
    pub fn run(
        &mut self,
        gpu: &Gpu,
        target: &Target,
        isolated_input: Option<InputSource<'_>>,
    ) -> std::io::Result<Stages> {
        let (width, height) = (target.width, target.height);
        if self.passes.is_empty() {
            // No post-processing: the scene goes straight into the target.
            self.draw_scene(gpu, &target.view);
            return Ok(Vec::new());
        }
        let scene = self.texture(gpu, width, height);
        self.draw_scene(gpu, &scene.view);
        let mut stages = vec![(
            "scene".to_string(),
            scene.read_rgba8(&gpu.device, &gpu.queue),
        )];

        // The chained run: each pass samples the one before; the last draws into the target.
        let mut outputs: Vec<Target> = Vec::new();
        for i in 0..self.passes.len() {
            let last = i + 1 == self.passes.len();
            let output = (!last).then(|| self.texture(gpu, width, height));
            let input = outputs.last().unwrap_or(&scene);
            let view = output.as_ref().map(|t| &t.view).unwrap_or(&target.view);
            self.draw_pass(gpu, i, &scene, input, view);
            if let Some(output) = output {
                outputs.push(output);
            }
        }
        for (i, pass) in self.passes.iter().enumerate() {
            let bytes = match outputs.get(i) {
                Some(t) => t.read_rgba8(&gpu.device, &gpu.queue),
                None => target.read_rgba8(&gpu.device, &gpu.queue),
            };
            stages.push((pass.name.clone(), bytes));
        }

        // The isolated runs: the same pipelines, fed the given inputs.
        if let Some(input_of) = isolated_input {
            for i in 1..self.passes.len() {
                let name = self.passes[i].name.clone();
                let bytes = input_of(&name)?;
                if bytes.len() != (width * height * 4) as usize {
                    return Err(std::io::Error::other(format!(
                        "the isolated input of pass {name} has {} bytes, not {}",
                        bytes.len(),
                        width * height * 4
                    )));
                }
                let input = self.texture(gpu, width, height);
                upload(gpu, &input, &bytes);
                let format = if i + 1 == self.passes.len() {
                    target.format
                } else {
                    INTERMEDIATE.to_wgpu()
                };
                let output = self.texture_of(gpu, width, height, format);
                self.draw_pass(gpu, i, &scene, &input, &output.view);
                stages[i + 1].1 = output.read_rgba8(&gpu.device, &gpu.queue);
            }
        }
        Ok(stages)
    }

    fn texture(&mut self, gpu: &Gpu, width: u32, height: u32) -> Target {
        self.texture_of(gpu, width, height, INTERMEDIATE.to_wgpu())
    }

    fn texture_of(
        &mut self,
        gpu: &Gpu,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Target {
        self.tally.textures += 1;
        let format = if format == wgpu::TextureFormat::Rgba8UnormSrgb {
            TargetFormat::Rgba8UnormSrgb
        } else {
            TargetFormat::Rgba8Unorm
        };
        Target::new(&gpu.device, width, height, format)
    }

    fn draw_scene(&mut self, gpu: &Gpu, view: &wgpu::TextureView) {
        self.tally.render_passes += 1;
        draw(
            gpu,
            "framework: bloom scene",
            view,
            &self.scene_pipeline,
            &self.scene_bind_group,
        );
    }

    fn draw_pass(
        &mut self,
        gpu: &Gpu,
        pass: usize,
        scene: &Target,
        input: &Target,
        view: &wgpu::TextureView,
    ) {
        self.tally.render_passes += 1;
        let bind_group = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("framework: post-processing inputs"),
            layout: &self.layout,
            entries: &[
                texture_entry(0, &scene.view),
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
                texture_entry(2, &input.view),
                texture_entry(3, &input.view),
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: self.intensity.as_entire_binding(),
                },
            ],
        });
        let pass = &self.passes[pass];
        draw(gpu, &pass.name, view, &pass.pipeline, &bind_group);
    }
}

fn texture_entry(binding: u32, view: &wgpu::TextureView) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: wgpu::BindingResource::TextureView(view),
    }
}

/// Records and submits one full-screen draw.
fn draw(
    gpu: &Gpu,
    label: &str,
    view: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let mut encoder = gpu
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
    gpu.queue.submit(Some(encoder.finish()));
}

/// Writes tightly packed RGBA8 rows into a texture.
fn upload(gpu: &Gpu, target: &Target, bytes: &[u8]) {
    gpu.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &target.texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        bytes,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * target.width),
            rows_per_image: Some(target.height),
        },
        wgpu::Extent3d {
            width: target.width,
            height: target.height,
            depth_or_array_layers: 1,
        },
    );
}

/// The one bind group layout every pass uses (the table in the module docs).
fn pass_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let texture = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("framework: post-processing bindings"),
        entries: &[
            texture(0),
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
            texture(2),
            texture(3),
            wgpu::BindGroupLayoutEntry {
                binding: 4,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
        ],
    })
}

/// A full-screen pipeline: the framework's triangle and a fragment entry point.
fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    layout: Option<&wgpu::PipelineLayout>,
    fullscreen: &wgpu::ShaderModule,
    fragment: &wgpu::ShaderModule,
    entry: &str,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout,
        vertex: wgpu::VertexState {
            module: fullscreen,
            entry_point: Some("vs_fullscreen"),
            buffers: &[],
            compilation_options: Default::default(),
        },
        fragment: Some(wgpu::FragmentState {
            module: fragment,
            entry_point: Some(entry),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
            compilation_options: Default::default(),
        }),
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        multiview: None,
        cache: None,
    })
}

/// The framework's scene pipeline and its uniform (the target's size).
fn scene_pipeline(
    gpu: &Gpu,
    fullscreen: &wgpu::ShaderModule,
    width: u32,
    height: u32,
    into_target: bool,
    target_format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroup) {
    let device = &gpu.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("framework: bloom_scene.wgsl"),
        source: wgpu::ShaderSource::Wgsl(SCENE_WGSL.into()),
    });
    let resolution = [width as f32, height as f32, 0.0, 0.0];
    let uniform = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("framework: scene resolution"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    gpu.queue
        .write_buffer(&uniform, 0, bytemuck::cast_slice(&resolution));
    let format = if into_target {
        target_format
    } else {
        INTERMEDIATE.to_wgpu()
    };
    // Its one uniform is found by the shader's own layout (`layout: None`).
    let pipeline = fullscreen_pipeline(
        device,
        "framework: bloom scene",
        None,
        fullscreen,
        &module,
        "fs_scene",
        format,
    );
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("framework: scene uniforms"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    (pipeline, bind_group)
}

/// The file a scene's isolated input for `pass` is read from, in the output folder.
pub fn input_file(scene: &str, pass: &str) -> String {
    format!("{scene}.{pass}.input.rgba")
}

/// The `main` of Exercise 6: `fn main() -> ExitCode { headless::post::run() }`. The student's
/// part is all in `bloom.wgsl`.
pub fn run() -> std::process::ExitCode {
    crate::runner::serve(drawer)
}

/// The runner's drawer for post-processing scenes: builds the scene's chain, runs it, and
/// writes each stage as a named output.
fn drawer(
    gpu: &Gpu,
    scene: &SceneRequest,
    target: &Target,
    output_dir: &Path,
) -> std::io::Result<Vec<OutputFile>> {
    let (chain, isolate) = match &scene.post {
        Some(post) => (post.chain.clone(), post.isolate),
        None => (Vec::new(), false),
    };
    let mut built = Chain::new(gpu, &chain, target.width, target.height, target.format)
        .map_err(std::io::Error::other)?;
    let read_input = |pass: &str| std::fs::read(output_dir.join(input_file(&scene.name, pass)));
    let stages = built.run(
        gpu,
        target,
        isolate.then_some(&read_input as InputSource<'_>),
    )?;
    stages
        .iter()
        .map(|(name, bytes)| crate::runner::write_output(output_dir, &scene.name, name, bytes))
        .collect()
}
