//! Entry-point errors: what flows in and out of a stage (`@location`, `@builtin`), the vertex
//! position, workgroup sizes, and operations a stage may not use.
//!
//! These carry no span (or only the whole struct's), so we find the argument, return type or
//! struct field in the source.

use std::ops::Range;

use naga::valid::{EntryPointError, VaryingError};
use naga::{Binding, BuiltIn, EntryPoint, Handle, ShaderStage, TypeInner};

use super::function_errors;
use super::names::BUILTINS;
use super::render::Finding;
use super::source::{find_attribute, find_fn, find_struct, fn_param, fn_return, struct_member};
use super::types::handle_name;
use super::validate_cx::{stage_word, Cx, Owner};

/// Translates an `EntryPointError` of `ep`.
pub(crate) fn entry_point(
    cx: &Cx,
    ep: &EntryPoint,
    owner: Owner,
    err: &EntryPointError,
) -> Option<Finding> {
    let ex = Ex { cx, ep, owner };
    match *err {
        EntryPointError::MissingVertexOutputPosition => Some(ex.missing_position()),
        EntryPointError::Argument(index, ref v) => ex.varying(Side::Arg(index as usize), v),
        EntryPointError::Result(ref v) => ex.varying(Side::Result, v),
        EntryPointError::OutOfRangeWorkgroupSize => Some(
            Finding::new(format!(
                "the workgroup size of `{}` is out of range: each dimension must be at least 1",
                ep.name
            ))
            .label(ex.workgroup_attr(), "workgroup size")
            .hint("write `@workgroup_size(64)`, as the course does"),
        ),
        EntryPointError::ForbiddenStageOperations => Some(ex.forbidden_operations()),
        EntryPointError::InvalidIntegerInterpolation { location } => Some(
            Finding::new(format!(
                "`@location({location})` of {} carries an integer, which must not be interpolated",
                owner.describe()
            ))
            .hint(format!(
                "add `@interpolate(flat)`: `@location({location}) @interpolate(flat) ...`"
            )),
        ),
        EntryPointError::Function(ref fe) => function_errors::function(cx, owner, fe),
        _ => None,
    }
}

#[derive(Clone, Copy)]
enum Side {
    Arg(usize),
    Result,
}

struct Ex<'a> {
    cx: &'a Cx<'a>,
    ep: &'a EntryPoint,
    owner: Owner<'a>,
}

impl Ex<'_> {
    fn fn_name(&self) -> Range<usize> {
        self.cx.fn_name_range(&self.ep.name).unwrap_or(0..0)
    }

    /// The type and binding on one side of the interface.
    fn side(&self, side: Side) -> Option<(Handle<naga::Type>, Option<&Binding>, Option<&str>)> {
        let f = &self.ep.function;
        match side {
            Side::Arg(i) => f
                .arguments
                .get(i)
                .map(|a| (a.ty, a.binding.as_ref(), a.name.as_deref())),
            Side::Result => f.result.as_ref().map(|r| (r.ty, r.binding.as_ref(), None)),
        }
    }

    /// Where that side is written: the parameter's name or the `-> ...` return type.
    fn side_range(&self, side: Side) -> Range<usize> {
        let toks = &self.cx.toks;
        let parts = find_fn(toks, &self.ep.name);
        let found = match (side, parts) {
            (Side::Arg(_), Some(p)) => self.side(side).and_then(|(_, _, n)| fn_param(toks, p, n?)),
            (Side::Result, Some(p)) => fn_return(toks, p),
            _ => None,
        };
        found.unwrap_or_else(|| self.fn_name())
    }

    /// Where member `index` of struct `ty` is declared.
    fn member_range(&self, ty: Handle<naga::Type>, index: usize) -> Option<(Range<usize>, String)> {
        let t = self.cx.module.types.get_handle(ty).ok()?;
        let TypeInner::Struct { ref members, .. } = t.inner else {
            return None;
        };
        let name = members.get(index)?.name.clone()?;
        let span = self.cx.module.types.get_span(ty).to_range()?;
        Some((struct_member(self.cx.src, span, &name)?, name))
    }

    fn struct_members(&self, ty: Handle<naga::Type>) -> &[naga::StructMember] {
        match self.cx.module.types.get_handle(ty).map(|t| &t.inner) {
            Ok(TypeInner::Struct { members, .. }) => members,
            _ => &[],
        }
    }

    fn missing_position(&self) -> Finding {
        let who = self.owner.describe();
        let f = Finding::new(format!(
            "{who} does not output `@builtin(position)`: the rasterizer needs each vertex's clip-space position"
        ));
        match self.ep.function.result.as_ref() {
            Some(r) if !self.struct_members(r.ty).is_empty() => {
                let s = handle_name(self.cx.module, r.ty);
                let at = find_struct(&self.cx.toks, &s).unwrap_or_else(|| self.fn_name());
                f.label(at, "no `@builtin(position)` field")
                    .hint(format!("add `@builtin(position) clip_position: vec4<f32>,` to struct `{s}` and set `out.clip_position` in `{}`", self.ep.name))
            }
            Some(_) => f
                .label(self.side_range(Side::Result), "not a position")
                .hint("return a struct with a `@builtin(position) clip_position: vec4<f32>` field next to your `@location` outputs"),
            None => f
                .label(self.fn_name(), "returns nothing")
                .hint(format!("give `{}` a return type: `-> @builtin(position) vec4<f32>` (or a struct with such a field)", self.ep.name)),
        }
    }

    fn varying(&self, side: Side, err: &VaryingError) -> Option<Finding> {
        let (ty, _, arg_name) = self.side(side)?;
        let who = self.owner.describe();
        let what = match side {
            Side::Arg(_) => format!("the parameter `{}` of {who}", arg_name.unwrap_or("?")),
            Side::Result => format!("the return value of {who}"),
        };
        let stage = self.ep.stage;
        Some(match *err {
            VaryingError::MissingBinding => {
                let example = match (side, stage) {
                    (Side::Arg(_), ShaderStage::Vertex) => format!("`@location(0) {}: ...` reads vertex attribute 0 (`shader_location: 0` in the Rust vertex layout)", arg_name.unwrap_or("p")),
                    (Side::Arg(_), ShaderStage::Compute) => format!("`@builtin(global_invocation_id) {}: vec3<u32>`", arg_name.unwrap_or("id")),
                    (Side::Arg(_), _) => format!("`@location(0) {}: ...` receives the vertex shader's `@location(0)` output", arg_name.unwrap_or("v")),
                    (Side::Result, ShaderStage::Vertex) => "`-> @builtin(position) vec4<f32>`, or a struct whose fields have `@builtin`/`@location`".into(),
                    (Side::Result, _) => "`-> @location(0) vec4<f32>` writes colour target 0".into(),
                };
                Finding::new(format!("{what} has no `@location(n)` or `@builtin(...)`: every input and output of an entry point must say where it goes"))
                    .label(self.side_range(side), "needs `@location` or `@builtin`")
                    .hint(format!("for example {example}"))
            }
            VaryingError::MemberMissingBinding(m) => {
                let (at, field) = self
                    .member_range(ty, m as usize)
                    .unwrap_or_else(|| (self.side_range(side), "a field".into()));
                let s = handle_name(self.cx.module, ty);
                let used: Vec<u32> = self
                    .struct_members(ty)
                    .iter()
                    .filter_map(|mem| match mem.binding {
                        Some(Binding::Location { location, .. }) => Some(location),
                        _ => None,
                    })
                    .collect();
                let free = (0..).find(|l| !used.contains(l)).unwrap_or(0);
                Finding::new(format!("field `{field}` of struct `{s}` has no `@location(n)` or `@builtin(...)`: {what} is this struct, so every field needs one"))
                    .label(at, "needs `@location` or `@builtin`")
                    .hint(format!("write `@location({free}) {field}: ...,`: a location no other field of `{s}` uses"))
            }
            VaryingError::InvalidBuiltInType(builtin) => {
                let name = builtin_name(builtin);
                let want = BUILTINS
                    .iter()
                    .find(|b| b.0 == name)
                    .map_or("another type", |b| b.1);
                let (at, got) = self.builtin_site(side, ty, builtin);
                let mut f = Finding::new(format!(
                    "`@builtin({name})` must be a `{want}`, but here it is a `{got}`"
                ))
                .label(at, format!("a `{got}`"));
                if name == "position" {
                    f = f.hint("clip-space positions have four components: declare it `vec4<f32>` and build the value with `vec4f(xyz, 1.0)`");
                } else {
                    f = f.hint(format!(
                        "declare it as `{want}` and convert where you use it (e.g. `f32(...)`)"
                    ));
                }
                f
            }
            VaryingError::InvalidBuiltInStage(builtin) => {
                let name = builtin_name(builtin);
                let available = match stage {
                    ShaderStage::Vertex => "vertex_index and instance_index (inputs), position (output)",
                    ShaderStage::Fragment => "position, front_facing, sample_index and sample_mask (inputs), frag_depth and sample_mask (outputs)",
                    ShaderStage::Compute => "global_invocation_id, local_invocation_id, local_invocation_index, workgroup_id and num_workgroups",
                };
                let (at, _) = self.builtin_site(side, ty, builtin);
                Finding::new(format!(
                    "`@builtin({name})` is not available {} in a {} shader",
                    if matches!(side, Side::Result) {
                        "as an output"
                    } else {
                        "as an input"
                    },
                    stage_word(stage)
                ))
                .label(at, "not available here")
                .hint(format!("{} shaders have {available}", stage_word(stage)))
            }
            VaryingError::BindingCollision { location } => {
                let at = self.struct_members(ty).iter().enumerate()
                    .filter(|(_, m)| matches!(m.binding, Some(Binding::Location { location: l, .. }) if l == location))
                    .nth(1)
                    .and_then(|(i, _)| self.member_range(ty, i).map(|r| r.0))
                    .unwrap_or_else(|| self.side_range(side));
                Finding::new(format!("two fields of {what} use `@location({location})`"))
                    .label(at, "second use")
                    .hint("give each `@location` field its own number (0, 1, 2, ...)")
            }
            VaryingError::NotIOShareableType(bad) => {
                let tn = handle_name(self.cx.module, bad);
                let field = self.struct_members(ty).iter().position(|m| m.ty == bad);
                let at = field
                    .and_then(|i| self.member_range(ty, i))
                    .map_or_else(|| self.side_range(side), |r| r.0);
                Finding::new(format!("a `{tn}` cannot be passed between stages: `@location` values must be numbers or vectors of f32, i32 or u32"))
                    .label(at, format!("a `{tn}`"))
                    .hint("pass a `u32` (0 or 1) or an `f32` instead, and compare it in the next stage")
            }
            _ => return None,
        })
    }

    /// Where a built-in is declared on one side (the struct field, or the parameter/return) and
    /// the type it has there.
    fn builtin_site(
        &self,
        side: Side,
        ty: Handle<naga::Type>,
        builtin: BuiltIn,
    ) -> (Range<usize>, String) {
        let members = self.struct_members(ty);
        if let Some(i) = members
            .iter()
            .position(|m| m.binding == Some(Binding::BuiltIn(builtin)))
        {
            let got = handle_name(self.cx.module, members[i].ty);
            if let Some((r, _)) = self.member_range(ty, i) {
                return (r, got);
            }
            return (self.side_range(side), got);
        }
        (self.side_range(side), handle_name(self.cx.module, ty))
    }

    fn workgroup_attr(&self) -> Range<usize> {
        let name = self.fn_name();
        let from = name.start.saturating_sub(200);
        find_attribute(&self.cx.toks, from..name.start, "workgroup_size", None).unwrap_or(name)
    }

    fn forbidden_operations(&self) -> Finding {
        let who = self.owner.describe();
        let body = find_fn(&self.cx.toks, &self.ep.name)
            .and_then(|p| p.body)
            .map(|(o, c)| &self.cx.src[self.cx.toks[o].start..self.cx.toks[c].end])
            .unwrap_or("");
        let mut f = Finding::new(format!(
            "{who} uses an operation that a {} shader may not use",
            stage_word(self.ep.stage)
        ))
        .label(self.fn_name(), "in this entry point");
        if body.contains("textureSample(") || body.contains("textureSampleBias(") {
            f.message = format!("{who} calls `textureSample`, which only fragment shaders may call (it needs screen-space derivatives)");
            f = f.hint("in vertex and compute shaders use `textureSampleLevel(t, s, uv, 0.0)` (an explicit mip level) or `textureLoad`");
        } else if ["dpdx", "dpdy", "fwidth"].iter().any(|d| body.contains(d)) {
            f = f.hint("`dpdx`, `dpdy` and `fwidth` exist only in fragment shaders");
        } else if body.contains("workgroupBarrier") || body.contains("storageBarrier") {
            f = f.hint("barriers exist only in compute shaders");
        } else if body.contains("discard") {
            f = f.hint("`discard` exists only in fragment shaders");
        }
        f
    }
}

/// WGSL's spelling of a built-in (`Position { .. }` is `position`).
pub(crate) fn builtin_name(b: BuiltIn) -> String {
    let dbg = format!("{b:?}");
    let base = dbg.split([' ', '{', '(']).next().unwrap_or("");
    let mut out = String::new();
    for (i, c) in base.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('_');
        }
        out.extend(c.to_lowercase());
    }
    // naga says `WorkGroup` where WGSL says `workgroup`.
    out.replace("work_group", "workgroup")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_names_are_wgsl_spellings() {
        assert_eq!(
            builtin_name(BuiltIn::Position { invariant: false }),
            "position"
        );
        assert_eq!(builtin_name(BuiltIn::VertexIndex), "vertex_index");
        assert_eq!(
            builtin_name(BuiltIn::GlobalInvocationId),
            "global_invocation_id"
        );
        assert_eq!(builtin_name(BuiltIn::NumWorkGroups), "num_workgroups");
        assert_eq!(builtin_name(BuiltIn::WorkGroupId), "workgroup_id");
    }
}
