//! Validation errors inside function bodies: each test is a shader a student could write,
//! naga 24's words for it (kept in `original`) and ours.

use super::{assert_diag, assert_original, only};

#[test]
fn f32_plus_u32() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let a: f32 = 1.0;
    let b: u32 = 2u;
    let c = a + b;
    return vec4f(c);
}
",
    );
    assert_diag(
        &d,
        "`a + b` mixes `a`, an `f32`, with `b`, a `u32`: WGSL never converts between f32, i32 and u32 automatically",
        "5:13",
        "convert one side explicitly: `a + f32(b)`",
    );
    assert_original(&d, "Operation Add can't work with [0] (of type Scalar(Scalar { kind: Float, width: 4 })) and [1] (of type Scalar(Scalar { kind: Uint, width: 4 }))");
}

#[test]
fn vec2_f32_plus_u32_names_the_scalar_the_student_wrote() {
    let d = only(
        "@group(0) @binding(0) var<uniform> t: f32;
@group(0) @binding(1) var<uniform> n: u32;
@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = p.xy + n;
    return vec4f(uv, t, 1.0);
}
",
    );
    assert_diag(
        &d,
        "`p.xy + n` mixes `p.xy`, a `vec2<f32>`, with `n`, a `u32`: WGSL never converts between f32, i32 and u32 automatically",
        "5:14",
        "`p.xy + f32(n)`",
    );
    // naga's words: the IR dump this translation replaces.
    assert_original(
        &d,
        "Vector { size: Bi, scalar: Scalar { kind: Float, width: 4 } }",
    );
}

#[test]
fn f32_times_i32_and_the_course_compute_shader_mistake() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let a: f32 = 1.0;\n    let i: i32 = 2;\n    return vec4f(a * i);\n}\n");
    assert_diag(
        &d,
        "`a * i` mixes `a`, an `f32`, with `i`, an `i32`: WGSL never converts between f32, i32 and u32 automatically",
        "5:18",
        "`a * f32(i)`",
    );
    let d = only(
        "@group(0) @binding(1) var<uniform> delta_time: f32;
@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    let t = delta_time * i;
}
",
    );
    assert_diag(
        &d,
        "`delta_time * i` mixes `delta_time`, an `f32`, with `i`, a `u32`: WGSL never converts between f32, i32 and u32 automatically",
        "5:13",
        "`delta_time * f32(i)`",
    );
}

#[test]
fn u32_compared_with_float_literal() {
    let d = only(
        "@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= 1.0 { return; }
}
",
    );
    assert_diag(
        &d,
        "`i >= 1.0` combines the literal `1.0` with `i`, a `u32`: WGSL does not convert between number types automatically",
        "4:13",
        "`f32(i) >= 1.0`",
    );
    assert!(
        d.hints.iter().any(|h| h.contains("`i >= 1u`")),
        "{:#?}",
        d.hints
    );
    assert_original(&d, "Abstract types may only appear in constant expressions");
}

#[test]
fn fragment_returns_vec3_where_vec4_is_declared() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec3f(1.0, 0.0, 0.0);
}
",
    );
    assert_diag(
        &d,
        "the fragment shader `fs_main` must return a `vec4<f32>`, but this `return` gives a `vec3<f32>`",
        "3:5",
        "`return vec4f(vec3f(1.0, 0.0, 0.0), 1.0);`",
    );
    assert_original(
        &d,
        "The `return` value Some([3]) does not match the function return value",
    );
}

#[test]
fn helper_returns_vec3_where_vec4_is_declared() {
    let d = only(
        "fn helper(c: vec3<f32>) -> vec4<f32> {
    return c;
}
@fragment
fn fs_main() -> @location(0) vec4<f32> { return helper(vec3f(1.0)); }
",
    );
    assert_diag(
        &d,
        "function `helper` must return a `vec4<f32>`, but this `return` gives a `vec3<f32>`",
        "2:5",
        "`return vec4f(c, 1.0);`",
    );
}

#[test]
fn vertex_position_stored_as_vec3() {
    let d = only(
        "struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
}
@vertex
fn vs_main(@location(0) p: vec3<f32>) -> VertexOutput {
    var out: VertexOutput;
    out.clip_position = p;
    out.color = p;
    return out;
}
",
    );
    assert_diag(
        &d,
        "`out.clip_position` holds a `vec4<f32>`, but the value assigned to it is a `vec3<f32>`",
        "8:5",
        "`out.clip_position = vec4f(p, 1.0);`",
    );
    assert_original(&d, "The type of [0] doesn't match the type stored in [2]");
}

#[test]
fn writes_to_read_only_storage_and_uniforms() {
    for decl in ["var<storage, read>", "var<storage>"] {
        let src = format!(
            "@group(0) @binding(0) {decl} data: array<f32>;
@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {{
    data[id.x] = 1.0;
}}
"
        );
        let d = only(&src);
        assert_diag(
            &d,
            "`data[id.x]` cannot be written: `data` is a read-only storage buffer (`var<storage, read>`, which is also what `var<storage>` means)",
            "4:5",
            "`var<storage, read_write> data: ...;`",
        );
        assert_original(
            &d,
            "The pointer [3] doesn't relate to a valid destination for a store",
        );
    }
    let d = only("@group(0) @binding(0) var<uniform> t: f32;\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { t = 1.0; return vec4f(t); }\n");
    assert_diag(
        &d,
        "`t` cannot be written: `t` is a uniform, and shaders only read uniforms",
        "3:42",
        "`queue.write_buffer`",
    );
}

#[test]
fn non_bool_if_condition() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let x = 1.0;\n    if x { return vec4f(1.0); }\n    return vec4f(0.0);\n}\n");
    assert_diag(
        &d,
        "the `if` condition `x` is an `f32`, but WGSL needs a `bool`",
        "4:5",
        "`if x > 0.0 {`",
    );
    assert_original(&d, "The `if` condition [0] is not a boolean scalar");
}

#[test]
fn missing_return() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let a = 1.0;\n}\n");
    assert_diag(
        &d,
        "the fragment shader `fs_main` must return a `vec4<f32>`, but it can reach its end (or a `return;`) without returning one",
        "2:4",
        "`return`",
    );
}

#[test]
fn swizzle_beyond_vec2_and_bad_mix() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let a = vec2f(1.0, 2.0);\n    return vec4f(a.xyz, 1.0);\n}\n");
    assert_diag(
        &d,
        "`a.xyz` reads component `z` of a vec2, which has only `x`, `y`",
        "4:18",
        "a vec2 has x, y",
    );
    assert_original(&d, "Swizzle component Z is outside of vector size Bi");
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> { let c = mix(vec3f(0.0), vec4f(1.0), 0.5); return c; }\n");
    assert_diag(
        &d,
        "`mix` is called with (vec3<f32>, vec4<f32>, f32): argument 2 (`vec4f(1.0)`) does not fit",
        "2:50",
        "same type",
    );
}

#[test]
fn wrong_argument_count() {
    let d = only("fn shade(x: f32, y: f32) -> f32 { return x * y; }\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(shade(1.0)); }\n");
    assert_diag(
        &d,
        "`shade` takes 2 arguments, but this call passes 1",
        "3:55",
        "pass exactly 2",
    );
    assert_original(&d, "Requires 2 arguments, but 1 are provided");
}

#[test]
fn uniform_array_of_f32() {
    let d = only("@group(0) @binding(0) var<uniform> weights: array<f32, 4>;\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(weights[0]); }\n");
    assert_diag(
        &d,
        "in a uniform buffer every array element must start on a 16-byte boundary, but `weights: array<f32, 4>` packs its elements every 4 bytes",
        "1:23",
        "`var<storage, read> weights: array<f32, 4>;`",
    );
    assert_original(
        &d,
        "The array stride 4 is not a multiple of the required alignment 16",
    );
}

#[test]
fn resource_without_binding_and_bool_between_stages() {
    let d = only("var<uniform> t: f32;\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(t); }\n");
    assert_diag(
        &d,
        "`t` is a shader resource but has no `@group(..) @binding(..)`",
        "1:1",
        "`@group(0) @binding(0)`",
    );
    let d = only("struct VertexOutput {\n    @builtin(position) clip_position: vec4<f32>,\n    @location(0) on: bool,\n}\n@vertex\nfn vs_main() -> VertexOutput { var out: VertexOutput; return out; }\n");
    assert_diag(&d, "a `bool` cannot be passed between stages: `@location` values must be numbers or vectors of f32, i32 or u32", "3:18", "`u32` (0 or 1)");
}

#[test]
fn f64_needs_a_feature() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> { let a: f64 = 1.0lf; return vec4f(f32(a)); }\n");
    assert_diag(
        &d,
        "`f64` needs the `SHADER_F64` device feature, which the course's device (created with default features) does not have",
        "2:55",
        "use `f32`",
    );
}

#[test]
fn fallback_translates_ir_dumps_and_handles() {
    // A `switch` on a float: no specific translation, so the fallback words naga's cause.
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let x = 1.5;\n    switch x { default: {} }\n    return vec4f(x);\n}\n");
    assert_eq!(
        d.message,
        "in the fragment shader `fs_main`: the `switch` value `x` is not an integer scalar"
    );
    assert_original(&d, "The `switch` value [0] is not an integer scalar");
    assert!(!d.message.contains("Scalar {"), "{}", d.message);
    assert!(d
        .position()
        .is_some_and(|p| p.starts_with(&format!("{}:", super::PATH))));
}

#[test]
fn i32_loop_counter_against_array_length() {
    let d = only(
        "@group(0) @binding(0) var<storage, read_write> particles: array<vec2<f32>>;
@compute @workgroup_size(64)
fn cs_main() {
    let n = arrayLength(&particles);
    for (var i = 0; i < n; i++) { particles[i] = vec2f(0.0); }
}
",
    );
    assert_diag(
        &d,
        "`i < n` mixes `i`, an `i32`, with `n`, a `u32`: WGSL never converts between f32, i32 and u32 automatically",
        "5:21",
        "start a counter as `var i = 0u;`",
    );
}

#[test]
fn array_length_without_address_of() {
    let d = only(
        "@group(0) @binding(0) var<storage, read_write> particles: array<vec2<f32>>;
@compute @workgroup_size(64)
fn cs_main() {
    let n = arrayLength(particles);
}
",
    );
    assert_diag(
        &d,
        "`particles` is a runtime-sized array, which cannot be copied into a value",
        "4:25",
        "`arrayLength(&particles)`",
    );
    assert_original(&d, "Loading of [0] can't be done");
}

#[test]
fn constructor_with_too_few_components() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(1.0, 2.0); }\n");
    assert_diag(
        &d,
        "`vec4f(1.0, 2.0)` gets 2 components, but a `vec4<f32>` has 4",
        "2:49",
        "pass 4 components in total",
    );
    assert_original(&d, "Composing expects 4 components but 2 were given");
}

#[test]
fn coordinates_where_the_sampler_goes() {
    let d = only(
        "@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return textureSample(t, uv, uv); }
",
    );
    assert_diag(
        &d,
        "a texture function got its arguments in the wrong order or of the wrong kind: it needs a texture, then a sampler",
        "4:75",
        "`textureSample(t, s, uv)`",
    );
}
