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
    // kata:solution begin
    let brightness = dot(color.rgb, vec3f(0.2126, 0.7152, 0.0722));
    if brightness > 0.8 {
        return color;
    }
    return vec4f(0.0, 0.0, 0.0, 1.0);
    // kata:solution end
}

// Stage 2, horizontal half: the course's 5-tap Gaussian weights, mirrored (9 taps in all).
@fragment
fn blur_horizontal(in: FullscreenInput) -> @location(0) vec4<f32> {
    // kata:solution begin
    let texel_size = 1.0 / f32(textureDimensions(source).x);
    var result = vec4f(0.0);
    let weights = array<f32, 5>(0.227, 0.194, 0.122, 0.054, 0.016);
    let offsets = array<f32, 5>(0.0, 1.0, 2.0, 3.0, 4.0);
    for (var i = 0u; i < 5u; i = i + 1u) {
        let offset = vec2f(offsets[i] * texel_size, 0.0);
        result += textureSample(source, samp, in.uv + offset) * weights[i];
        if i > 0u {
            result += textureSample(source, samp, in.uv - offset) * weights[i];
        }
    }
    return result;
    // kata:solution end
}

// Stage 2, vertical half: the same weights along y, with the texel size of the height.
@fragment
fn blur_vertical(in: FullscreenInput) -> @location(0) vec4<f32> {
    // kata:solution begin
    let texel_size = 1.0 / f32(textureDimensions(source).y);
    var result = vec4f(0.0);
    let weights = array<f32, 5>(0.227, 0.194, 0.122, 0.054, 0.016);
    let offsets = array<f32, 5>(0.0, 1.0, 2.0, 3.0, 4.0);
    for (var i = 0u; i < 5u; i = i + 1u) {
        let offset = vec2f(0.0, offsets[i] * texel_size);
        result += textureSample(source, samp, in.uv + offset) * weights[i];
        if i > 0u {
            result += textureSample(source, samp, in.uv - offset) * weights[i];
        }
    }
    return result;
    // kata:solution end
}

// Stage 3: the blurred bright areas added back onto the scene.
@fragment
fn composite(in: FullscreenInput) -> @location(0) vec4<f32> {
    let scene = textureSample(scene_texture, samp, in.uv);
    // kata:solution begin
    let bloom = textureSample(bloom_texture, samp, in.uv);
    return scene + bloom * bloom_intensity;
    // kata:solution end
}

// Bonus: a vignette darkens the edges of the screen: full brightness within 0.2 of the centre
// (in uv), fading to black at 0.6.
@fragment
fn vignette(in: FullscreenInput) -> @location(0) vec4<f32> {
    // kata:solution begin
    let color = textureSample(source, samp, in.uv);
    let fade = 1.0 - smoothstep(0.2, 0.6, distance(in.uv, vec2f(0.5)));
    return vec4f(color.rgb * fade, color.a);
    // kata:solution end
}
