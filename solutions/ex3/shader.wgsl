// Exercise 3: the triangle rotated by a time uniform.
// This is Exercise 2's shader: make it rotate the triangle by `time` radians.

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

// kata:solution begin
// A uniform buffer containing the elapsed time
@group(0) @binding(0)
var<uniform> time: f32;
// kata:solution end

@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
    // kata:solution begin
    // Rotate the vertex around the Z axis
    let angle = time;
    let cos_a = cos(angle);
    let sin_a = sin(angle);
    let rotated = vec3f(
        in.position.x * cos_a - in.position.y * sin_a,
        in.position.x * sin_a + in.position.y * cos_a,
        in.position.z,
    );
    // kata:solution end
    var out: VertexOutput;
    // kata:solution begin
    out.clip_position = vec4f(rotated, 1.0);
    // kata:solution end
    out.color = in.color;
    return out;
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    return vec4f(in.color, 1.0);
}
