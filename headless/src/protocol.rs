//! The runner protocol as the framework sees it: the types of `kata-protocol` (crates/protocol),
//! which the harness reads without linking wgpu, and their conversions to and from wgpu's.

pub use kata_protocol::*;

/// A protocol type's wgpu counterpart.
pub trait ToWgpu {
    /// wgpu's type.
    type Wgpu;
    /// The wgpu value.
    fn to_wgpu(self) -> Self::Wgpu;
}

impl ToWgpu for TargetFormat {
    type Wgpu = wgpu::TextureFormat;

    fn to_wgpu(self) -> wgpu::TextureFormat {
        match self {
            TargetFormat::Rgba8Unorm => wgpu::TextureFormat::Rgba8Unorm,
            TargetFormat::Rgba8UnormSrgb => wgpu::TextureFormat::Rgba8UnormSrgb,
        }
    }
}

/// Builds a protocol type from wgpu's.
pub trait FromWgpu<T> {
    /// The protocol value describing `from`.
    fn from_info(from: &T) -> Self;
}

impl FromWgpu<wgpu::AdapterInfo> for AdapterReport {
    /// Describes a wgpu adapter.
    fn from_info(info: &wgpu::AdapterInfo) -> AdapterReport {
        AdapterReport {
            name: info.name.clone(),
            driver: info.driver.clone(),
            driver_info: info.driver_info.clone(),
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
        }
    }
}
