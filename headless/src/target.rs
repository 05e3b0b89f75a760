//! The offscreen render target and its readback with wgpu's 256-byte row alignment.

use crate::protocol::{TargetFormat, ToWgpu};

/// An offscreen texture standing in for the window surface of the course.
pub struct Target {
    /// The texture rendered into; it can be copied from (for readback).
    pub texture: wgpu::Texture,
    /// A view of the whole texture: the `view` of the course's render pass.
    pub view: wgpu::TextureView,
    /// The texture's format: use it where the course writes `config.format`.
    pub format: wgpu::TextureFormat,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Target {
    /// Creates a target of the given size and format, usable as a render attachment, a copy
    /// source and destination (readback, blits) and a sampled texture (post-processing).
    pub fn new(device: &wgpu::Device, width: u32, height: u32, format: TargetFormat) -> Target {
        let format = format.to_wgpu();
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("Offscreen target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Target {
            texture,
            view,
            format,
            width,
            height,
        }
    }

    /// Copies the target back to the CPU as tightly packed RGBA8 rows (top row first): the raw
    /// bytes the texture stores, sRGB-encoded for an sRGB format.
    pub fn read_rgba8(&self, device: &wgpu::Device, queue: &wgpu::Queue) -> Vec<u8> {
        let row = self.width as usize * 4;
        // wgpu requires bytes_per_row to be a multiple of 256 for texture-to-buffer copies.
        let padded_row = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("Readback"),
            size: (padded_row * self.height as usize) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("Readback encoder"),
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row as u32),
                    rows_per_image: Some(self.height),
                },
            },
            self.texture.size(),
        );
        queue.submit(std::iter::once(encoder.finish()));
        let slice = buffer.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        device.poll(wgpu::Maintain::Wait);
        let mapped = slice.get_mapped_range();
        let mut pixels = Vec::with_capacity(row * self.height as usize);
        for padded in mapped.chunks_exact(padded_row) {
            pixels.extend_from_slice(&padded[..row]);
        }
        drop(mapped);
        buffer.unmap();
        pixels
    }
}
