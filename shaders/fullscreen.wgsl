// The framework's full-screen triangle (Exercise 6): three vertices, no vertex buffer, covering
// the whole target. One triangle rather than a quad: no diagonal seam, and every pixel is shaded
// exactly once.
//
// `uv` is (0, 0) at the top-left corner of the target and (1, 1) at the bottom-right, as a
// texture's coordinates are; at a pixel centre it is exactly (x + 0.5) / width, so a texel
// offset of k / width lands on a texel centre.

struct FullscreenInput {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> FullscreenInput {
    // (0, 0), (2, 0), (0, 2) in uv: the triangle's corners far outside the target.
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: FullscreenInput;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}
