// Exercise 7: signed distance fields (course section 17).
//
// The framework (headless::sdf) makes the glyph's SDF texture and draws a quad over it at each
// scene's size and rotation, from 24 pixels to 1800 pixels across; you write the two fragment
// shaders below. The quad is blended over the background with alpha blending, so what you
// return as alpha is how much of the pixel the glyph covers.

// From the framework's vertex shader (shaders/sdf_quad.wgsl): UV (0, 0) is the glyph
// texture's top-left corner, (1, 1) its bottom-right. Keep this struct as it is.
struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

// The colours the framework hands the shaders.
struct Style {
    fill_color: vec4<f32>,
    outline_color: vec4<f32>,
}

// The glyph's SDF: 0.5 on the edge, above 0.5 inside, below 0.5 outside (R8Unorm, sampled
// with Linear filtering). The .r channel holds the distance.
@group(0) @binding(0) var sdf_texture: texture_2d<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var<uniform> style: Style;

// Graded at several sizes and a rotation: the edge must stay about 1.5 pixels wide at every
// size, so the band cannot be a fixed range of distances.
@fragment
fn fs_fill(in: VertexOutput) -> @location(0) vec4<f32> {
    // kata:solution begin
    let distance = textureSample(sdf_texture, samp, in.uv).r;
    let edge = 0.5;
    let aa_width = fwidth(distance) * 0.75;
    let alpha = smoothstep(edge - aa_width, edge + aa_width, distance);
    return vec4f(style.fill_color.rgb, alpha);
    // kata:solution end
}

// Graded at one size, with the course's fixed thresholds exactly as printed (no fwidth here).
@fragment
fn fs_outline(in: VertexOutput) -> @location(0) vec4<f32> {
    // kata:solution begin
    let distance = textureSample(sdf_texture, samp, in.uv).r;
    let outline_alpha = smoothstep(0.35, 0.40, distance); // outer edge of outline
    let fill_alpha = smoothstep(0.45, 0.55, distance); // inner fill
    let color = mix(style.outline_color.rgb, style.fill_color.rgb, fill_alpha);
    return vec4f(color, outline_alpha);
    // kata:solution end
}
