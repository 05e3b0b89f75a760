// Exercise 6 (course section 16): bloom as full-screen passes. The framework draws the scene
// into `scene_texture`, then runs these fragment shaders in the order a scene declares
// (threshold -> blur_horizontal -> blur_vertical -> composite for the bloom), each drawing a
// full-screen triangle that samples the pass before through `source` (also bound as
// `bloom_texture`, composite's name for it).
//
// In the stub as shipped, every pass returns its input unchanged: the grader runs them and says
// what each one is missing. Grade with `cargo run -p harness -- check ex6`.

struct FullscreenInput {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@group(0) @binding(0) var scene_texture: texture_2d<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var source: texture_2d<f32>;
@group(0) @binding(3) var bloom_texture: texture_2d<f32>;
@group(0) @binding(4) var<uniform> bloom_intensity: f32;

// Stage 1: keep only the pixels brighter than 0.8 in perceptual luminance.
@fragment
fn threshold(in: FullscreenInput) -> @location(0) vec4<f32> {
    let color = textureSample(scene_texture, samp, in.uv);
    // TODO(ex6): compute the brightness as dot(color.rgb, vec3f(0.2126, 0.7152, 0.0722)) and
    // return the colour only when it is above 0.8; return opaque black otherwise.
    return color;
}

// Stage 2, horizontal half: the course's 5-tap Gaussian weights, mirrored (9 taps in all).
@fragment
fn blur_horizontal(in: FullscreenInput) -> @location(0) vec4<f32> {
    // TODO(ex6): sum textureSample(source, samp, in.uv + offset) * weights[i] for the course's
    // weights (0.227, 0.194, 0.122, 0.054, 0.016) at offsets of 0..4 texels along x
    // (texel_size = 1.0 / f32(textureDimensions(source).x)), and for every tap but the centre
    // the mirrored sample at in.uv - offset too.
    return textureSample(source, samp, in.uv);
}

// Stage 2, vertical half: the same weights along y, with the texel size of the height.
@fragment
fn blur_vertical(in: FullscreenInput) -> @location(0) vec4<f32> {
    // TODO(ex6): blur_horizontal along y, with the texel size of the texture's height.
    return textureSample(source, samp, in.uv);
}

// Stage 3: the blurred bright areas added back onto the scene.
@fragment
fn composite(in: FullscreenInput) -> @location(0) vec4<f32> {
    let scene = textureSample(scene_texture, samp, in.uv);
    // TODO(ex6): sample bloom_texture and return scene + bloom * bloom_intensity.
    return scene;
}

// Bonus: a vignette darkens the edges of the screen: full brightness within 0.2 of the centre
// (in uv), fading to black at 0.6.
@fragment
fn vignette(in: FullscreenInput) -> @location(0) vec4<f32> {
    // TODO(ex6): the bonus vignette: multiply the colour of `source` by
    // 1.0 - smoothstep(0.2, 0.6, distance(in.uv, vec2f(0.5))), keeping its alpha.
    return textureSample(source, samp, in.uv);
}
