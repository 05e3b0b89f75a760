//! What the shader declares, from naga's IR: the vertex entry point's `@location` inputs and
//! every `@group/@binding` variable with the stages that use it. Lines come from naga's spans.

use naga::{AddressSpace, Binding, Module, ShaderStage, TypeInner};

use super::formats::Scalar;
use super::{BindKind, Stage};

/// One `@location` input of a vertex entry point.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    pub location: u32,
    pub name: String,
    /// `None` for types a vertex attribute cannot feed (the validator reports those).
    pub scalar: Option<Scalar>,
    pub components: u32,
    /// The WGSL type, e.g. `vec3<f32>`.
    pub ty: String,
    pub line: u32,
}

/// One resource variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Resource {
    pub group: u32,
    pub binding: u32,
    pub name: String,
    pub kind: Option<BindKind>,
    /// The stages whose entry points use it.
    pub stages: Vec<Stage>,
    pub line: u32,
}

fn line_at(src: &str, offset: usize) -> u32 {
    src[..offset.min(src.len())].matches('\n').count() as u32 + 1
}

fn scalar_of(s: naga::Scalar) -> Option<Scalar> {
    match s.kind {
        naga::ScalarKind::Float if s.width == 4 => Some(Scalar::Float),
        naga::ScalarKind::Uint => Some(Scalar::Uint),
        naga::ScalarKind::Sint => Some(Scalar::Sint),
        _ => None,
    }
}

fn describe(module: &Module, ty: naga::Handle<naga::Type>) -> (Option<Scalar>, u32, String) {
    match module.types[ty].inner {
        TypeInner::Scalar(s) => (
            scalar_of(s),
            1,
            scalar_of(s).map_or("?", Scalar::wgsl).into(),
        ),
        TypeInner::Vector { size, scalar } => {
            let n = size as u32;
            (
                scalar_of(scalar),
                n,
                format!("vec{n}<{}>", scalar_of(scalar).map_or("?", Scalar::wgsl)),
            )
        }
        _ => (None, 0, "?".into()),
    }
}

/// The line of `@location(L)` at or after `from` in `src` (the first one, else `fallback`).
fn location_line(src: &str, from: usize, location: u32, fallback: u32) -> u32 {
    let needle = format!("@location({location})");
    src.get(from..)
        .and_then(|rest| rest.find(&needle))
        .map_or(fallback, |i| line_at(src, from + i))
}

/// The `@location` inputs of the vertex entry point `entry`.
pub fn vertex_inputs(src: &str, module: &Module, entry: &str) -> Vec<Input> {
    let Some(ep) = module
        .entry_points
        .iter()
        .find(|e| e.name == entry && e.stage == ShaderStage::Vertex)
    else {
        return Vec::new();
    };
    let fn_at = src.find(&format!("fn {entry}")).unwrap_or(0);
    let mut out = Vec::new();
    for arg in &ep.function.arguments {
        match &arg.binding {
            Some(Binding::Location { location, .. }) => {
                let (scalar, components, ty) = describe(module, arg.ty);
                out.push(Input {
                    location: *location,
                    name: arg.name.clone().unwrap_or_default(),
                    scalar,
                    components,
                    ty,
                    line: location_line(src, fn_at, *location, line_at(src, fn_at)),
                });
            }
            Some(Binding::BuiltIn(_)) => {}
            None => {
                let TypeInner::Struct { ref members, .. } = module.types[arg.ty].inner else {
                    continue;
                };
                let start = module
                    .types
                    .get_span(arg.ty)
                    .to_range()
                    .map_or(0, |r| r.start);
                for m in members {
                    if let Some(Binding::Location { location, .. }) = m.binding {
                        let (scalar, components, ty) = describe(module, m.ty);
                        out.push(Input {
                            location,
                            name: m.name.clone().unwrap_or_default(),
                            scalar,
                            components,
                            ty,
                            line: location_line(src, start, location, line_at(src, start)),
                        });
                    }
                }
            }
        }
    }
    out
}

/// Every `@group/@binding` variable, with the stages of the entry points that use it.
pub fn resources(src: &str, module: &Module, info: &naga::valid::ModuleInfo) -> Vec<Resource> {
    let mut out = Vec::new();
    for (handle, var) in module.global_variables.iter() {
        let Some(rb) = &var.binding else { continue };
        let kind = match var.space {
            AddressSpace::Uniform => Some(BindKind::Uniform),
            AddressSpace::Storage { access } => Some(BindKind::Storage {
                read_only: !access.contains(naga::StorageAccess::STORE),
            }),
            AddressSpace::Handle => match module.types[var.ty].inner {
                TypeInner::Sampler { .. } => Some(BindKind::Sampler),
                TypeInner::Image {
                    class: naga::ImageClass::Storage { .. },
                    ..
                } => Some(BindKind::StorageTexture),
                TypeInner::Image { .. } => Some(BindKind::Texture),
                _ => None,
            },
            _ => None,
        };
        let mut stages = Vec::new();
        for (i, ep) in module.entry_points.iter().enumerate() {
            if !info.get_entry_point(i)[handle].is_empty() {
                let s = Stage::from_naga(ep.stage);
                if !stages.contains(&s) {
                    stages.push(s);
                }
            }
        }
        let start = module
            .global_variables
            .get_span(handle)
            .to_range()
            .map_or(0, |r| r.start);
        out.push(Resource {
            group: rb.group,
            binding: rb.binding,
            name: var.name.clone().unwrap_or_default(),
            kind,
            stages,
            line: line_at(src, start),
        });
    }
    out
}
