// Exercise 7's quad, drawn by the framework (headless/src/sdf.rs): a square of `size` pixels
// showing the glyph's SDF texture from UV (0, 0) (top-left) to (1, 1), turned by `angle`
// radians counter-clockwise on screen, placed so that UV `focus` lands on the target's centre.
// The student's fragment shaders (exercises/ex7/sdf.wgsl) receive VertexOutput.

struct Placement {
    // Target width and height in pixels.
    target_size: vec2<f32>,
    // The UV drawn at the target's centre.
    focus: vec2<f32>,
    // The quad's side in pixels.
    size: f32,
    // Counter-clockwise on screen, in radians.
    angle: f32,
}

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@group(0) @binding(3) var<uniform> placement: Placement;

@vertex
fn vs_quad(@builtin(vertex_index) index: u32) -> VertexOutput {
    // A triangle strip over the corners: (0,0), (1,0), (0,1), (1,1).
    let uv = vec2<f32>(f32(index & 1u), f32(index >> 1u));
    // Pixels from the target's centre, y down (as UV and the readback's rows are).
    let local = (uv - placement.focus) * placement.size;
    let c = cos(placement.angle);
    let s = sin(placement.angle);
    // With y down, a counter-clockwise turn on screen is this matrix.
    let turned = vec2<f32>(c * local.x + s * local.y, -s * local.x + c * local.y);
    let pixel = placement.target_size * 0.5 + turned;
    let clip = vec2<f32>(pixel.x / placement.target_size.x * 2.0 - 1.0,
                         1.0 - pixel.y / placement.target_size.y * 2.0);
    var out: VertexOutput;
    out.clip_position = vec4<f32>(clip, 0.0, 1.0);
    out.uv = uv;
    return out;
}
