// Exercise 2: a coloured triangle.

// Vertex input: position and colour from the vertex buffer
struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) color: vec3<f32>,
}

// Output from vertex shader, input to fragment shader
struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) color: vec3<f32>,
}

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    var out: VertexOutput;
    // TODO(ex2): set out.clip_position from in.position (w = 1.0) and pass in.color on.
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    // TODO(ex2): return the interpolated colour with alpha 1.0.
    return vec4f(0.0, 0.0, 0.0, 1.0);
}
