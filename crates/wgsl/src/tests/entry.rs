//! `check_entry_points`: required entry points that are missing, misnamed or of the wrong stage.

use naga::ShaderStage::{Compute, Fragment, Vertex};

use super::super::{check_entry_points, EntryPointSpec};
use super::{check, PATH};
use kata_diagnostic::Diagnostic;

fn required() -> Vec<EntryPointSpec> {
    vec![
        EntryPointSpec::new("vs_main", Vertex),
        EntryPointSpec::new("fs_main", Fragment),
    ]
}

fn entry_diags(src: &str, req: &[EntryPointSpec]) -> Vec<Diagnostic> {
    let r = check(src);
    assert!(r.diagnostics.is_empty(), "{:#?}", r.diagnostics);
    check_entry_points(PATH, src, r.module.as_ref().unwrap(), req)
}

const FS: &str = "@fragment\nfn fs_main() -> @location(0) vec4<f32> { return vec4f(1.0); }\n";

#[test]
fn all_present_means_no_diagnostics() {
    let src = format!(
        "@vertex\nfn vs_main() -> @builtin(position) vec4<f32> {{ return vec4f(0.0); }}\n{FS}"
    );
    assert!(entry_diags(&src, &required()).is_empty());
}

#[test]
fn misnamed_entry_point_is_found_at_its_line() {
    let src = format!(
        "{FS}@vertex\nfn vsmain() -> @builtin(position) vec4<f32> {{ return vec4f(0.0); }}\n"
    );
    let ds = entry_diags(&src, &required());
    assert_eq!(ds.len(), 1, "{ds:#?}");
    let d = &ds[0];
    assert_eq!(d.message, "found `vsmain`, the exercise expects `vs_main`");
    assert_eq!(d.position().unwrap(), format!("{PATH}:4:4"));
    assert_eq!(d.hints, ["rename `fn vsmain` to `fn vs_main`: the Rust code asks for the entry point by this name"]);
    assert!(d.rendered.contains("expected `vs_main`"), "{}", d.rendered);
}

#[test]
fn case_difference_counts_as_a_near_name() {
    let src = format!("{FS}@vertex\nfn VS_Main_Shader() -> @builtin(position) vec4<f32> {{ return vec4f(0.0); }}\n");
    // Not near by spelling, but the only unclaimed vertex entry point: still named.
    let d = &entry_diags(&src, &required())[0];
    assert_eq!(
        d.message,
        "found `VS_Main_Shader`, the exercise expects `vs_main`"
    );
    let src = format!(
        "{FS}@vertex\nfn VS_MAIN() -> @builtin(position) vec4<f32> {{ return vec4f(0.0); }}\n"
    );
    let d = &entry_diags(&src, &required())[0];
    assert_eq!(d.message, "found `VS_MAIN`, the exercise expects `vs_main`");
}

#[test]
fn a_required_name_is_not_taken_for_a_typo_of_another() {
    // `fs_main` is one edit from `vs_main`, but it is required itself.
    let ds = entry_diags(FS, &required());
    assert_eq!(ds.len(), 1);
    assert_eq!(ds[0].message, format!("no `@vertex fn vs_main` in {PATH}"));
    assert_eq!(ds[0].position().unwrap(), PATH);
    assert!(
        ds[0].hints[0].contains("@vertex\nfn vs_main(in: VertexInput) -> VertexOutput {"),
        "{:#?}",
        ds[0].hints
    );
}

#[test]
fn wrong_stage_is_named() {
    let src = "@fragment\nfn vs_main() -> @location(0) vec4<f32> { return vec4f(0.0); }\n";
    let ds = entry_diags(src, &[EntryPointSpec::new("vs_main", Vertex)]);
    let d = &ds[0];
    assert_eq!(d.message, "`vs_main` is marked `@fragment`, but the exercise expects it to be a vertex entry point (`@vertex fn vs_main`)");
    assert_eq!(d.position().unwrap(), format!("{PATH}:2:4"));
    assert_eq!(
        d.hints,
        ["replace `@fragment` with `@vertex` above `fn vs_main`"]
    );
}

#[test]
fn a_plain_function_with_the_right_name_lacks_its_attribute() {
    let src = "@group(0) @binding(0) var<storage, read_write> data: array<f32>;\nfn cs_main() { data[0] = 1.0; }\n";
    let ds = entry_diags(src, &[EntryPointSpec::new("cs_main", Compute)]);
    assert_eq!(
        ds[0].message,
        "`fn cs_main` is not marked `@compute`, so it is not an entry point"
    );
    assert_eq!(ds[0].position().unwrap(), format!("{PATH}:2:4"));
}

#[test]
fn a_near_named_plain_function_gets_both_hints() {
    let src = "fn cs_mian() {}\n";
    let ds = entry_diags(src, &[EntryPointSpec::new("cs_main", Compute)]);
    assert_eq!(
        ds[0].message,
        "found `cs_mian`, the exercise expects `cs_main`"
    );
    assert_eq!(ds[0].hints[1], "and mark it `@compute`");
}

#[test]
fn missing_compute_entry_point_shows_the_signature() {
    let ds = entry_diags(FS, &[EntryPointSpec::new("cs_main", Compute)]);
    assert_eq!(ds[0].message, format!("no `@compute fn cs_main` in {PATH}"));
    assert!(ds[0].hints[0].ends_with(
        "@compute @workgroup_size(64)\nfn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {"
    ));
}

#[test]
fn functions_named_in_comments_are_not_found() {
    let src = format!("// fn vs_mainn() is what you write here\n{FS}");
    let ds = entry_diags(&src, &required());
    assert_eq!(ds[0].message, format!("no `@vertex fn vs_main` in {PATH}"));
}

#[test]
fn the_only_fragment_entry_point_under_another_name_is_named() {
    // The course fixture `ex2/missing_entry_point`: `fs_main` renamed `frag_main` (3 edits).
    let src = "@vertex\nfn vs_main() -> @builtin(position) vec4<f32> { return vec4f(0.0); }\n@fragment\nfn frag_main() -> @location(0) vec4<f32> { return vec4f(1.0); }\n";
    let ds = entry_diags(src, &required());
    assert_eq!(ds.len(), 1);
    assert_eq!(
        ds[0].message,
        "found `frag_main`, the exercise expects `fs_main`"
    );
    assert_eq!(ds[0].position().unwrap(), format!("{PATH}:4:4"));
}
