//! Snapshots of the feedback itself, text and JSON, with what varies run to run redacted
//! (the fixture's folder, timings, the adapter).

use crate::support::{harness, materialise};

fn settings() -> insta::Settings {
    let mut settings = insta::Settings::clone_current();
    let tmp = std::env::temp_dir().join("shader-kata-fixtures");
    settings.add_filter(&regex_escape(tmp.to_str().unwrap()), "[fixtures]");
    settings.add_filter(r"(\[fixtures\]/ex\d-[a-z_]+)(-\d+)+", "$1");
    settings.add_filter(r"-[0-9a-f]{10}/", "-[key]/");
    settings.add_filter(r"rendered on [^\n]*", "rendered on [adapter]");
    // The sandbox in force depends on the kernel (tests/course/sandbox.rs checks it).
    settings.add_filter(r"sandbox: [^\n]*", "sandbox: [sandbox]");
    // Whether cargo ran or a cached build was reused depends on which test ran first.
    settings.add_filter(
        r"(cargo build succeeded \(\d+\.\d s\)|Unchanged since it last built: reused that build)\.",
        "[build outcome].",
    );
    settings.set_snapshot_path("snapshots");
    settings.set_prepend_module_to_snapshot(false);
    settings
}

fn regex_escape(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '/' || c == '_' || c == '-' {
                c.to_string()
            } else {
                format!("\\{c}")
            }
        })
        .collect()
}

fn text_of(exercise: &str, fixture: &str) -> String {
    let (dir, _) = materialise(exercise, fixture);
    let run = harness(&[
        "check",
        exercise,
        "--submission",
        dir.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(run.code(), 1, "{}", run.explain());
    run.stdout()
}

#[test]
fn text_feedback_for_swapped_channels() {
    let text = text_of("ex2", "channels_swapped");
    settings().bind(|| insta::assert_snapshot!("ex2_channels_swapped_text", text));
}

#[test]
fn text_feedback_for_a_wgsl_syntax_error() {
    let text = text_of("ex2", "wgsl_syntax_error");
    settings().bind(|| insta::assert_snapshot!("ex2_wgsl_syntax_error_text", text));
}

#[test]
fn text_feedback_for_double_gamma() {
    let text = text_of("ex1", "double_gamma");
    settings().bind(|| insta::assert_snapshot!("ex1_double_gamma_text", text));
}

#[test]
fn json_report_for_swapped_channels() {
    let (dir, _) = materialise("ex2", "channels_swapped");
    let run = harness(&[
        "check",
        "ex2",
        "--submission",
        dir.to_str().unwrap(),
        "--format",
        "json",
        "-q",
    ]);
    assert_eq!(run.code(), 1, "{}", run.explain());
    let mut report = run.json();
    for check in report["checks"].as_array_mut().unwrap() {
        if check["name"] == "build" {
            check["message"] = "[build outcome]".into();
        }
    }
    // Measured values to 3 decimals: lavapipe's rasteriser is compiled for the CPU it runs
    // on, and a 256-bit llvmpipe on an AVX2 EPYC renders this scene a little differently from
    // the machine the snapshot was recorded on, moving SSIM in the fifth decimal (0.37961 and
    // 0.37959).
    // The verdicts and diagnoses are the same on both, and on an H100 (docs/gpu-run.md).
    settings().bind(|| {
        insta::assert_json_snapshot!("ex2_channels_swapped_json", report, {
            ".checks[].metrics[].value" => insta::dynamic_redaction(|value, _| {
                value
                    .as_f64()
                    .map(|v| ((v * 1000.0).round() / 1000.0).into())
                    .unwrap_or(value)
            }),
            ".adapter" => "[adapter]",
            ".sandbox" => "[sandbox]",
            ".timings" => "[timings]",
            ".submission" => "[submission]",
            ".checks[].artifacts[].path" => "[path]",
            ".workspace.root" => "[workspace]",
        })
    });
}

#[test]
fn text_feedback_for_a_flipped_texture() {
    let text = text_of("ex4", "v_flipped");
    settings().bind(|| insta::assert_snapshot!("ex4_v_flipped_text", text));
}

#[test]
fn text_feedback_for_a_missing_clamp() {
    let text = text_of("ex5", "no_clamp");
    settings().bind(|| insta::assert_snapshot!("ex5_no_clamp_text", text));
}

#[test]
fn text_feedback_for_a_one_sided_blur() {
    let text = text_of("ex6", "blur_one_sided");
    settings().bind(|| insta::assert_snapshot!("ex6_blur_one_sided_text", text));
}

#[test]
fn text_feedback_for_a_fixed_sdf_band() {
    let text = text_of("ex7", "fixed_band");
    settings().bind(|| insta::assert_snapshot!("ex7_fixed_band_text", text));
}

#[test]
fn text_feedback_for_swapped_outline_thresholds() {
    let text = text_of("ex7", "outline_swapped");
    settings().bind(|| insta::assert_snapshot!("ex7_outline_swapped_text", text));
}
