//! Exercise 5's particles as both sides see them, and the framework's readback of a storage
//! buffer.

/// Both live with the runner protocol (`kata-protocol`): the harness writes particles to the
/// child and reads them back, and the bonus effects are part of a scene's request.
pub use crate::protocol::{Effects, Particle};

const COPY_STORAGE_WGSL: &str = include_str!("../../shaders/copy_storage.wgsl");

/// Workgroup size of the copy shader.
const COPY_GROUP: u32 = 256;

/// Reads `bytes` bytes of a STORAGE buffer back to the CPU through a compute copy, so the buffer
/// needs no COPY_SRC usage. For several reads of one size, [`StorageReader`] builds the copy
/// pipeline and buffers once.
pub fn read_storage(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    source: &wgpu::Buffer,
    bytes: u64,
) -> Vec<u8> {
    StorageReader::new(device, bytes).read(device, queue, source)
}

/// The framework's readback of a storage buffer of one size: the copy pipeline (a compute
/// shader lavapipe compiles with LLVM: milliseconds, so once per scene, not per checkpoint),
/// its destination and the staging buffer, made once and reused for every read.
pub struct StorageReader {
    bytes: u64,
    pipeline: wgpu::ComputePipeline,
    destination: wgpu::Buffer,
    staging: wgpu::Buffer,
}

impl StorageReader {
    /// A reader of `bytes` bytes (a multiple of 4).
    pub fn new(device: &wgpu::Device, bytes: u64) -> StorageReader {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("framework: copy_storage.wgsl"),
            source: wgpu::ShaderSource::Wgsl(COPY_STORAGE_WGSL.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("framework: copy storage"),
            layout: None,
            module: &module,
            entry_point: Some("copy_words"),
            compilation_options: Default::default(),
            cache: None,
        });
        let destination = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("framework: readback copy"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("framework: readback staging"),
            size: bytes,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        StorageReader {
            bytes,
            pipeline,
            destination,
            staging,
        }
    }

    /// Copies the first `bytes` bytes of `source` (which may differ from read to read: a
    /// student's ping-pong buffers) and waits for them.
    pub fn read(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        source: &wgpu::Buffer,
    ) -> Vec<u8> {
        let bytes = self.bytes;
        let words = (bytes / 4) as u32;
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("framework: copy storage"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: source,
                        offset: 0,
                        size: wgpu::BufferSize::new(bytes),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.destination.as_entire_binding(),
                },
            ],
        });
        let groups = words.div_ceil(COPY_GROUP);
        let (x, y) = (groups.min(65_535), groups.div_ceil(65_535));
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind_group, &[]);
            pass.dispatch_workgroups(x, y, 1);
        }
        encoder.copy_buffer_to_buffer(&self.destination, 0, &self.staging, 0, bytes);
        queue.submit(std::iter::once(encoder.finish()));
        let slice = self.staging.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        device.poll(wgpu::Maintain::Wait);
        let data = slice.get_mapped_range().to_vec();
        self.staging.unmap();
        data
    }
}
