//! Exercise 7's framework side: the glyph's signed distance field, made on the CPU from analytic
//! shapes, and the quad that shows it at a scene's scale and rotation through the student's
//! fragment shaders (`sdf.wgsl`: `fs_fill`, `fs_outline`).
//!
//! The student writes only WGSL, so the Rust is the framework's: `exercises/ex7/src/main.rs` is
//! `fn main() -> ExitCode { headless::sdf::run() }`. Making the texture here (no font file, no
//! asset) keeps it deterministic and lets the grader know the exact shape it shows.

use crate::protocol::{OutputFile, SceneRequest};
use crate::{Gpu, Target};
use std::path::Path;
use std::process::ExitCode;

/// Texels along each side of the SDF texture: the course's "one small texture (e.g., 64x64 per
/// glyph)".
pub const TEXTURE_SIZE: u32 = 64;

/// Texels of signed distance the texture's 0..1 range spans: a texel at `SPREAD / 2` texels
/// inside the edge stores 1.0, at `SPREAD / 2` outside 0.0. Eight leaves room for the course's
/// outline at 0.35 (1.2 texels outside the edge) and makes its fixed (0.45, 0.55) band 0.8
/// texels wide: about right on a glyph of 80 pixels, 22 pixels wide on one of 1800.
pub const SPREAD: f32 = 8.0;

/// The colour behind the glyph (the render pass's clear), linear = stored on the Rgba8Unorm
/// target.
pub const BACKGROUND: [f64; 3] = [0.1, 0.1, 0.15];

/// `style.fill_color`, which the student's shaders read from binding 2.
pub const FILL: [f32; 4] = [0.95, 0.9, 0.8, 1.0];

/// `style.outline_color`.
pub const OUTLINE: [f32; 4] = [0.9, 0.3, 0.1, 1.0];

/// The shader file the student writes.
pub const SHADER_FILE: &str = "sdf.wgsl";

const QUAD_WGSL: &str = include_str!("../../shaders/sdf_quad.wgsl");

/// The glyph: a lower-case "q" with a flick at the foot of its stem, built from a ring and two
/// capsules, so that a mirror, a flip or a rotation the wrong way shows. Coordinates are the
/// texture's UV (0, 0 top-left, y down); the result is the signed distance in UV units,
/// positive inside (the course's texture convention: above 0.5 inside).
pub fn glyph_distance(u: f32, v: f32) -> f32 {
    let ring = 0.065 - ((u - 0.42).hypot(v - 0.42) - 0.22).abs();
    let stem = 0.065 - capsule_distance((u, v), (0.64, 0.30), (0.64, 0.84));
    let flick = 0.05 - capsule_distance((u, v), (0.64, 0.84), (0.80, 0.76));
    ring.max(stem).max(flick)
}

/// Distance from `p` to the segment from `a` to `b`.
fn capsule_distance(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    let (px, py) = (p.0 - a.0, p.1 - a.1);
    let (bx, by) = (b.0 - a.0, b.1 - a.1);
    let t = ((px * bx + py * by) / (bx * bx + by * by)).clamp(0.0, 1.0);
    (px - bx * t).hypot(py - by * t)
}

/// The texture's texels, one byte each (R8Unorm), top row first: `clamp(0.5 + d / SPREAD, 0,
/// 1)` with `d` the signed distance in texels at the texel's centre.
pub fn texture_bytes() -> Vec<u8> {
    let n = TEXTURE_SIZE;
    (0..n * n)
        .map(|i| {
            let (x, y) = (i % n, i / n);
            let u = (x as f32 + 0.5) / n as f32;
            let v = (y as f32 + 0.5) / n as f32;
            let texels = glyph_distance(u, v) * n as f32;
            ((0.5 + texels / SPREAD).clamp(0.0, 1.0) * 255.0).round() as u8
        })
        .collect()
}

/// Which of the student's fragment entry points a scene draws with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// `fs_fill`: the glyph, anti-aliased with `smoothstep` and `fwidth`.
    Fill,
    /// `fs_outline`: the course's outline effect.
    Outline,
}

impl Effect {
    /// The entry point's name in `sdf.wgsl`.
    pub fn entry_point(self) -> &'static str {
        match self {
            Effect::Fill => "fs_fill",
            Effect::Outline => "fs_outline",
        }
    }
}

/// How a scene shows the glyph, parsed from its `frame.variant`, e.g.
/// `"effect=fill scale=7.03125 rotate=30 focus=0.22,0.22"` (every key optional).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The entry point.
    pub effect: Effect,
    /// The quad's side as a fraction of the target's height (hidden scenes of other target
    /// sizes so draw the glyph at other sizes).
    pub scale: f32,
    /// Degrees, counter-clockwise on screen.
    pub rotate: f32,
    /// The UV shown at the target's centre.
    pub focus: [f32; 2],
}

impl Default for Placement {
    fn default() -> Self {
        Placement {
            effect: Effect::Fill,
            scale: 0.75,
            rotate: 0.0,
            focus: [0.5, 0.5],
        }
    }
}

impl Placement {
    /// Parses a scene's variant; `None` is the default placement. The variants come from the
    /// harness's course files, so an unknown key is the course's bug and is reported as such.
    pub fn parse(variant: Option<&str>) -> Result<Placement, String> {
        let mut placement = Placement::default();
        for item in variant.unwrap_or("").split_whitespace() {
            let (key, value) = item
                .split_once('=')
                .ok_or_else(|| format!("'{item}' is not key=value"))?;
            let number = |text: &str| {
                text.parse::<f32>()
                    .map_err(|_| format!("'{item}': '{text}' is not a number"))
            };
            match key {
                "effect" => {
                    placement.effect = match value {
                        "fill" => Effect::Fill,
                        "outline" => Effect::Outline,
                        _ => return Err(format!("'{item}': effect is fill or outline")),
                    }
                }
                "scale" => placement.scale = number(value)?,
                "rotate" => placement.rotate = number(value)?,
                "focus" => {
                    let (u, v) = value
                        .split_once(',')
                        .ok_or_else(|| format!("'{item}': focus is U,V"))?;
                    placement.focus = [number(u)?, number(v)?];
                }
                _ => return Err(format!("'{item}': unknown key {key}")),
            }
        }
        Ok(placement)
    }

    /// The quad's side in pixels on a target `height` pixels high.
    pub fn size_px(&self, height: u32) -> f32 {
        self.scale * height as f32
    }
}

/// The `main` of Exercise 7: `fn main() -> ExitCode { headless::sdf::run() }`.
pub fn run() -> ExitCode {
    crate::runner::serve(draw)
}

/// The vertex shader's uniform (`Placement` in shaders/sdf_quad.wgsl).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct PlacementUniform {
    target_size: [f32; 2],
    focus: [f32; 2],
    size: f32,
    angle: f32,
    _pad: [f32; 2],
}

/// The fragment shaders' uniform (`Style` in sdf.wgsl).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct StyleUniform {
    fill_color: [f32; 4],
    outline_color: [f32; 4],
}

fn draw(
    gpu: &Gpu,
    scene: &SceneRequest,
    target: &Target,
    _output_dir: &Path,
) -> std::io::Result<Vec<OutputFile>> {
    let placement =
        Placement::parse(scene.frame.variant.as_deref()).map_err(std::io::Error::other)?;
    let device = &gpu.device;
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("framework: glyph SDF"),
        size: wgpu::Extent3d {
            width: TEXTURE_SIZE,
            height: TEXTURE_SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    gpu.queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &texture_bytes(),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(TEXTURE_SIZE),
            rows_per_image: Some(TEXTURE_SIZE),
        },
        texture.size(),
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    // Linear filtering: the distance between texels is interpolated, which is what makes the
    // edge smooth at any magnification. Clamp, so the quad's border shows the outside value.
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("framework: glyph sampler"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let placement_buffer = uniform(
        gpu,
        "framework: placement",
        bytemuck::bytes_of(&PlacementUniform {
            target_size: [target.width as f32, target.height as f32],
            focus: placement.focus,
            size: placement.size_px(target.height),
            angle: placement.rotate.to_radians(),
            _pad: [0.0; 2],
        }),
    );
    let style_buffer = uniform(
        gpu,
        "framework: style",
        bytemuck::bytes_of(&StyleUniform {
            fill_color: FILL,
            outline_color: OUTLINE,
        }),
    );
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("framework: sdf bindings"),
        entries: &[
            layout_entry(0, wgpu::ShaderStages::FRAGMENT, texture_binding()),
            layout_entry(
                1,
                wgpu::ShaderStages::FRAGMENT,
                wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            ),
            layout_entry(2, wgpu::ShaderStages::FRAGMENT, uniform_binding()),
            layout_entry(3, wgpu::ShaderStages::VERTEX, uniform_binding()),
        ],
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("framework: sdf bindings"),
        layout: &layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: style_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: placement_buffer.as_entire_binding(),
            },
        ],
    });
    let quad = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("framework: sdf_quad.wgsl"),
        source: wgpu::ShaderSource::Wgsl(QUAD_WGSL.into()),
    });
    let student = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(SHADER_FILE),
        source: wgpu::ShaderSource::Wgsl(gpu.wgsl(SHADER_FILE).into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("framework: sdf pipeline layout"),
        bind_group_layouts: &[&layout],
        push_constant_ranges: &[],
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("framework: sdf pipeline"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &quad,
            entry_point: Some("vs_quad"),
            buffers: &[],
            compilation_options: Default::default(),
        },
        fragment: Some(wgpu::FragmentState {
            module: &student,
            entry_point: Some(placement.effect.entry_point()),
            targets: &[Some(wgpu::ColorTargetState {
                format: target.format,
                // The shaders return coverage as alpha; blending lays it over the background.
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
            compilation_options: Default::default(),
        }),
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            // A rotation may turn the strip either way round: draw both windings.
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        multiview: None,
        cache: None,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("framework: sdf frame"),
    });
    {
        let [r, g, b] = BACKGROUND;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("framework: sdf pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.view,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..4, 0..1);
    }
    gpu.queue.submit(Some(encoder.finish()));
    Ok(Vec::new())
}

fn uniform(gpu: &Gpu, label: &str, contents: &[u8]) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    gpu.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage: wgpu::BufferUsages::UNIFORM,
        })
}

fn layout_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    }
}

fn texture_binding() -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type: wgpu::TextureSampleType::Float { filterable: true },
        view_dimension: wgpu::TextureViewDimension::D2,
        multisampled: false,
    }
}

fn uniform_binding() -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_texture_follows_the_course_convention() {
        let bytes = texture_bytes();
        let at = |u: f32, v: f32| {
            let x = (u * TEXTURE_SIZE as f32) as u32;
            let y = (v * TEXTURE_SIZE as f32) as u32;
            bytes[(y * TEXTURE_SIZE + x) as usize]
        };
        // Inside the stem (near its middle line, 4 texels from its edges), outside at the
        // corner, the ring's hole outside.
        assert!(at(0.64, 0.6) > 230, "{}", at(0.64, 0.6));
        assert_eq!(at(0.02, 0.02), 0);
        assert_eq!(at(0.42, 0.42), 0);
        // The edge of the ring's left side is 0.5, within a byte's rounding of a texel.
        assert!(glyph_distance(0.135, 0.42).abs() < 1e-3);
    }

    #[test]
    fn the_glyph_is_not_symmetric() {
        let n = 32;
        let inside = |u: f32, v: f32| glyph_distance(u, v) > 0.0;
        let mut mirrored_differs = 0;
        let mut flipped_differs = 0;
        for i in 0..n * n {
            let u = (i % n) as f32 / n as f32;
            let v = (i / n) as f32 / n as f32;
            mirrored_differs += (inside(u, v) != inside(1.0 - u, v)) as u32;
            flipped_differs += (inside(u, v) != inside(u, 1.0 - v)) as u32;
        }
        assert!(mirrored_differs > 100, "{mirrored_differs}");
        assert!(flipped_differs > 100, "{flipped_differs}");
    }

    #[test]
    fn variants_parse() {
        let p = Placement::parse(Some("effect=outline scale=7.5 rotate=30 focus=0.2,0.3")).unwrap();
        assert_eq!(p.effect, Effect::Outline);
        assert_eq!(p.scale, 7.5);
        assert_eq!(p.rotate, 30.0);
        assert_eq!(p.focus, [0.2, 0.3]);
        assert_eq!(Placement::parse(None).unwrap(), Placement::default());
        assert!(Placement::parse(Some("zoom=2")).is_err());
        assert!(Placement::parse(Some("scale=big")).is_err());
    }
}
