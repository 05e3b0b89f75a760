// Exercise 5: the particle update, one invocation per particle.

struct Particle {
    position: vec2<f32>,
    velocity: vec2<f32>,
}

@group(0) @binding(0)
var<storage, read_write> particles: array<Particle>;
@group(0) @binding(1)
var<uniform> delta_time: f32;

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    // TODO(ex5): return early when i >= arrayLength(&particles): the last workgroup runs
    // invocations past the end of the array.
    // TODO(ex5): read particles[i], add velocity * delta_time to its position, bounce off the
    // walls at -1 and 1 (negate that velocity component, clamp the coordinate), write it back.
}
