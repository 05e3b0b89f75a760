// Exercise 5: each particle drawn as a 1-pixel point. WGSL has no @builtin(point_size) (the
// course's snippet is not valid WGSL): point primitives are always one pixel wide.

@vertex
fn vs_render(@location(0) position: vec2<f32>) -> @builtin(position) vec4<f32> {
    // kata:solution begin
    return vec4f(position, 0.0, 1.0);
    // kata:solution end
}

@fragment
fn fs_render() -> @location(0) vec4<f32> {
    return vec4f(0.2, 0.8, 0.4, 1.0); // green particles
}
