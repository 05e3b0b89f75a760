//! Parse errors about names: unknown built-ins, types, identifiers, fields and attributes, with
//! "did you mean" from the student's own file and from what GLSL/HLSL call things.

use super::names::{self, BUILTINS};
use super::parse_cx::Cx;
use super::render::Finding;
use super::source::{declarations, Kind};

impl Cx<'_> {
    pub(super) fn unknown_builtin(&self, name: &str) -> Finding {
        if name == "point_size" {
            return Finding::new(
                "`@builtin(point_size)` does not exist in WGSL: WebGPU always draws points 1 pixel wide, so a shader cannot set a point size",
            )
            .label(self.primary(), "not a WGSL built-in")
            .hint("delete the `point_size` field and the line that sets it: with `PrimitiveTopology::PointList` each particle is drawn as a 1-pixel point")
            .hint("for bigger particles draw each one as a small quad: 6 vertices per particle (`draw(0..6, 0..num_particles)`), read the particle with `@builtin(instance_index)` and offset the corner positions in the vertex shader")
            .hint("the course's note calls point size an optional feature; it is not part of WGSL at all");
        }
        let renamed = match name {
            "vertex_id" | "vertexindex" | "vertex" => Some("vertex_index"),
            "instance_id" | "instanceindex" | "instance" => Some("instance_index"),
            "frag_coord" | "fragcoord" | "frag_position" | "clip_position" => Some("position"),
            "global_id" | "invocation_id" | "thread_id" | "dispatch_thread_id" => {
                Some("global_invocation_id")
            }
            "local_id" | "group_thread_id" => Some("local_invocation_id"),
            "group_id" => Some("workgroup_id"),
            _ => None,
        };
        let guess = renamed.or_else(|| names::closest(name, BUILTINS.iter().map(|b| b.0)));
        let mut f = Finding::new(format!("`@builtin({name})` is not a WGSL built-in value"))
            .label(self.primary(), "unknown built-in");
        if let Some(g) = guess {
            f = f.hint(format!("did you mean `@builtin({g})`?"));
        }
        let all: Vec<&str> = BUILTINS.iter().map(|b| b.0).collect();
        f.hint(format!("WGSL's built-in values are {}", all.join(", ")))
    }

    pub(super) fn unknown_type(&self, name: &str) -> Finding {
        let mut f = Finding::new(format!("`{name}` is not a type WGSL knows"))
            .label(self.primary(), "unknown type");
        if let Some(wgsl) = names::foreign_type(name) {
            f = f.hint(format!("WGSL writes this type as `{wgsl}`"));
            if name == "double" {
                f = f.hint(
                    "`f64` exists but needs a device feature the course's device does not enable",
                );
            }
            if name.contains("ampler") || name.starts_with("Texture") {
                f = f.hint("a texture and its sampler are two bindings: `var t: texture_2d<f32>;` and `var s: sampler;`");
            }
            return f;
        }
        let structs: Vec<&str> = (1..self.toks.len())
            .filter(|&i| self.toks[i - 1].is("struct"))
            .map(|i| self.toks[i].text)
            .collect();
        let candidates = structs.iter().copied().chain(names::TYPES.iter().copied());
        if let Some(g) = names::closest(name, candidates) {
            f = f.hint(format!("did you mean `{g}`?"));
        } else {
            f = f.hint("number types are `f32`, `i32` and `u32`; vectors are `vec2<f32>`, `vec3<f32>`, `vec4<f32>` (or `vec4f`)");
        }
        f
    }

    pub(super) fn unknown_ident(&self, name: &str) -> Finding {
        let use_at = self.primary();
        let mut f = Finding::new(format!(
            "`{name}` is not defined here: no variable, constant or function has that name"
        ))
        .label(use_at.clone(), "not defined");
        if let Some(note) = names::foreign_ident(name) {
            return f.hint(format!("WGSL is not GLSL/HLSL: {note}"));
        }
        let decls = declarations(self.toks, name);
        if let Some(d) = decls.iter().find(|d| d.start != use_at.start) {
            let line = self.line_of(d.start);
            return f
                .label(d.clone(), "declared here")
                .hint(format!("`{name}` is declared on line {line}, but not where this line can see it: a `let` or `var` is visible only after its declaration and inside the `{{ }}` block that contains it"));
        }
        // A struct field used without its struct value, as in `position` for `in.position`.
        let field_of = (2..self.toks.len()).find_map(|i| {
            let base = &self.toks[i - 2];
            (self.toks[i].is(name) && self.toks[i - 1].is(".") && base.kind == Kind::Ident)
                .then_some(base.text)
        });
        if let Some(base) = field_of {
            return f.hint(format!(
                "`{name}` is a field of a struct value; elsewhere the file writes `{base}.{name}`"
            ));
        }
        let own: Vec<&str> = self
            .toks
            .iter()
            .filter(|t| t.kind == Kind::Ident && t.start != use_at.start)
            .map(|t| t.text)
            .collect();
        let guess = names::closest(name, own.iter().copied())
            .or_else(|| names::closest(name, names::FUNCTIONS.iter().copied()));
        if let Some(g) = guess {
            let mut hint = format!("did you mean `{g}`?");
            if let Some(d) = declarations(self.toks, g).first() {
                hint = format!(
                    "did you mean `{g}` (declared on line {})?",
                    self.line_of(d.start)
                );
            }
            f = f.hint(hint);
        } else {
            f = f.hint(format!(
                "declare it before use (`let {name} = ...;`), or check the spelling"
            ));
        }
        f
    }

    pub(super) fn bad_field(&self, name: &str) -> Finding {
        let f = Finding::new(format!(
            "`.{name}` is not a field or component of this value"
        ))
        .label(self.primary(), "no such field");
        // Field names are the `NAME:` inside struct bodies.
        let mut fields = Vec::new();
        let mut depth = 0;
        let mut in_struct = false;
        for (i, t) in self.toks.iter().enumerate() {
            match t.text {
                "struct" => in_struct = true,
                "{" if in_struct => depth += 1,
                "}" if in_struct => {
                    depth -= 1;
                    in_struct = depth > 0;
                }
                _ if in_struct && depth == 1 && self.toks.get(i + 1).is_some_and(|n| n.is(":")) => {
                    fields.push(t.text)
                }
                _ => {}
            }
        }
        // A near struct field is the likely fix; the vector components would only distract
        // from it (student trial: `in.colour` got both).
        if let Some(g) = names::closest(name, fields.iter().copied()) {
            return f.hint(format!("did you mean `.{g}`?"));
        }
        f.hint("vectors have the components `x`, `y`, `z`, `w` (or `r`, `g`, `b`, `a`), as many as their size")
    }
}

pub(super) fn unknown_attribute(name: &str) -> Finding {
    if name == "stage" {
        return Finding::new(
            "`@stage(...)` is from an old WGSL draft: the stage is its own attribute now",
        )
        .hint(
            "write `@vertex`, `@fragment` or `@compute @workgroup_size(64)` on the line above `fn`",
        );
    }
    let known = [
        "location",
        "builtin",
        "group",
        "binding",
        "vertex",
        "fragment",
        "compute",
        "workgroup_size",
        "interpolate",
        "invariant",
        "align",
        "size",
        "id",
        "must_use",
    ];
    let mut f = Finding::new(format!("`@{name}` is not a WGSL attribute"));
    if let Some(g) = names::closest(name, known) {
        f = f.hint(format!("did you mean `@{g}`?"));
    }
    f.hint("attributes include `@vertex`, `@fragment`, `@compute`, `@workgroup_size(..)`, `@location(..)`, `@builtin(..)`, `@group(..)` and `@binding(..)`")
}
