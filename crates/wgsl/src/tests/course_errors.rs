//! The WGSL mistakes this course's students make most, each an edit of a course shader, with
//! the translation they read pinned in one snapshot (message, position, hints). The exact
//! assertions per translation live in `parse.rs`, `validate.rs` and `interface.rs`; this table
//! is the review copy of what the student sees.

use super::check;

const VS: &str = "struct VertexInput {\n    @location(0) position: vec3<f32>,\n    @location(1) color: vec3<f32>,\n}\n\nstruct VertexOutput {\n    @builtin(position) clip_position: vec4<f32>,\n    @location(0) color: vec3<f32>,\n}\n\n@vertex\nfn vs_main(in: VertexInput) -> VertexOutput {\n    var out: VertexOutput;\n    out.clip_position = vec4f(in.position, 1.0);\n    out.color = in.color;\n    return out;\n}\n\n@fragment\nfn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {\n    return vec4f(in.color, 1.0);\n}\n";

const CS: &str = "@group(0) @binding(0) var<storage, read_write> data: array<f32>;\n\n@compute @workgroup_size(64)\nfn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {\n    if id.x >= arrayLength(&data) { return; }\n    data[id.x] = data[id.x] * 2.0;\n}\n";

/// `(name, base shader, find, replace)`.
const MISTAKES: &[(&str, &str, &str, &str)] = &[
    (
        "u32_where_f32_is_needed",
        VS,
        "vec4f(in.color, 1.0)",
        "vec4f(in.color, 1u)",
    ),
    (
        "vec3_returned_for_vec4",
        VS,
        "return vec4f(in.color, 1.0);",
        "return in.color;",
    ),
    (
        "missing_location_on_fragment_output",
        VS,
        "-> @location(0) vec4<f32>",
        "-> vec4<f32>",
    ),
    (
        "missing_builtin_position",
        VS,
        "@builtin(position) clip_position",
        "@location(1) clip_position",
    ),
    (
        "point_size_builtin",
        VS,
        "@builtin(position) clip_position: vec4<f32>,",
        "@builtin(position) clip_position: vec4<f32>,\n    @builtin(point_size) size: f32,",
    ),
    (
        "missing_workgroup_size",
        CS,
        "@compute @workgroup_size(64)",
        "@compute",
    ),
    (
        "misspelled_builtin_function",
        VS,
        "vec4f(in.color, 1.0)",
        "vec4f(normalise(in.color), 1.0)",
    ),
    (
        "misspelled_field",
        VS,
        "out.color = in.color;",
        "out.color = in.colour;",
    ),
    (
        "missing_semicolon",
        VS,
        "var out: VertexOutput;",
        "var out: VertexOutput",
    ),
    (
        "float_literal_assigned_to_u32",
        CS,
        "data[id.x] = data[id.x] * 2.0;",
        "let i: u32 = 1.0;\n    data[id.x] = data[id.x] * 2.0;",
    ),
    (
        "two_outputs_at_one_location",
        VS,
        "@location(0) color: vec3<f32>,\n}\n\n@vertex",
        "@location(0) color: vec3<f32>,\n    @location(0) other: vec3<f32>,\n}\n\n@vertex",
    ),
    (
        "compute_index_from_vertex_builtin",
        CS,
        "@builtin(global_invocation_id)",
        "@builtin(vertex_index)",
    ),
];

#[test]
fn the_course_s_common_wgsl_mistakes_in_course_language() {
    let mut table = String::new();
    for (name, base, find, replace) in MISTAKES {
        assert!(base.contains(find), "{name}: {find:?} not in its base");
        let src = base.replacen(find, replace, 1);
        let r = check(&src);
        assert!(!r.is_ok(), "{name}: no error");
        let d = &r.diagnostics[0];
        assert!(d.original.is_some(), "{name}: naga's text is kept");
        table.push_str(&format!(
            "## {name}\n{} at {}\n{}\n\n",
            d.message,
            d.position().unwrap_or_default(),
            d.hints
                .iter()
                .map(|h| format!("  hint: {h}"))
                .collect::<Vec<_>>()
                .join("\n")
        ));
    }
    insta::assert_snapshot!("course_wgsl_mistakes", table);
}
