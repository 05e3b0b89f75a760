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
    // kata:solution begin
    out.clip_position = vec4f(in.position, 1.0);
    out.color = in.color;
    // kata:solution end
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    // kata:solution begin
    return vec4f(in.color, 1.0);
    // kata:solution end
}
