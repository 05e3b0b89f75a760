// The scene Exercise 6 post-processes, drawn by the framework into a texture before the
// student's passes run. Every shape tests something:
// - a white disc and a warm yellow one are brighter than the 0.8 luminance threshold (the
//   yellow one only by perceptual luminance: its plain average is 0.72, so a threshold on
//   (r + g + b) / 3 drops it);
// - a red disc (luminance 0.35, but a red channel of 0.9, so a threshold on the largest channel
//   keeps it) and a grey bar (luminance 0.7) are darker, and must not glow;
// - a thin vertical and a thin horizontal bright line show which way a blur spreads, and a small
//   bright square shows whether it spreads to both sides.
// Edges are hard (no anti-aliasing), so every adapter draws the same pixels.

struct SceneUniforms {
    // Target size in pixels.
    resolution: vec2<f32>,
};

@group(0) @binding(0) var<uniform> scene: SceneUniforms;

struct FullscreenInput {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

fn disc(p: vec2<f32>, centre: vec2<f32>, radius: f32) -> bool {
    return distance(p, centre) < radius;
}

@fragment
fn fs_scene(in: FullscreenInput) -> @location(0) vec4<f32> {
    // Pixel coordinates, and coordinates in units of the target's height (so discs stay round).
    let px = in.position.xy;
    let p = px / scene.resolution.y;
    let aspect = scene.resolution.x / scene.resolution.y;
    var colour = vec3<f32>(0.02, 0.03, 0.08);
    if disc(p, vec2<f32>(0.28 * aspect, 0.35), 0.10) {
        colour = vec3<f32>(1.0, 1.0, 1.0);
    }
    if disc(p, vec2<f32>(0.62 * aspect, 0.30), 0.07) {
        colour = vec3<f32>(1.0, 0.85, 0.3);
    }
    if disc(p, vec2<f32>(0.45 * aspect, 0.68), 0.11) {
        colour = vec3<f32>(0.9, 0.2, 0.2);
    }
    if p.x > 0.08 * aspect && p.x < 0.30 * aspect && p.y > 0.72 && p.y < 0.80 {
        colour = vec3<f32>(0.7, 0.7, 0.7);
    }
    // Two-pixel-wide lines, placed on whole pixels.
    let line_x = floor(0.86 * scene.resolution.x);
    if px.x >= line_x && px.x < line_x + 2.0 && p.y > 0.12 && p.y < 0.88 {
        colour = vec3<f32>(1.0, 1.0, 1.0);
    }
    let line_y = floor(0.90 * scene.resolution.y);
    if px.y >= line_y && px.y < line_y + 2.0 && p.x > 0.35 * aspect && p.x < 0.75 * aspect {
        colour = vec3<f32>(0.9, 0.95, 1.0);
    }
    // A 4x4 square of pure white, on whole pixels.
    let square = floor(vec2<f32>(0.75 * scene.resolution.x, 0.62 * scene.resolution.y));
    if all(px >= square) && all(px < square + vec2<f32>(4.0)) {
        colour = vec3<f32>(1.0, 1.0, 1.0);
    }
    return vec4<f32>(colour, 1.0);
}
