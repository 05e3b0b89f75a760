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
    // TODO(ex4): set out.clip_position from in.position (w = 1.0) and pass in.uv on.
    return out;
}

// TODO(ex4): declare the texture `t_texture` (texture_2d<f32>) at @group(0) @binding(0) and
// the sampler `s_sampler` at @group(0) @binding(1).

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    // TODO(ex4): return the texture's colour at in.uv with textureSample.
    return vec4f(0.0, 0.0, 0.0, 1.0);
}
