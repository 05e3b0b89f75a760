//! Tests of the WGSL step over whole shaders: every translation with its exact input, the
//! course's own shaders, and files that are not WGSL at all.

mod course_errors;
mod entry;
mod interface;
mod parse;
mod validate;

use super::guard::guarded;
use super::{check_wgsl, device_capabilities, WgslCheck};
use kata_diagnostic::{Diagnostic, Severity};

pub(super) const PATH: &str = "exercises/ex2/shader.wgsl";

pub(super) fn check(src: &str) -> WgslCheck {
    check_wgsl(PATH, src.as_bytes())
}

/// The single diagnostic a shader produces.
pub(super) fn only(src: &str) -> Diagnostic {
    let r = check(src);
    assert_eq!(r.diagnostics.len(), 1, "{:#?}", r.diagnostics);
    r.diagnostics.into_iter().next().unwrap()
}

/// Asserts message, position (`line:column`) and that some hint contains `hint`.
#[track_caller]
pub(super) fn assert_diag(d: &Diagnostic, message: &str, at: &str, hint: &str) {
    assert_eq!(d.message, message, "{d:#?}");
    assert_eq!(d.position().unwrap(), format!("{PATH}:{at}"), "{d:#?}");
    assert!(
        d.hints.iter().any(|h| h.contains(hint)),
        "no hint containing {hint:?} in {:#?}",
        d.hints
    );
    assert_eq!(d.severity, Severity::Error);
    assert!(
        d.rendered.starts_with(&format!("error: {message}\n")),
        "{}",
        d.rendered
    );
    assert!(
        d.rendered.contains(&format!("┌─ {PATH}:{at}")),
        "{}",
        d.rendered
    );
}

/// Asserts that naga's own text is kept in `original`.
#[track_caller]
pub(super) fn assert_original(d: &Diagnostic, naga_says: &str) {
    let original = d.original.as_deref().unwrap_or("");
    assert!(original.contains(naga_says), "{original}");
}

// The course's shaders, exactly as printed (the course text has lost its indentation).

const COURSE_EX2: &str = "// Vertex input: position and colour from the vertex buffer
struct VertexInput {
@location(0) position: vec3<f32>,
@location(1) color: vec3<f32>,
}
// Output from vertex shader, input to fragment shader
struct VertexOutput {
@builtin(position) clip_position: vec4<f32>,
@location(0) color: vec3<f32>,
}
@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
var out: VertexOutput;
out.clip_position = vec4f(in.position, 1.0);
out.color = in.color;
return out;
}
@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
return vec4f(in.color, 1.0);
}
";

const COURSE_EX3: &str = "struct VertexInput {
@location(0) position: vec3<f32>,
@location(1) color: vec3<f32>,
}
struct VertexOutput {
@builtin(position) clip_position: vec4<f32>,
@location(0) color: vec3<f32>,
}
// A uniform buffer containing the elapsed time
@group(0) @binding(0)
var<uniform> time: f32;
@vertex
fn vs_main(in: VertexInput) -> VertexOutput {
// Rotate the vertex around the Z axis
let angle = time;
let cos_a = cos(angle);
let sin_a = sin(angle);
let rotated = vec3f(
in.position.x * cos_a - in.position.y * sin_a,
in.position.x * sin_a + in.position.y * cos_a,
in.position.z,
);
var out: VertexOutput;
out.clip_position = vec4f(rotated, 1.0);
out.color = in.color;
return out;
}
@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
return vec4f(in.color, 1.0);
}
";

pub(super) const COURSE_EX5_COMPUTE: &str = "struct Particle {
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
if i >= arrayLength(&particles) {
return;
}
var p = particles[i];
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
}
";

/// Exercise 5's render shader as printed, with the `Particle` struct it uses put in front.
pub(super) const COURSE_EX5_RENDER: &str = "struct Particle {
position: vec2<f32>,
velocity: vec2<f32>,
}
struct RenderOutput {
@builtin(position) pos: vec4<f32>,
@builtin(point_size) size: f32,
}
// We read the same particle buffer as a storage buffer for rendering
@group(0) @binding(0)
var<storage, read> render_particles: array<Particle>;
@vertex
fn vs_render(@builtin(vertex_index) vi: u32) -> RenderOutput {
var out: RenderOutput;
let p = render_particles[vi];
out.pos = vec4f(p.position, 0.0, 1.0);
out.size = 2.0;
return out;
}
@fragment
fn fs_render() -> @location(0) vec4<f32> {
return vec4f(0.2, 0.8, 0.4, 1.0); // green particles
}
";

#[test]
fn course_exercise_2_and_3_shaders_validate_cleanly() {
    for src in [COURSE_EX2, COURSE_EX3] {
        let r = check(src);
        assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
        assert!(r.is_ok());
        let module = r.module.expect("module");
        assert!(r.info.is_some());
        let names: Vec<_> = module
            .entry_points
            .iter()
            .map(|e| e.name.as_str())
            .collect();
        assert_eq!(names, ["vs_main", "fs_main"]);
    }
}

#[test]
fn course_exercise_5_compute_shader_validates_cleanly() {
    let r = check(COURSE_EX5_COMPUTE);
    assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
}

#[test]
fn course_exercise_5_render_shader_gets_the_point_size_explanation() {
    let d = only(COURSE_EX5_RENDER);
    assert_diag(
        &d,
        "`@builtin(point_size)` does not exist in WGSL: WebGPU always draws points 1 pixel wide, so a shader cannot set a point size",
        "7:10",
        "small quad",
    );
    assert!(d.hints[0].contains("PointList"), "{:#?}", d.hints);
    assert_original(&d, "unknown builtin: `point_size`");
}

#[test]
fn empty_and_whitespace_files_say_they_are_empty() {
    for src in ["", "   \n\t\r\n"] {
        let r = check(src);
        assert_eq!(r.diagnostics.len(), 1);
        let d = &r.diagnostics[0];
        assert_eq!(
            d.message,
            format!("{PATH} is empty: there is no WGSL code to check")
        );
        assert_eq!(d.position().unwrap(), PATH);
        assert!(r.module.is_none());
    }
}

#[test]
fn a_file_of_only_comments_is_reported_as_such() {
    let d = only("// TODO(ex2): write the shader\n/* later */\n");
    assert_eq!(
        d.message,
        format!("{PATH} contains only comments: there is no WGSL code to check")
    );
}

#[test]
fn non_utf8_names_the_first_bad_byte_and_its_line() {
    let mut bytes = b"@fragment\nfn fs_main() -> @location(0) vec4<f32> {\n  // caf".to_vec();
    let at = bytes.len();
    bytes.extend_from_slice(&[0xe9, b'\n', b'}', b'\n']); // Latin-1 'é'
    let r = check_wgsl(PATH, &bytes);
    assert_eq!(r.diagnostics.len(), 1);
    let d = &r.diagnostics[0];
    assert_eq!(
        d.message,
        format!("the file is not valid UTF-8: byte {at} (line 3, column 9), 0xe9, is not part of a valid UTF-8 character")
    );
    assert_eq!(d.position().unwrap(), format!("{PATH}:3:9"));
    assert!(
        d.hints[0].starts_with("save the file as UTF-8"),
        "{:#?}",
        d.hints
    );
    assert!(r.module.is_none());
}

#[test]
fn utf16_files_are_named_as_such() {
    let bytes: Vec<u8> = [0xff, 0xfe]
        .into_iter()
        .chain("fn f() {}".bytes().flat_map(|b| [b, 0]))
        .collect();
    let d = &check_wgsl(PATH, &bytes).diagnostics[0];
    assert_eq!(
        d.message,
        "the file is saved as UTF-16; WGSL files must be UTF-8"
    );
    assert_eq!(d.position().unwrap(), format!("{PATH}:1:1"));
}

#[test]
fn binary_files_do_not_crash() {
    let png = [
        0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 0x0d,
    ];
    let d = &check_wgsl(PATH, &png).diagnostics[0];
    assert!(
        d.message
            .starts_with("the file is not valid UTF-8: byte 0 (line 1, column 1)"),
        "{}",
        d.message
    );
    // Valid UTF-8 that is not WGSL: a parse error, not a crash.
    let d = only("\u{0}\u{1}binary\u{7f}");
    assert_eq!(d.severity, Severity::Error);
}

#[test]
fn a_byte_order_mark_is_reported_and_the_rest_still_checked() {
    let src = "\u{feff}@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(1.0); }\n";
    let r = check(src);
    assert_eq!(r.diagnostics.len(), 1, "{:#?}", r.diagnostics);
    assert_eq!(
        r.diagnostics[0].message,
        "the file starts with a byte-order mark (BOM), which WGSL does not allow"
    );
    assert!(r.module.is_some() && r.info.is_some());
    // Columns are counted as editors show them, without the invisible mark.
    let r = check("\u{feff}fn f() -> f32 { return 1u; }");
    assert_eq!(r.diagnostics[1].position().unwrap(), format!("{PATH}:1:17"));
}

#[test]
fn a_panic_in_naga_becomes_a_diagnostic() {
    let crash = guarded(PATH, || {
        panic!("index out of bounds: the len is 3 but the index is 7")
    })
    .unwrap_err();
    assert_eq!(crash.message, "the WGSL validator crashed on this file; this is a bug in naga, not necessarily in your shader");
    assert_eq!(
        crash.original.as_deref(),
        Some("index out of bounds: the len is 3 but the index is 7")
    );
    assert_eq!(crash.position().unwrap(), PATH);
    let crash = guarded(PATH, || panic!("{} {}", "formatted", 1)).unwrap_err();
    assert_eq!(crash.original.as_deref(), Some("formatted 1"));
}

#[test]
fn capabilities_are_those_of_a_default_wgpu_24_device() {
    use naga::valid::Capabilities as C;
    let caps = device_capabilities();
    assert_eq!(caps, C::MULTISAMPLED_SHADING | C::CUBE_ARRAY_TEXTURES);
    assert!(!caps.contains(C::FLOAT64) && !caps.contains(C::PUSH_CONSTANT));
}

#[test]
fn diagnostics_carry_naga_text_without_colour() {
    let d = only("fn f() -> f32 { return 1u; }");
    assert_eq!(
        d.message,
        "function `f` must return an `f32`, but this `return` gives a `u32`"
    );
    assert_eq!(d.hints, ["return an `f32`: `return 1.0;`"]);
    let original = d.original.as_deref().unwrap();
    assert!(!original.contains('\u{1b}') && !d.rendered.contains('\u{1b}'));
    assert!(original.contains(PATH), "{original}");
}

#[test]
fn deep_nesting_runs_on_a_big_stack_and_absurd_nesting_is_refused() {
    // 900 levels overflow the default 8 MiB stack in a debug build; naga's thread has room.
    let deep = format!(
        "fn f() -> f32 {{ return {}1.0{}; }}",
        "(".repeat(900),
        ")".repeat(900)
    );
    assert!(check(&deep).diagnostics.is_empty());
    let chain = format!("fn f() -> f32 {{ return 1.0{}; }}", " + 1.0".repeat(2000));
    assert!(check(&chain).diagnostics.is_empty());
    let absurd = format!(
        "fn f() -> f32 {{ return {}1.0{}; }}",
        "(".repeat(5000),
        ")".repeat(5000)
    );
    let d = only(&absurd);
    assert_eq!(
        d.message,
        "brackets are nested more than 1000 deep here; the validator cannot check a file like this"
    );
    assert_eq!(d.position().unwrap(), format!("{PATH}:1:1023"));
    let long = format!("fn f() -> f32 {{ return 1.0{}; }}", " + 1.0".repeat(9000));
    assert!(only(&long)
        .message
        .starts_with("this statement is longer than 16384 tokens"));
}
