// Exercise 5: the particle update, one invocation per particle.

struct Particle {
    position: vec2<f32>,
    velocity: vec2<f32>,
}

// kata:solution begin
// The bonus scenes' effects (all zero in the course's own scenes).
struct Effects {
    gravity: f32,
    drag: f32,
    attractor: vec2<f32>,
    attractor_strength: f32,
}

// kata:solution end
@group(0) @binding(0)
var<storage, read_write> particles: array<Particle>;
@group(0) @binding(1)
var<uniform> delta_time: f32;
// kata:solution begin
@group(0) @binding(2)
var<uniform> effects: Effects;
// kata:solution end

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    // kata:solution begin
    // 10,000 particles dispatch 157 groups of 64: the last 48 invocations have no particle.
    if i >= arrayLength(&particles) {
        return;
    }
    var p = particles[i];
    // Velocity effects first (bonus scenes): gravity, drag, attractor.
    p.velocity.y = p.velocity.y - effects.gravity * delta_time;
    p.velocity = p.velocity - p.velocity * (effects.drag * delta_time);
    let to_attractor = effects.attractor - p.position;
    let distance = length(to_attractor);
    if effects.attractor_strength != 0.0 && distance > 0.0 {
        p.velocity = p.velocity + to_attractor / distance * (effects.attractor_strength * delta_time);
    }
    // Update position
    p.position = p.position + p.velocity * delta_time;
    // Bounce off edges
    if p.position.x < -1.0 || p.position.x > 1.0 {
        p.velocity.x = -p.velocity.x;
        p.position.x = clamp(p.position.x, -1.0, 1.0);
    }
    if p.position.y < -1.0 || p.position.y > 1.0 {
        p.velocity.y = -p.velocity.y;
        p.position.y = clamp(p.position.y, -1.0, 1.0);
    }
    particles[i] = p;
    // kata:solution end
}
