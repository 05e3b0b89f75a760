//! Names WGSL knows, names students bring from GLSL/HLSL, and "did you mean" matching.
//!
//! A parse error leaves no module to ask, so suggestions come from these lists and from the
//! identifiers in the student's own file.

/// Levenshtein distance over characters (files are small, names are short).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Whether `a` is close enough to `b` to be a typo of it: equal ignoring case, or at most two
/// edits apart (one for very short names, where two edits reach almost anything).
pub(crate) fn is_near(a: &str, b: &str) -> bool {
    if a.eq_ignore_ascii_case(b) {
        return true;
    }
    let limit = if a.chars().count().min(b.chars().count()) <= 3 {
        1
    } else {
        2
    };
    edit_distance(a, b) <= limit
}

/// The candidate nearest to `name` (ties keep the first), if any is near.
pub(crate) fn closest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .filter(|c| *c != name && is_near(name, c))
        .min_by_key(|c| {
            let case_only = c.eq_ignore_ascii_case(name);
            (usize::from(!case_only), edit_distance(name, c))
        })
}

/// WGSL's `@builtin` values and the types they must have.
pub(crate) const BUILTINS: &[(&str, &str)] = &[
    ("vertex_index", "u32"),
    ("instance_index", "u32"),
    ("position", "vec4<f32>"),
    ("front_facing", "bool"),
    ("frag_depth", "f32"),
    ("sample_index", "u32"),
    ("sample_mask", "u32"),
    ("local_invocation_id", "vec3<u32>"),
    ("local_invocation_index", "u32"),
    ("global_invocation_id", "vec3<u32>"),
    ("workgroup_id", "vec3<u32>"),
    ("num_workgroups", "vec3<u32>"),
];

/// Built-in functions a course shader is likely to call (for "did you mean").
pub(crate) const FUNCTIONS: &[&str] = &[
    "abs",
    "acos",
    "all",
    "any",
    "arrayLength",
    "asin",
    "atan",
    "atan2",
    "ceil",
    "clamp",
    "cos",
    "cross",
    "degrees",
    "distance",
    "dot",
    "exp",
    "exp2",
    "floor",
    "fma",
    "fract",
    "length",
    "log",
    "log2",
    "max",
    "min",
    "mix",
    "normalize",
    "pow",
    "radians",
    "reflect",
    "round",
    "saturate",
    "select",
    "sign",
    "sin",
    "smoothstep",
    "sqrt",
    "step",
    "tan",
    "tanh",
    "trunc",
    "textureSample",
    "textureSampleLevel",
    "textureLoad",
    "textureStore",
    "textureDimensions",
    "workgroupBarrier",
    "storageBarrier",
    "atomicAdd",
    "atomicLoad",
    "atomicStore",
    "bitcast",
    "vec2f",
    "vec3f",
    "vec4f",
    "vec2u",
    "vec3u",
    "vec4u",
    "vec2i",
    "vec3i",
    "vec4i",
    "mat4x4f",
    "f32",
    "u32",
    "i32",
    "bool",
];

/// Type names a course shader is likely to use (for "did you mean").
pub(crate) const TYPES: &[&str] = &[
    "f32",
    "i32",
    "u32",
    "bool",
    "vec2",
    "vec3",
    "vec4",
    "vec2f",
    "vec3f",
    "vec4f",
    "vec2u",
    "vec3u",
    "vec4u",
    "vec2i",
    "vec3i",
    "vec4i",
    "mat2x2",
    "mat3x3",
    "mat4x4",
    "mat4x4f",
    "array",
    "atomic",
    "sampler",
    "texture_2d",
    "texture_storage_2d",
    "texture_depth_2d",
];

/// What a GLSL/HLSL/C type name is called in WGSL.
pub(crate) fn foreign_type(name: &str) -> Option<&'static str> {
    Some(match name {
        "float" | "half" => "f32",
        "double" => "f32",
        "int" => "i32",
        "uint" | "unsigned" => "u32",
        "vec2" | "float2" => "vec2<f32>",
        "vec3" | "float3" => "vec3<f32>",
        "vec4" | "float4" => "vec4<f32>",
        "ivec2" | "int2" => "vec2<i32>",
        "ivec3" | "int3" => "vec3<i32>",
        "ivec4" | "int4" => "vec4<i32>",
        "uvec2" | "uint2" => "vec2<u32>",
        "uvec3" | "uint3" => "vec3<u32>",
        "uvec4" | "uint4" => "vec4<u32>",
        "mat2" | "float2x2" => "mat2x2<f32>",
        "mat3" | "float3x3" => "mat3x3<f32>",
        "mat4" | "float4x4" => "mat4x4<f32>",
        "sampler2D" | "Texture2D" => "texture_2d<f32>",
        _ => return None,
    })
}

/// GLSL/HLSL functions and variables that WGSL spells differently.
pub(crate) fn foreign_ident(name: &str) -> Option<&'static str> {
    Some(match name {
        "float" => "the conversion is written `f32(...)`",
        "int" => "the conversion is written `i32(...)`",
        "uint" => "the conversion is written `u32(...)`",
        "texture" | "texture2D" | "tex2D" => {
            "sampling a texture is written `textureSample(t, s, uv)`, with the texture and the sampler as two separate bindings"
        }
        "lerp" => "HLSL's `lerp` is `mix(a, b, t)` in WGSL",
        "frac" => "HLSL's `frac` is `fract(x)` in WGSL",
        "mod" | "fmod" => "the remainder is written with the `%` operator in WGSL",
        "mul" => "matrix products are written with `*` in WGSL",
        "rsqrt" | "inversesqrt" => "WGSL spells it `inverseSqrt(x)`",
        "gl_Position" => "a vertex shader outputs its position through a field (or return value) marked `@builtin(position)`",
        "gl_FragCoord" => "a fragment shader reads its pixel position from an input marked `@builtin(position)`",
        "gl_VertexIndex" | "gl_VertexID" => "the vertex index is an entry-point input: `@builtin(vertex_index) vi: u32`",
        "gl_InstanceIndex" | "gl_InstanceID" => "the instance index is an entry-point input: `@builtin(instance_index) ii: u32`",
        "gl_GlobalInvocationID" => "the invocation id is an entry-point input: `@builtin(global_invocation_id) id: vec3<u32>`",
        "gl_FragColor" => "a fragment shader returns its colour: `-> @location(0) vec4<f32>`",
        "discard_fragment" => "WGSL's statement is `discard;`",
        _ => return None,
    })
}

/// How the built-in functions students most often miscount are called.
pub(crate) fn signature(name: &str) -> Option<&'static str> {
    Some(match name {
        "textureSample" => "textureSample(t, s, uv)",
        "textureSampleLevel" => "textureSampleLevel(t, s, uv, level)",
        "textureLoad" => "textureLoad(t, coords, level)",
        "textureStore" => "textureStore(t, coords, value)",
        "textureDimensions" => "textureDimensions(t)",
        "mix" => "mix(a, b, t)",
        "clamp" => "clamp(x, low, high)",
        "smoothstep" => "smoothstep(low, high, x)",
        "step" => "step(edge, x)",
        "select" => "select(if_false, if_true, condition)",
        "arrayLength" => "arrayLength(&buffer)",
        "atan2" => "atan2(y, x)",
        "pow" => "pow(base, exponent)",
        "dot" => "dot(a, b)",
        "cross" => "cross(a, b)",
        "distance" => "distance(a, b)",
        "min" => "min(a, b)",
        "max" => "max(a, b)",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances() {
        assert_eq!(edit_distance("vs_main", "vsmain"), 1);
        assert_eq!(edit_distance("colour", "color"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn nearness_is_strict_for_short_names() {
        assert!(is_near("VS_MAIN", "vs_main"));
        assert!(is_near("vsmain", "vs_main"));
        assert!(!is_near("uv", "id"));
        assert!(is_near("sine", "sin"));
    }

    #[test]
    fn closest_prefers_case_only_differences() {
        let c = closest("Color", ["colour", "color"]).unwrap();
        assert_eq!(c, "color");
        assert_eq!(closest("zzz", ["color"]), None);
    }
}
