//! The headless GPU context: instance, adapter choice (lavapipe by default), device and queue.

use std::fmt;
use std::path::PathBuf;

pub use crate::protocol::AdapterChoice;

/// Whether the adapter `info` describes is the one `choice` names.
fn accepts(choice: &AdapterChoice, info: &wgpu::AdapterInfo) -> bool {
    match choice {
        AdapterChoice::Lavapipe => info.name.to_lowercase().contains("llvmpipe"),
        AdapterChoice::Named(part) => info.name.to_lowercase().contains(&part.to_lowercase()),
    }
}

/// Why no GPU context could be made. These are the harness's (or the machine's) problems, never
/// the student's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GpuError {
    /// Vulkan found no adapter at all: no driver installed.
    NoVulkan,
    /// Adapters exist, but none matches the choice.
    NotFound {
        /// What was asked for.
        wanted: String,
        /// The names of the adapters that do exist.
        available: Vec<String>,
    },
    /// The adapter refused to open a device.
    Device(String),
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::NoVulkan => write!(
                f,
                "no Vulkan adapter found. The grader renders on Mesa's lavapipe: install it with \
                 `sudo apt-get install -y mesa-vulkan-drivers` (Debian/Ubuntu) and run again"
            ),
            GpuError::NotFound { wanted, available } => write!(
                f,
                "no Vulkan adapter matches {wanted}; found: {}. Install lavapipe with \
                 `sudo apt-get install -y mesa-vulkan-drivers`, or choose one of these with \
                 --adapter NAME (or KATA_ADAPTER=NAME)",
                available.join(", ")
            ),
            GpuError::Device(why) => write!(f, "the adapter would not open a device: {why}"),
        }
    }
}

impl std::error::Error for GpuError {}

/// Finds the adapter the choice names, Vulkan only (the grader's verdicts are validated there).
pub fn select_adapter(
    instance: &wgpu::Instance,
    choice: &AdapterChoice,
) -> Result<wgpu::Adapter, GpuError> {
    let adapters = instance.enumerate_adapters(wgpu::Backends::VULKAN);
    if adapters.is_empty() {
        return Err(GpuError::NoVulkan);
    }
    let available: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
    adapters
        .into_iter()
        .find(|a| accepts(choice, &a.get_info()))
        .ok_or(GpuError::NotFound {
            wanted: choice.to_string(),
            available,
        })
}

/// A Vulkan instance restricted to the backend the grader supports.
pub fn vulkan_instance() -> wgpu::Instance {
    wgpu::Instance::new(&wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN,
        ..Default::default()
    })
}

/// The GPU a student's code renders with: what the course keeps in `GpuState`, minus the surface.
pub struct Gpu {
    /// The adapter chosen for grading (lavapipe unless asked otherwise).
    pub adapter: wgpu::Adapter,
    /// The logical device: create shaders, pipelines and buffers with it.
    pub device: wgpu::Device,
    /// The queue: submit command buffers and write buffers with it.
    pub queue: wgpu::Queue,
    shader_dir: PathBuf,
}

impl Gpu {
    /// Opens the chosen adapter with the default device descriptor, as the course does.
    /// `shader_dir` is where [`Gpu::wgsl`] reads shaders from.
    pub fn new(choice: &AdapterChoice, shader_dir: PathBuf) -> Result<Gpu, GpuError> {
        let instance = vulkan_instance();
        let adapter = select_adapter(&instance, choice)?;
        let (device, queue) =
            pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default(), None))
                .map_err(|e| GpuError::Device(e.to_string()))?;
        Ok(Gpu {
            adapter,
            device,
            queue,
            shader_dir,
        })
    }

    /// The WGSL source of one of the exercise's shader files, read at run time so that a
    /// WGSL-only edit needs no Rust rebuild. Use it where the course writes
    /// `include_str!("shader.wgsl")`.
    ///
    /// Panics if there is no such file, naming it and the shader files there are. The grader
    /// copies the exercise's declared shaders only, so a misspelt name ends here; the panic is
    /// reported at the caller's line (`#[track_caller]`), the student's `src/main.rs`, not
    /// here in the framework.
    #[track_caller]
    pub fn wgsl(&self, file: &str) -> String {
        let path = self.shader_dir.join(file);
        match std::fs::read_to_string(&path) {
            Ok(source) => local_arrays_as_var(&source),
            Err(e) => {
                let mut there: Vec<String> = std::fs::read_dir(&self.shader_dir)
                    .map(|d| {
                        d.flatten()
                            .map(|e| e.file_name().to_string_lossy().into_owned())
                            .filter(|n| n.ends_with(".wgsl"))
                            .collect()
                    })
                    .unwrap_or_default();
                there.sort();
                let choices = if there.is_empty() {
                    "there is no shader file beside src/".to_string()
                } else {
                    format!("the exercise's shader files are {}", there.join(", "))
                };
                panic!("gpu.wgsl({file:?}): cannot read {file} ({e}); {choices}")
            }
        }
    }
}

/// Declares function-local `let` arrays as `var` instead, the one change made to a student's
/// WGSL before it reaches wgpu (their file is never written; the harness validates the file
/// as written).
///
/// Why: on Mesa 22.3.6's lavapipe, the grader's GPU, a `let` array indexed with a loop variable
/// (the course's own blur, section 16: `let weights = array<f32, 5>(...)` read as
/// `weights[i]`) loses the device while the pipeline compiles, so correct course code could not
/// be graded. Declared `var`, the same code compiles and runs (measured: headless/tests/
/// post_chain.rs). The change cannot alter meaning: a `let` is never assigned, so a `var`
/// that is never assigned holds the same values, and every line keeps its number.
pub fn local_arrays_as_var(source: &str) -> String {
    let mut out = String::with_capacity(source.len());
    for line in source.split_inclusive('\n') {
        let indent = line.len() - line.trim_start().len();
        let rest = &line[indent..];
        let is_let_array = rest.starts_with("let ")
            && rest.split_once('=').is_some_and(|(_, value)| {
                let value = value.trim_start();
                value.starts_with("array<") || value.starts_with("array(")
            });
        if is_let_array && indent > 0 {
            out.push_str(&line[..indent]);
            out.push_str("var ");
            out.push_str(&rest[4..]);
        } else {
            out.push_str(line);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::local_arrays_as_var;

    #[test]
    fn only_local_let_arrays_become_var_and_lines_keep_their_numbers() {
        let source = "fn f() -> f32 {\n    let weights = array<f32, 2>(0.5, 0.5);\n    \
                      let n = arrayLength(&b);\n    let x = 1.0;\n    return weights[0];\n}\n";
        let out = local_arrays_as_var(source);
        assert_eq!(
            out,
            "fn f() -> f32 {\n    var weights = array<f32, 2>(0.5, 0.5);\n    \
             let n = arrayLength(&b);\n    let x = 1.0;\n    return weights[0];\n}\n"
        );
        assert_eq!(out.lines().count(), source.lines().count());
    }
}
