// The framework's readback of a student's storage buffer: copies it word by word into a buffer
// the framework owns. The course creates its particle buffer with STORAGE | VERTEX only (no
// COPY_SRC), and a compute pass may read any STORAGE buffer, so this needs nothing extra from
// the student.

@group(0) @binding(0) var<storage, read> source: array<u32>;
@group(0) @binding(1) var<storage, read_write> destination: array<u32>;

@compute @workgroup_size(256)
fn copy_words(@builtin(global_invocation_id) id: vec3<u32>) {
    // Large buffers dispatch in two dimensions (65,535 groups per dimension at most).
    let i = id.x + id.y * 65535u * 256u;
    if i < arrayLength(&destination) {
        destination[i] = source[i];
    }
}
