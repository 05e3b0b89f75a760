// Exercise 4: a textured quad (course section 12, step 2).

// Vertex input: position and texture coordinate from the vertex buffer
struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) uv: vec2<f32>,
}

// Output from vertex shader, input to fragment shader
struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    var out: VertexOutput;
    // kata:solution begin
    out.clip_position = vec4f(in.position, 1.0);
    out.uv = in.uv;
    // kata:solution end
    return out;
}

// kata:solution begin
@group(0) @binding(0)
var t_texture: texture_2d<f32>;
@group(0) @binding(1)
var s_sampler: sampler;
// kata:solution end

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    // kata:solution begin
    return textureSample(t_texture, s_sampler, in.uv);
    // kata:solution end
}
