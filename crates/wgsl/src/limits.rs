//! What wgpu 24 rejects on a default device although naga's validator accepts it.
//!
//! naga checks the language; wgpu-core adds device limits and features when the shader module
//! and pipelines are created. These are the three a course shader can plausibly hit, each
//! mirroring the wgpu-core 24.0.5 check named in its comment, with `wgt::Limits::default()`.

use naga::valid::{GlobalUse, ModuleInfo};
use naga::{AddressSpace, Module, ShaderStage, StorageAccess};

use super::render::Finding;
use super::source::{find_attribute, find_fn, tokens};

/// `wgt::Limits::default().max_bind_groups`.
const MAX_BIND_GROUPS: u32 = 4;
/// `max_compute_workgroup_size_{x,y,z}` and `max_compute_invocations_per_workgroup`.
const MAX_WORKGROUP: [u32; 3] = [256, 256, 64];
const MAX_INVOCATIONS: u32 = 256;

pub(crate) fn check(src: &str, module: &Module, info: &ModuleInfo) -> Vec<Finding> {
    let toks = tokens(src);
    let mut out = Vec::new();

    // wgpu-core `Device::create_shader_module`: `CreateShaderModuleError::InvalidGroupIndex`.
    for (h, var) in module.global_variables.iter() {
        let Some(ref rb) = var.binding else { continue };
        if rb.group >= MAX_BIND_GROUPS {
            let name = var.name.as_deref().unwrap_or("a resource");
            let mut f = Finding::new(format!(
                "`{name}` uses `@group({})`, but a default wgpu device has only {MAX_BIND_GROUPS} bind groups (0 to {})",
                rb.group,
                MAX_BIND_GROUPS - 1
            ))
            .hint("use `@group(0)` (more bindings fit in one group: `@binding(0)`, `@binding(1)`, ...)");
            if let Some(r) = module.global_variables.get_span(h).to_range() {
                f = f.label(r, "group index too high");
            }
            out.push(f);
        }
    }

    for (i, ep) in module.entry_points.iter().enumerate() {
        let name_at = find_fn(&toks, &ep.name).map(|p| toks[p.name].range());
        // wgpu-core `validation::Interface::check_stage`: `StageError::InvalidWorkgroupSize`
        // (raised when the compute pipeline is created).
        if ep.stage == ShaderStage::Compute {
            let size = ep.workgroup_size;
            let total: u64 = size.iter().map(|&s| u64::from(s)).product();
            let too_big = size.iter().zip(MAX_WORKGROUP).any(|(&s, m)| s > m)
                || total > u64::from(MAX_INVOCATIONS);
            if too_big {
                let mut f = Finding::new(format!(
                    "`@workgroup_size({})` is {total} invocations per workgroup; a default wgpu device allows at most {MAX_INVOCATIONS} (and at most 256 x 256 x 64)",
                    size.map(|s| s.to_string()).join(", ")
                ))
                .hint("use `@workgroup_size(64)` as the course does, and dispatch more workgroups instead");
                if let Some(r) = name_at.clone() {
                    let attr = find_attribute(
                        &toks,
                        r.start.saturating_sub(200)..r.start,
                        "workgroup_size",
                        None,
                    );
                    f = f.label(attr.unwrap_or(r), "too many invocations");
                }
                out.push(f);
            }
        }
        // wgpu-core `Device::create_bind_group_layout`: a writable storage buffer visible to the
        // vertex stage needs `Features::VERTEX_WRITABLE_STORAGE`, and `check_binding_use`
        // requires the layout's access to match the shader's, so a vertex shader that uses a
        // `read_write` buffer cannot get a pipeline on a default device.
        if ep.stage == ShaderStage::Vertex {
            let fi = info.get_entry_point(i);
            for (h, var) in module.global_variables.iter() {
                let AddressSpace::Storage { access } = var.space else {
                    continue;
                };
                if !access.contains(StorageAccess::STORE) || fi[h] == GlobalUse::empty() {
                    continue;
                }
                let name = var.name.as_deref().unwrap_or("a storage buffer");
                let mut f = Finding::new(format!(
                    "the vertex shader `{}` uses `{name}`, a `read_write` storage buffer: vertex shaders may only read storage buffers on a default wgpu device",
                    ep.name
                ))
                .hint(format!("declare a read-only binding for drawing, as the course's Exercise 5 does: `@group(0) @binding(0) var<storage, read> render_particles: array<Particle>;`, and read that in `{}`", ep.name));
                if let Some(r) = module.global_variables.get_span(h).to_range() {
                    f = f.label(r, "declared `read_write`");
                }
                if let Some(r) = name_at.clone() {
                    f = f.label(r, "used by this vertex shader");
                }
                out.push(f);
            }
        }
    }
    out
}
