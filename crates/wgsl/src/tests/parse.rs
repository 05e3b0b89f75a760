//! Parse errors: each test is a shader a student could write, naga 24's words for it (kept in
//! `original`) and ours.

use super::{assert_diag, assert_original, only};

#[test]
fn point_size_builtin() {
    let d = only(
        "struct RenderOutput {
    @builtin(position) pos: vec4<f32>,
    @builtin(point_size) size: f32,
}
",
    );
    assert_diag(
        &d,
        "`@builtin(point_size)` does not exist in WGSL: WebGPU always draws points 1 pixel wide, so a shader cannot set a point size",
        "3:14",
        "6 vertices per particle",
    );
    assert!(d.hints.iter().any(|h| h.contains("1-pixel point")));
    assert_original(&d, "unknown builtin: `point_size`");
}

#[test]
fn misspelled_builtin_gets_did_you_mean() {
    let d = only(
        "@vertex
fn vs_main(@builtin(vertex_id) vi: u32) -> @builtin(position) vec4<f32> {
    return vec4f(0.0);
}
",
    );
    assert_diag(
        &d,
        "`@builtin(vertex_id)` is not a WGSL built-in value",
        "2:21",
        "did you mean `@builtin(vertex_index)`?",
    );
    assert_original(&d, "unknown builtin: `vertex_id`");
}

#[test]
fn declared_f32_initialised_with_u32() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let x: f32 = 1u;
    return vec4f(x);
}
",
    );
    assert_diag(
        &d,
        "`x` is declared as `f32`, but its value is a `u32`: WGSL never converts between number types automatically",
        "3:18",
        "write the value as an `f32` literal: `1.0`",
    );
    assert!(
        d.hints
            .iter()
            .any(|h| h == "or convert it: `f32(1u)`, or declare `x` as `u32`"),
        "{:#?}",
        d.hints
    );
    assert_original(&d, "the type of `x` is expected to be `f32`, but got `u32`");
}

#[test]
fn u32_passed_where_f32_is_needed() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let n: u32 = 3u;
    return vec4<f32>(n, 0.0, 0.0, 1.0);
}
",
    );
    assert_diag(
        &d,
        "a `u32` value is used where an `f32` is needed: WGSL never converts between number types automatically",
        "4:12",
        "convert the value explicitly: `f32(...)`",
    );
    assert!(
        d.hints
            .iter()
            .any(|h| h == "write the literal as an `f32`: `3.0`"),
        "{:#?}",
        d.hints
    );
    assert_original(&d, "automatic conversions cannot convert `u32` to `f32`");
}

#[test]
fn u32_assigned_to_f32_var() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    var x: f32 = 1.0;
    let n: u32 = 3u;
    x = n;
    return vec4f(x);
}
",
    );
    assert_diag(
        &d,
        "a `u32` value is used where an `f32` is needed: WGSL never converts between number types automatically",
        "5:5",
        "`f32(...)`",
    );
    assert_original(
        &d,
        "automatic conversions cannot convert elements of `u32` to `f32`",
    );
}

#[test]
fn vec3_passed_to_vec4_constructor() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let c = vec3f(1.0, 0.0, 0.0);
    return vec4f(c);
}
",
    );
    assert_diag(
        &d,
        "a `vec3<f32>` cannot be turned into a `vec4<f32>`: the number of components differs",
        "4:18",
        "add the missing component: `vec4<f32>(c, 1.0)`",
    );
    assert_original(&d, "cannot cast a vec3<f32> to a vec4<f32>");
}

#[test]
fn compute_shader_without_workgroup_size() {
    let d = only(
        "@compute
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
}
",
    );
    assert_diag(
        &d,
        "`cs_main` has no `@workgroup_size`: a `@compute` entry point must say how many invocations each workgroup runs",
        "1:2",
        "`@compute @workgroup_size(64)`",
    );
    assert_original(
        &d,
        "workgroup size is missing on compute shader entry point",
    );
}

#[test]
fn typo_in_identifier_suggests_the_declared_name() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let colour = vec3f(1.0, 0.0, 0.0);
    return vec4f(color, 1.0);
}
",
    );
    assert_diag(
        &d,
        "`color` is not defined here: no variable, constant or function has that name",
        "4:18",
        "did you mean `colour` (declared on line 3)?",
    );
    assert_original(&d, "no definition in scope for identifier: `color`");
}

#[test]
fn typo_in_builtin_function() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4f(sine(1.0));
}
",
    );
    assert_diag(
        &d,
        "`sine` is not defined here: no variable, constant or function has that name",
        "3:18",
        "did you mean `sin`?",
    );
}

#[test]
fn struct_field_used_without_its_struct() {
    let d = only(
        "struct VertexInput { @location(0) position: vec3<f32> }
@vertex
fn vs_main(in: VertexInput) -> @builtin(position) vec4<f32> {
    let p = in.position;
    return vec4f(position, 1.0);
}
",
    );
    assert_diag(
        &d,
        "`position` is not defined here: no variable, constant or function has that name",
        "5:18",
        "elsewhere the file writes `in.position`",
    );
}

#[test]
fn variable_used_outside_its_block() {
    let d = only(
        "@fragment
fn fs_main(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    if p.x > 0.5 {
        let shade = 1.0;
    }
    return vec4f(shade);
}
",
    );
    assert_diag(
        &d,
        "`shade` is not defined here: no variable, constant or function has that name",
        "6:18",
        "`shade` is declared on line 4, but not where this line can see it",
    );
}

#[test]
fn glsl_names_get_their_wgsl_spelling() {
    let d = only(
        "@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return texture(t, uv); }
",
    );
    assert_diag(
        &d,
        "`texture` is not defined here: no variable, constant or function has that name",
        "4:75",
        "`textureSample(t, s, uv)`",
    );
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n    let a: float = 1.0;\n    return vec4f(a);\n}\n");
    assert_diag(
        &d,
        "`float` is not a type WGSL knows",
        "3:12",
        "WGSL writes this type as `f32`",
    );
    assert_original(&d, "unknown type: `float`");
}

#[test]
fn misspelled_struct_name_in_a_type() {
    let d = only(
        "struct VertexOutput { @builtin(position) clip_position: vec4<f32> }
@vertex
fn vs_main() -> VertexOuptut { var out: VertexOutput; return out; }
",
    );
    assert_diag(
        &d,
        "`VertexOuptut` is not a type WGSL knows",
        "3:17",
        "did you mean `VertexOutput`?",
    );
}

#[test]
fn misspelled_field() {
    let d = only(
        "struct P { position: vec2<f32>, velocity: vec2<f32> }
@group(0) @binding(0) var<storage, read_write> ps: array<P>;
@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    ps[id.x].positon = vec2f(0.0);
}
",
    );
    assert_diag(
        &d,
        "`.positon` is not a field or component of this value",
        "5:14",
        "did you mean `.position`?",
    );
    assert_original(&d, "invalid field accessor `positon`");
}

#[test]
fn missing_semicolon_points_at_the_end_of_the_line() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let c = vec3f(1.0, 0.0, 0.0)
    return vec4f(c, 1.0);
}
",
    );
    assert_diag(
        &d,
        "missing `;` at the end of line 3",
        "3:33",
        "end the statement `let c = vec3f(1.0, 0.0, 0.0)` with `;`",
    );
    assert_original(&d, "expected `;`, found \"return\"");
}

#[test]
fn missing_semicolon_with_windows_line_endings() {
    let d = only(
        "@fragment\r\nfn fs_main() -> @location(0) vec4<f32> {\r\n  return vec4f(1.0)\r\n}\r\n",
    );
    assert_diag(
        &d,
        "missing `;` at the end of line 3",
        "3:20",
        "`return vec4f(1.0)`",
    );
}

#[test]
fn one_closing_parenthesis_too_many() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4f(1.0, 0.0, 0.0, 1.0));
}
",
    );
    assert_diag(
        &d,
        "one `)` too many: it closes nothing",
        "3:37",
        "remove this `)`",
    );
    assert_original(&d, "expected `;`, found \")\"");
}

#[test]
fn file_ends_inside_a_function() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    return vec4f(1.0);
",
    );
    assert_diag(
        &d,
        "the file ends before the `{` on line 2 is closed",
        "4:1",
        "add the missing `}`",
    );
    assert_original(&d, "expected expression, found \"\"");
}

#[test]
fn vector_type_without_component_type() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let a: vec3 = vec3(1.0, 0.0, 0.0);
    return vec4f(a, 1.0);
}
",
    );
    assert_diag(
        &d,
        "`vec3` needs its component type: write `vec3<f32>`",
        "3:17",
        "`vec3f`",
    );
    assert_original(&d, "expected `<`, found \"=\"");
}

#[test]
fn glsl_function_syntax() {
    let d = only("void main() {\n    gl_FragColor = vec4(1.0);\n}\n");
    assert_diag(
        &d,
        "`void` cannot start a declaration here: expected `fn`, `struct`, `var`, `const` or `alias`",
        "1:1",
        "this looks like GLSL",
    );
}

#[test]
fn assignment_to_let() {
    let d = only(
        "@fragment
fn fs_main() -> @location(0) vec4<f32> {
    let a = 1.0;
    a = 2.0;
    return vec4f(a);
}
",
    );
    assert_diag(
        &d,
        "`a` is declared with `let`, so it cannot be given a new value",
        "4:5",
        "declare it with `var a = ...;`",
    );
    assert_original(&d, "invalid left-hand side of assignment");
}

#[test]
fn function_defined_twice() {
    let d = only(
        "@vertex
fn vs_main() -> @builtin(position) vec4<f32> { return vec4f(0.0); }
@fragment
fn vs_main() -> @location(0) vec4<f32> { return vec4f(1.0); }
",
    );
    assert_diag(
        &d,
        "`vs_main` is defined twice (first on line 2)",
        "4:4",
        "rename one of them",
    );
}

#[test]
fn old_stage_attribute_and_read_only_access() {
    let d = only(
        "@stage(vertex)\nfn vs_main() -> @builtin(position) vec4<f32> { return vec4f(0.0); }\n",
    );
    assert_diag(
        &d,
        "`@stage(...)` is from an old WGSL draft: the stage is its own attribute now",
        "1:2",
        "write `@vertex`",
    );
    let d = only("@group(0) @binding(0) var<storage, read_only> data: array<f32>;\n");
    assert_diag(
        &d,
        "`read_only` is not an access mode: storage buffers are `read` or `read_write`",
        "1:36",
        "`var<storage, read>`",
    );
}

#[test]
fn swizzle_component_beyond_a_vec3() {
    let d = only("@fragment\nfn fs_main() -> @location(0) vec4<f32> { let c = vec3f(1.0); return vec4f(c.w); }\n");
    assert_diag(
        &d,
        "`.w` reads component 3, which this vector does not have",
        "2:77",
        "only a vec4 has w",
    );
    assert_original(&d, "Index 3 is out of bounds for expression");
}

#[test]
fn builtin_called_with_too_few_arguments() {
    let d = only(
        "@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return textureSample(t, uv); }
",
    );
    assert_diag(
        &d,
        "`textureSample` is called with the wrong number of arguments (expected 3, found 2)",
        "4:75",
        "it is called as `textureSample(t, s, uv)`",
    );
    assert_original(&d, "wrong number of arguments: expected 3, found 2");
}

#[test]
fn texture_and_sampler_swapped() {
    let d = only(
        "@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@fragment
fn fs_main(@location(0) uv: vec2<f32>) -> @location(0) vec4<f32> { return textureSample(s, t, uv); }
",
    );
    assert_diag(
        &d,
        "`s` is not a texture, but this texture function takes a texture first",
        "4:89",
        "`textureSample(t, s, uv)`",
    );
    assert_original(&d, "expected an image, but found `s` which is not an image");
}
