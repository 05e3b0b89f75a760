//! Interface checks on the course's solutions (no mismatch) and on edits of them, one per
//! mistake, with real naga and the real syn reading.

use super::*;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// A course file as a student sees it: without the solution markers (`crate::markers`), so
/// line numbers are those of a submission made from the solution.
fn read(path: &str) -> String {
    crate::markers::strip(&std::fs::read_to_string(format!("{ROOT}/{path}")).unwrap())
}

/// The diagnostics for `ex`'s `shader` with the solution's Rust edited by `(find, replace)`s,
/// and its WGSL by `wgsl_edits`.
fn diagnose(
    ex: &str,
    shader: &str,
    vertex: Option<&str>,
    rust_edits: &[(&str, &str)],
    wgsl_edits: &[(&str, &str)],
) -> Vec<Diagnostic> {
    let mut rust = read(&format!("solutions/{ex}/src/main.rs"));
    for (find, replace) in rust_edits {
        assert!(rust.contains(find), "{find} not in {ex}");
        rust = rust.replacen(find, replace, 1);
    }
    let mut src = read(&format!("solutions/{ex}/{shader}"));
    for (find, replace) in wgsl_edits {
        assert!(src.contains(find), "{find} not in {shader}");
        src = src.replacen(find, replace, 1);
    }
    let module = naga::front::wgsl::parse_str(&src).unwrap();
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        crate::wgsl::device_capabilities(),
    )
    .validate(&module)
    .unwrap();
    let side = RustSide::read(&[("src/main.rs".into(), rust)]);
    let file = ShaderFile {
        display: shader,
        source: &src,
        module: &module,
        info: &info,
        vertex_entry: vertex,
    };
    check(&file, &side, 1)
}

fn summary(ds: &[Diagnostic]) -> Vec<String> {
    ds.iter()
        .map(|d| format!("{}: {}", d.position().unwrap_or_default(), d.message))
        .collect()
}

#[test]
fn the_solutions_have_no_mismatch() {
    for (ex, shader, vertex) in [
        ("ex2", "shader.wgsl", Some("vs_main")),
        ("ex3", "shader.wgsl", Some("vs_main")),
        ("ex4", "shader.wgsl", Some("vs_main")),
        ("ex5", "compute.wgsl", None),
        ("ex5", "render.wgsl", Some("vs_render")),
    ] {
        let ds = diagnose(ex, shader, vertex, &[], &[]);
        assert!(ds.is_empty(), "{ex}/{shader}: {:#?}", summary(&ds));
    }
}

#[test]
fn a_u32_attribute_for_a_float_input_is_named_on_both_sides() {
    let ds = diagnose(
        "ex2",
        "shader.wgsl",
        Some("vs_main"),
        &[(
            "format: wgpu::VertexFormat::Float32x3,\n                    offset: 12,",
            "format: wgpu::VertexFormat::Uint32x3,\n                    offset: 12,",
        )],
        &[],
    );
    insta::assert_debug_snapshot!("u32_attribute_for_float_input", summary(&ds));
    assert_eq!(ds[0].hints[0], "make them agree: format: wgpu::VertexFormat::Float32x3 for `vec3<f32>` (or change the WGSL type to what the buffer holds)");
}

#[test]
fn a_missing_attribute_and_an_offset_inside_a_field() {
    let missing = diagnose(
        "ex2",
        "shader.wgsl",
        Some("vs_main"),
        &[("shader_location: 1,", "shader_location: 2,")],
        &[],
    );
    let inside = diagnose(
        "ex2",
        "shader.wgsl",
        Some("vs_main"),
        &[("offset: 12,", "offset: 8,")],
        &[],
    );
    insta::assert_debug_snapshot!("missing_attribute", summary(&missing));
    insta::assert_debug_snapshot!("offset_inside_a_field", summary(&inside));
}

#[test]
fn binding_type_visibility_and_missing_entries() {
    let ty = diagnose(
        "ex3",
        "shader.wgsl",
        Some("vs_main"),
        &[(
            "ty: wgpu::BufferBindingType::Uniform,",
            "ty: wgpu::BufferBindingType::Storage { read_only: true },",
        )],
        &[],
    );
    let visibility = diagnose(
        "ex3",
        "shader.wgsl",
        Some("vs_main"),
        &[(
            "visibility: wgpu::ShaderStages::VERTEX,",
            "visibility: wgpu::ShaderStages::FRAGMENT,",
        )],
        &[],
    );
    let missing = diagnose(
        "ex4",
        "shader.wgsl",
        Some("vs_main"),
        &[],
        &[("@group(0) @binding(1)", "@group(0) @binding(2)")],
    );
    insta::assert_debug_snapshot!("binding_type", summary(&ty));
    insta::assert_debug_snapshot!("binding_visibility", summary(&visibility));
    insta::assert_debug_snapshot!("binding_missing", summary(&missing));
}

#[test]
fn a_literal_stride_is_checked_against_the_vertex_struct_s_size() {
    let size_of = "array_stride: std::mem::size_of::<Vertex>() as u64,";
    // ex4's Vertex is [f32; 3] and [f32; 2]: 20 bytes, named by `const VERTICES: &[Vertex]`.
    let wrong = diagnose(
        "ex4",
        "shader.wgsl",
        Some("vs_main"),
        &[(size_of, "array_stride: 24,")],
        &[],
    );
    assert_eq!(
        summary(&wrong),
        ["src/main.rs:24: array_stride: 24, but a `Vertex` is 20 bytes"]
    );
    assert!(wrong[0].hints[0].contains("std::mem::size_of::<Vertex>() as u64"));
    let right = diagnose(
        "ex4",
        "shader.wgsl",
        Some("vs_main"),
        &[(size_of, "array_stride: 20,")],
        &[],
    );
    assert!(right.is_empty(), "{:#?}", summary(&right));
    // A field of a type the reading does not know (a glam vector): the size is not sure, so
    // nothing is said, as for a computed stride.
    let unknown = diagnose(
        "ex4",
        "shader.wgsl",
        Some("vs_main"),
        &[
            (size_of, "array_stride: 24,"),
            ("uv: [f32; 2],", "uv: glam::Vec2,"),
        ],
        &[],
    );
    assert!(unknown.is_empty(), "{:#?}", summary(&unknown));
}

#[test]
fn struct_sizes_follow_repr_c_alignment() {
    let side = RustSide::read(&[(
        "src/main.rs".into(),
        "#[repr(C)] struct A { a: u8, b: f32, c: u16 }
         #[repr(C)] struct B { a: A, d: [u16; 3] }
         struct NotC { a: f32, b: f32 }
         #[repr(C, align(16))] struct Aligned { a: f32 }"
            .into(),
    )]);
    assert_eq!(side.sizes["A"].size, 12);
    assert_eq!(side.structs["A"][1], ("b".to_string(), 4, 4));
    assert_eq!(side.sizes["B"].size, 20);
    assert!(!side.sizes.contains_key("NotC"));
    assert!(!side.sizes.contains_key("Aligned"));
}
