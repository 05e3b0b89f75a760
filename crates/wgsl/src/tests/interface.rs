//! Entry-point interface errors (`@location`, `@builtin`, workgroup sizes, stage rules) and what
//! wgpu rejects on a default device although naga accepts it.

use super::{assert_diag, assert_original, check, only};

#[test]
fn position_builtin_declared_vec3() {
    let d = only(
        "@vertex
fn vs_main(@location(0) p: vec3<f32>) -> @builtin(position) vec3<f32> {
    return p;
}
",
    );
    assert_diag(
        &d,
        "`@builtin(position)` must be a `vec4<f32>`, but here it is a `vec3<f32>`",
        "2:39",
        "`vec4f(xyz, 1.0)`",
    );
    assert_original(
        &d,
        "Built-in type for Position { invariant: false } is invalid",
    );
    let d = only(
        "struct VertexOutput {
    @builtin(position) clip_position: vec3<f32>,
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
        "`@builtin(position)` must be a `vec4<f32>`, but here it is a `vec3<f32>`",
        "2:24",
        "four components",
    );
}

#[test]
fn vertex_output_without_position() {
    let d = only(
        "struct VertexOutput {
    @location(0) color: vec3<f32>,
}
@vertex
fn vs_main(@location(0) p: vec3<f32>) -> VertexOutput {
    var out: VertexOutput;
    out.color = p;
    return out;
}
",
    );
    assert_diag(
        &d,
        "the vertex shader `vs_main` does not output `@builtin(position)`: the rasterizer needs each vertex's clip-space position",
        "1:8",
        "add `@builtin(position) clip_position: vec4<f32>,` to struct `VertexOutput`",
    );
    assert_original(
        &d,
        "Vertex shaders must return a `@builtin(position)` output value",
    );
}

#[test]
fn fragment_output_without_location() {
    let d = only("@fragment\nfn fs_main() -> vec4<f32> {\n    return vec4f(1.0);\n}\n");
    assert_diag(
        &d,
        "the return value of the fragment shader `fs_main` has no `@location(n)` or `@builtin(...)`: every input and output of an entry point must say where it goes",
        "2:14",
        "`-> @location(0) vec4<f32>`",
    );
    assert_original(
        &d,
        "Entry point arguments and return values must all have bindings",
    );
}

#[test]
fn vertex_input_without_location() {
    let d = only("@vertex\nfn vs_main(p: vec3<f32>) -> @builtin(position) vec4<f32> {\n    return vec4f(p, 1.0);\n}\n");
    assert_diag(
        &d,
        "the parameter `p` of the vertex shader `vs_main` has no `@location(n)` or `@builtin(...)`: every input and output of an entry point must say where it goes",
        "2:12",
        "`shader_location: 0`",
    );
}

#[test]
fn struct_field_without_location() {
    let d = only(
        "struct VertexInput {
    @location(0) position: vec3<f32>,
    color: vec3<f32>,
}
@vertex
fn vs_main(in: VertexInput) -> @builtin(position) vec4<f32> {
    return vec4f(in.position, 1.0);
}
",
    );
    assert_diag(
        &d,
        "field `color` of struct `VertexInput` has no `@location(n)` or `@builtin(...)`: the parameter `in` of the vertex shader `vs_main` is this struct, so every field needs one",
        "3:5",
        "write `@location(1) color: ...,`",
    );
    assert_original(&d, "Struct member 1 is missing a binding");
}

#[test]
fn two_fields_at_one_location() {
    let d = only(
        "struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
    @location(0) uv: vec2<f32>,
}
@vertex
fn vs_main(@location(0) p: vec3<f32>) -> VertexOutput {
    var out: VertexOutput;
    return out;
}
",
    );
    assert_diag(
        &d,
        "two fields of the return value of the vertex shader `vs_main` use `@location(0)`",
        "4:18",
        "its own number",
    );
}

#[test]
fn builtins_in_the_wrong_stage_or_type() {
    let d = only("@vertex\nfn vs_main(@builtin(global_invocation_id) id: vec3<u32>) -> @builtin(position) vec4<f32> {\n    return vec4f(0.0);\n}\n");
    assert_diag(
        &d,
        "`@builtin(global_invocation_id)` is not available as an input in a vertex shader",
        "2:43",
        "vertex_index and instance_index",
    );
    let d = only("@vertex\nfn vs_main(@builtin(vertex_index) vi: f32) -> @builtin(position) vec4<f32> {\n    return vec4f(vi);\n}\n");
    assert_diag(
        &d,
        "`@builtin(vertex_index)` must be a `u32`, but here it is an `f32`",
        "2:35",
        "declare it as `u32`",
    );
}

#[test]
fn workgroup_size_zero_and_too_big() {
    let d = only("@compute @workgroup_size(0)\nfn cs_main() {}\n");
    assert_diag(
        &d,
        "the workgroup size of `cs_main` is out of range: each dimension must be at least 1",
        "1:10",
        "`@workgroup_size(64)`",
    );
    assert_original(&d, "Workgroup size is out of range");
    // naga accepts 1024; wgpu's default limits do not.
    let d = only("@compute @workgroup_size(1024)\nfn cs_main() {}\n");
    assert_diag(
        &d,
        "`@workgroup_size(1024, 1, 1)` is 1024 invocations per workgroup; a default wgpu device allows at most 256 (and at most 256 x 256 x 64)",
        "1:10",
        "dispatch more workgroups",
    );
    assert!(d.original.is_none());
}

#[test]
fn texture_sample_in_a_vertex_shader() {
    let d = only(
        "@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@vertex
fn vs_main(@location(0) uv: vec2<f32>) -> @builtin(position) vec4<f32> {
    return textureSample(t, s, uv);
}
",
    );
    assert_diag(
        &d,
        "the vertex shader `vs_main` calls `textureSample`, which only fragment shaders may call (it needs screen-space derivatives)",
        "4:4",
        "`textureSampleLevel(t, s, uv, 0.0)`",
    );
    assert_original(&d, "Uses operations forbidden at this stage");
}

#[test]
fn group_index_beyond_the_default_limit() {
    let d = only("@group(4) @binding(0) var<uniform> t: f32;\n@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(t); }\n");
    assert_diag(
        &d,
        "`t` uses `@group(4)`, but a default wgpu device has only 4 bind groups (0 to 3)",
        "1:23",
        "`@group(0)`",
    );
}

#[test]
fn vertex_shader_reading_the_read_write_particle_buffer() {
    let src = "struct Particle { position: vec2<f32>, velocity: vec2<f32> }
@group(0) @binding(0) var<storage, read_write> particles: array<Particle>;
@vertex
fn vs_render(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    let p = particles[vi];
    return vec4f(p.position, 0.0, 1.0);
}
";
    let r = check(src);
    // naga validates it; wgpu would refuse the pipeline on a default device.
    assert!(r.info.is_some());
    assert_eq!(r.diagnostics.len(), 1);
    assert_diag(
        &r.diagnostics[0],
        "the vertex shader `vs_render` uses `particles`, a `read_write` storage buffer: vertex shaders may only read storage buffers on a default wgpu device",
        "2:23",
        "var<storage, read> render_particles: array<Particle>;",
    );
    assert!(!r.is_ok());
}
