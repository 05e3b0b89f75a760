//! Interface checks by reflection, before any GPU work: what the shader declares (naga's IR)
//! against what the Rust binds (syn), so that a layout mistake is named on both sides with
//! file and line instead of surfacing as a wgpu error at draw time, or as nothing at all:
//! wgpu 24 accepts a `Uint32x3` attribute for a `vec3<f32>` input (measured, `gpu_errors`
//! cases) and an attribute offset in the middle of a field, and draws garbage.
//!
//! Checked: each vertex `@location` input has an attribute of a matching format, attributes
//! start on a field of the vertex struct and do not overlap, a literal `array_stride` is the
//! size of that struct (when every field's type is understood and it is `#[repr(C)]`); each `@group/@binding` the shader
//! uses has a layout entry of the same type whose visibility includes the stages that use it.
//! Whatever the Rust does not spell out as literals is skipped (`rust_side.rs`).

mod check;
pub mod formats;
mod rust_side;
mod shader_side;

use crate::diagnostic::{Diagnostic, Severity};

pub use check::grade_check;
pub use rust_side::RustSide;

/// The vertex struct a layout describes: the `T` of `array_stride: size_of::<T>()`; for a
/// literal stride, the one struct that a `const`/`static` array holds (`const VERTICES:
/// &[Vertex]`), or else the one struct whose fields start exactly at the attributes' offsets.
/// `None` when that is not one struct for sure.
fn vertex_struct<'a>(layout: &'a rust_side::VertexLayout, rust: &'a RustSide) -> Option<&'a str> {
    if let Some(s) = &layout.stride_struct {
        return rust.structs.contains_key(s).then_some(s.as_str());
    }
    let mut held: Vec<&str> = rust
        .array_elements
        .iter()
        .map(String::as_str)
        .filter(|e| rust.structs.contains_key(*e))
        .collect();
    held.sort_unstable();
    held.dedup();
    if let [one] = held[..] {
        return Some(one);
    }
    let attrs = layout.attributes.as_ref()?;
    let mut offsets: Vec<u64> = attrs.iter().map(|a| a.offset).collect::<Option<_>>()?;
    offsets.sort_unstable();
    let mut fitting = rust.structs.iter().filter(|(_, fields)| {
        let mut starts: Vec<u64> = fields.iter().map(|(_, o, _)| *o).collect();
        starts.sort_unstable();
        starts == offsets
    });
    match (fitting.next(), fitting.next()) {
        (Some((name, _)), None) => Some(name.as_str()),
        _ => None,
    }
}

/// What the Rust's one vertex layout says about its stride, for explaining wgpu's errors at
/// draw time (the engine's `gpu_errors`), which name vertex counts but no sizes.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct VertexFacts {
    /// `array_stride: size_of::<T>()`: the stride is one whole `T`.
    pub stride_is_size_of: bool,
    /// A literal `array_stride`, with where it is written.
    pub literal_stride: Option<(u64, String, u32)>,
    /// The vertex struct and its size, when known for sure.
    pub vertex: Option<(String, u64)>,
    /// Each attribute's location, offset and size in bytes, where literal.
    pub attributes: Vec<(u32, u64, u64)>,
}

impl VertexFacts {
    /// The facts of the Rust's vertex layout; nothing when it has none or several (which
    /// layout a draw used is not a literal).
    pub fn read(rust: &RustSide) -> VertexFacts {
        let [layout] = &rust.vertex_layouts[..] else {
            return VertexFacts::default();
        };
        VertexFacts {
            stride_is_size_of: layout.stride_struct.is_some(),
            literal_stride: layout
                .stride
                .map(|s| (s, layout.file.clone(), layout.stride_line)),
            vertex: vertex_struct(layout, rust)
                .and_then(|v| Some((v.to_string(), rust.sizes.get(v)?.size))),
            attributes: layout
                .attributes
                .iter()
                .flatten()
                .filter_map(|a| Some((a.location, a.offset?, formats::format(&a.format)?.2)))
                .collect(),
        }
    }
}

/// A shader stage, as both sides name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
    Compute,
}

impl Stage {
    /// From naga's stage.
    pub fn from_naga(s: naga::ShaderStage) -> Stage {
        match s {
            naga::ShaderStage::Vertex => Stage::Vertex,
            naga::ShaderStage::Fragment => Stage::Fragment,
            naga::ShaderStage::Compute => Stage::Compute,
        }
    }

    fn flag(self) -> &'static str {
        match self {
            Stage::Vertex => "VERTEX",
            Stage::Fragment => "FRAGMENT",
            Stage::Compute => "COMPUTE",
        }
    }

    fn word(self) -> &'static str {
        match self {
            Stage::Vertex => "vertex",
            Stage::Fragment => "fragment",
            Stage::Compute => "compute",
        }
    }
}

/// What a binding is, as both sides can say it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BindKind {
    Uniform,
    Storage { read_only: bool },
    Texture,
    StorageTexture,
    Sampler,
}

impl BindKind {
    fn wgsl(self) -> &'static str {
        match self {
            BindKind::Uniform => "var<uniform>",
            BindKind::Storage { read_only: true } => "var<storage, read>",
            BindKind::Storage { read_only: false } => "var<storage, read_write>",
            BindKind::Texture => "a texture",
            BindKind::StorageTexture => "a storage texture",
            BindKind::Sampler => "a sampler",
        }
    }

    fn rust(self) -> &'static str {
        match self {
            BindKind::Uniform => "BindingType::Buffer { ty: BufferBindingType::Uniform, .. }",
            BindKind::Storage { read_only: true } => {
                "BindingType::Buffer { ty: BufferBindingType::Storage { read_only: true }, .. }"
            }
            BindKind::Storage { read_only: false } => {
                "BindingType::Buffer { ty: BufferBindingType::Storage { read_only: false }, .. }"
            }
            BindKind::Texture => "BindingType::Texture { .. }",
            BindKind::StorageTexture => "BindingType::StorageTexture { .. }",
            BindKind::Sampler => "BindingType::Sampler(..)",
        }
    }
}

/// One shader file to check: where it is, its text and what naga made of it.
pub struct ShaderFile<'a> {
    pub display: &'a str,
    pub source: &'a str,
    pub module: &'a naga::Module,
    pub info: &'a naga::valid::ModuleInfo,
    /// The vertex entry point the exercise names in this file, if any.
    pub vertex_entry: Option<&'a str>,
}

/// A mismatch: the same sentence at both places, each naming the other.
struct Mismatch {
    message: String,
    shader_line: Option<u32>,
    rust: Option<(String, u32)>,
    hint: String,
    severity: Severity,
}

/// Checks one shader against the Rust side; every mismatch gives a diagnostic at the shader's
/// line and one at the Rust line.
pub fn check(shader: &ShaderFile, rust: &RustSide, vertex_files: usize) -> Vec<Diagnostic> {
    let mut found = Vec::new();
    // The one vertex layout of the Rust goes with the one shader that has a vertex stage;
    // with several of either, which goes with which is not a literal: skip.
    if let (Some(entry), [layout], 1) =
        (shader.vertex_entry, &rust.vertex_layouts[..], vertex_files)
    {
        let inputs = shader_side::vertex_inputs(shader.source, shader.module, entry);
        vertex(shader, &inputs, layout, rust, &mut found);
    }
    let resources = shader_side::resources(shader.source, shader.module, shader.info);
    // A layout entry visible only to stages this file has no entry point for belongs to another
    // pipeline (Exercise 5's compute layout, beside a render shader): not this file's to match.
    let file_stages: Vec<Stage> = shader
        .module
        .entry_points
        .iter()
        .map(|ep| Stage::from_naga(ep.stage))
        .collect();
    let ours = |e: &&rust_side::LayoutEntry| {
        e.visibility
            .as_ref()
            .is_none_or(|v| v.iter().any(|s| file_stages.contains(s)))
    };
    let own = RustSide {
        entries: rust.entries.iter().filter(ours).cloned().collect(),
        ..Default::default()
    };
    bindings(&resources, &own, &mut found);
    found
        .into_iter()
        .flat_map(|m| {
            let rust_at = m.rust.as_ref().map(|(f, l)| format!("{f}:{l}"));
            let shader_at = m.shader_line.map(|l| format!("{}:{l}", shader.display));
            let mut out = Vec::new();
            if let Some(line) = m.shader_line {
                let mut d = Diagnostic::error(match &rust_at {
                    Some(r) => format!("{} (the Rust side is at {r})", m.message),
                    None => m.message.clone(),
                })
                .at(shader.display, Some(line), None)
                .with_hint(m.hint.clone());
                d.severity = m.severity;
                out.push(d);
            }
            if let Some((file, line)) = &m.rust {
                let mut d = Diagnostic::error(match &shader_at {
                    Some(s) => format!("{} (the shader side is at {s})", m.message),
                    None => m.message.clone(),
                })
                .at(file.clone(), Some(*line), None);
                // The fix is said once, under the first of the two places.
                if m.shader_line.is_none() {
                    d = d.with_hint(m.hint.clone());
                }
                d.severity = m.severity;
                out.push(d);
            }
            out
        })
        .collect()
}

fn vertex(
    shader: &ShaderFile,
    inputs: &[shader_side::Input],
    layout: &rust_side::VertexLayout,
    rust: &RustSide,
    found: &mut Vec<Mismatch>,
) {
    let Some(attrs) = &layout.attributes else {
        return;
    };
    for input in inputs {
        let Some(attr) = attrs.iter().find(|a| a.location == input.location) else {
            let fmt = input
                .scalar
                .map(|s| formats::suggest(s, input.components))
                .unwrap_or_else(|| "...".into());
            found.push(Mismatch {
                message: format!(
                    "the vertex shader reads `@location({}) {}: {}`, but the VertexBufferLayout has no attribute with shader_location: {}",
                    input.location, input.name, input.ty, input.location
                ),
                shader_line: Some(input.line),
                rust: Some((layout.file.clone(), layout.line)),
                hint: format!(
                    "add wgpu::VertexAttribute {{ format: wgpu::VertexFormat::{fmt}, offset: <the byte offset of that field>, shader_location: {} }} to the layout's attributes",
                    input.location
                ),
                severity: Severity::Error,
            });
            continue;
        };
        let (Some((scalar, n, _)), Some(want)) = (formats::format(&attr.format), input.scalar)
        else {
            continue;
        };
        if scalar != want || n != input.components {
            found.push(Mismatch {
                message: format!(
                    "`@location({})` is `{}` in the shader, but its vertex attribute is {} ({n} x {})",
                    input.location,
                    input.ty,
                    attr.format,
                    scalar.wgsl()
                ),
                shader_line: Some(input.line),
                rust: Some((layout.file.clone(), attr.line)),
                hint: format!(
                    "make them agree: format: wgpu::VertexFormat::{} for `{}` (or change the WGSL type to what the buffer holds)",
                    formats::suggest(want, input.components),
                    input.ty
                ),
                severity: Severity::Error,
            });
        }
    }
    for attr in attrs {
        if !inputs.is_empty() && !inputs.iter().any(|i| i.location == attr.location) {
            found.push(Mismatch {
                message: format!(
                    "the vertex attribute with shader_location: {} feeds nothing: {}'s `{}` has no `@location({})` input",
                    attr.location,
                    shader.display,
                    shader.vertex_entry.unwrap_or("vertex entry point"),
                    attr.location
                ),
                shader_line: None,
                rust: Some((layout.file.clone(), attr.line)),
                hint: "check the shader_location numbers against the @location numbers of the vertex input struct".into(),
                severity: Severity::Warning,
            });
        }
    }
    // A literal stride against the size of the vertex struct, when that size is sure: a
    // stride of 24 for a 20-byte vertex leaves the buffer with fewer vertices than the draw
    // asks for, which wgpu reports as a draw count and nothing before the run would say.
    if let (Some(stride), Some(name)) = (layout.stride, vertex_struct(layout, rust)) {
        if let Some(size) = rust.sizes.get(name).map(|s| s.size) {
            if stride != size {
                found.push(Mismatch {
                    message: format!(
                        "array_stride: {stride}, but a `{name}` is {size} bytes"
                    ),
                    shader_line: None,
                    rust: Some((layout.file.clone(), layout.stride_line)),
                    hint: format!(
                        "write array_stride: std::mem::size_of::<{name}>() as u64, which stays right when the struct changes"
                    ),
                    severity: Severity::Error,
                });
            }
        }
    }
    // Offsets against the vertex struct, and against each other.
    let fields = vertex_struct(layout, rust).and_then(|s| rust.structs.get_key_value(s));
    for attr in attrs {
        let (Some(offset), Some((name, fields))) = (attr.offset, fields) else {
            continue;
        };
        if !fields.iter().any(|(_, o, _)| *o == offset) {
            let starts = fields
                .iter()
                .map(|(f, o, _)| format!("{o} ({f})"))
                .collect::<Vec<_>>()
                .join(", ");
            let input_line = inputs
                .iter()
                .find(|i| i.location == attr.location)
                .map(|i| i.line);
            found.push(Mismatch {
                message: format!(
                    "the attribute for `@location({})` starts at byte {offset}, which is not the start of a field of `{name}` (its fields start at {starts})",
                    attr.location
                ),
                shader_line: input_line,
                rust: Some((layout.file.clone(), attr.line)),
                hint: format!(
                    "set offset to the field's byte offset in `{name}`: the sum of the sizes of the fields before it (a [f32; 3] is 12 bytes)"
                ),
                severity: Severity::Error,
            });
        }
    }
    let mut spans: Vec<(u64, u64, &rust_side::Attribute)> = attrs
        .iter()
        .filter_map(|a| Some((a.offset?, formats::format(&a.format)?.2, a)))
        .collect();
    spans.sort_by_key(|s| s.0);
    for w in spans.windows(2) {
        let ((o1, s1, a1), (o2, _, a2)) = (w[0], w[1]);
        if o1 + s1 > o2 {
            found.push(Mismatch {
                message: format!(
                    "the attributes for `@location({})` (bytes {o1}..{}) and `@location({})` (from byte {o2}) overlap",
                    a1.location,
                    o1 + s1,
                    a2.location
                ),
                shader_line: None,
                rust: Some((layout.file.clone(), a2.line)),
                hint: format!(
                    "the second attribute starts where the first ends: offset: {} (the first's offset plus its size)",
                    o1 + s1
                ),
                severity: Severity::Error,
            });
        }
    }
}

fn bindings(resources: &[shader_side::Resource], rust: &RustSide, found: &mut Vec<Mismatch>) {
    for r in resources.iter().filter(|r| !r.stages.is_empty()) {
        let at = |e: &rust_side::LayoutEntry| Some((e.file.clone(), e.line));
        let same: Vec<&rust_side::LayoutEntry> = rust
            .entries
            .iter()
            .filter(|e| e.group == Some(r.group) && e.binding == Some(r.binding))
            .collect();
        let group_known: Vec<&rust_side::LayoutEntry> = rust
            .entries
            .iter()
            .filter(|e| e.group == Some(r.group))
            .collect();
        let decl = format!("`@group({}) @binding({}) {}`", r.group, r.binding, r.name);
        if same.is_empty() {
            if let Some(first) = group_known.first() {
                if group_known.iter().all(|e| e.binding.is_some()) {
                    found.push(Mismatch {
                        message: format!(
                            "the shader uses {decl}, but the bind group layout for group {} has no entry with binding: {}",
                            r.group, r.binding
                        ),
                        shader_line: Some(r.line),
                        rust: at(first),
                        hint: format!(
                            "add a BindGroupLayoutEntry {{ binding: {}, visibility: ..., ty: {}, count: None }}",
                            r.binding,
                            r.kind.map_or("...", BindKind::rust)
                        ),
                        severity: Severity::Error,
                    });
                }
            }
            continue;
        }
        let Some(kind) = r.kind else { continue };
        let typed: Vec<&&rust_side::LayoutEntry> = same
            .iter()
            .filter(|e| e.kind.is_none_or(|k| k == kind))
            .collect();
        if typed.is_empty() {
            let e = same[0];
            found.push(Mismatch {
                message: format!(
                    "{decl} is {} in the shader, but its layout entry says {}",
                    kind.wgsl(),
                    e.kind.map_or("another type", BindKind::rust)
                ),
                shader_line: Some(r.line),
                rust: at(e),
                // Either side may be the mistake: offer both, the layout's first (the course's
                // Rust is usually right where a student edited the WGSL).
                hint: match e.kind {
                    Some(layout) => format!(
                        "make the two agree: declare it {} in the shader, as the layout entry \
                         says, or make the entry's ty {}{}",
                        layout.wgsl(),
                        kind.rust(),
                        match kind {
                            BindKind::Storage { .. } => {
                                " (and give the buffer BufferUsages::STORAGE)"
                            }
                            _ => "",
                        }
                    ),
                    None => format!("make the entry's ty {}", kind.rust()),
                },
                severity: Severity::Error,
            });
            continue;
        }
        let visible = typed.iter().any(|e| {
            e.visibility
                .as_ref()
                .is_none_or(|v| r.stages.iter().all(|s| v.contains(s)))
        });
        if !visible {
            let e = typed[0];
            let stages: Vec<&str> = r.stages.iter().map(|s| s.word()).collect();
            let flags: Vec<String> = r
                .stages
                .iter()
                .map(|s| format!("wgpu::ShaderStages::{}", s.flag()))
                .collect();
            found.push(Mismatch {
                message: format!(
                    "{decl} is used by the {} shader, but its layout entry's visibility does not include it",
                    stages.join(" and ")
                ),
                shader_line: Some(r.line),
                rust: at(e),
                hint: format!("set visibility: {}", flags.join(" | ")),
                severity: Severity::Error,
            });
        }
    }
}

#[cfg(test)]
mod tests;
