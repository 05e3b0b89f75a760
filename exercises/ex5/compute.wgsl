// Exercise 5: the particle update, one invocation per particle.

struct Particle {
    position: vec2<f32>,
    velocity: vec2<f32>,
}

// Bonus scenes (gravity, drag, attractor: extra points, not needed to pass) bind their
// parameters as a uniform at @group(0) @binding(2), all zero in the course's own scenes:
//   struct Effects { gravity: f32, drag: f32, attractor: vec2<f32>, attractor_strength: f32 }
// Apply them before the position update, in this order (`cargo run -p harness -- hint ex5`
// shows the formulas too):
//   p.velocity.y = p.velocity.y - effects.gravity * delta_time;
//   p.velocity = p.velocity - p.velocity * (effects.drag * delta_time);
//   let to_attractor = effects.attractor - p.position;
//   let distance = length(to_attractor);
//   if effects.attractor_strength != 0.0 && distance > 0.0 {
//       p.velocity = p.velocity + to_attractor / distance * (effects.attractor_strength * delta_time);
//   }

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
