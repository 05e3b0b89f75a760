//! Hand-made reports for the format tests: each shape a format must handle, without running the
//! grader (no Vulkan, no cargo), so the tests are fast and exact.

use crate::report::{Artifact, CheckResult, Diagnosis, GradeReport, Timings};
use kata_diagnostic::Diagnostic;
use kata_protocol::AdapterReport;

/// XML- and JSON-special text: markup, entities, both quotes and a CDATA end.
pub const SPECIAL: &str = "<tag attr=\"v\"> & 'quoted' ]]>";

fn adapter() -> AdapterReport {
    AdapterReport {
        name: "llvmpipe (LLVM 15.0.6, 256 bits)".to_string(),
        driver: "llvmpipe".to_string(),
        driver_info: "Mesa 22.3.6 (LLVM 15.0.6)".to_string(),
        backend: "Vulkan".to_string(),
        device_type: "Cpu".to_string(),
    }
}

fn timings(build_ms: u64, run_ms: u64, total_ms: u64) -> Timings {
    Timings {
        build_ms,
        run_ms,
        total_ms,
    }
}

/// ex2, every check passed: two gates and one 10-point scene.
pub fn passing() -> GradeReport {
    GradeReport::new(
        "ex2",
        "Draw a coloured triangle",
        "exercises/ex2".to_string(),
        Some(adapter()),
        vec![
            CheckResult::new("files", "The exercise's files are there", 0.0)
                .pass("Found src/main.rs and shader.wgsl in exercises/ex2."),
            CheckResult::new("build", "Rust builds", 0.0).pass("Built in 1.2 s."),
            CheckResult::new("scene:triangle", "scene triangle (256x256)", 10.0)
                .pass("Matches the reference: SSIM 0.9991 over the drawn area, needs 0.95.")
                .metric("ssim", 0.9991)
                .metric("ssim_threshold", 0.95),
        ],
        timings(1200, 250, 1500),
    )
}

/// ex3 with a bit of everything: invalid WGSL (a located diagnostic with a hint, a drawn one
/// with the tool's text), a failed scene with a diagnosis, metrics and images, a skipped scene.
pub fn failing() -> GradeReport {
    let mut wgsl = CheckResult::new("wgsl:shader.wgsl", "shader.wgsl is valid WGSL", 0.0)
        .fail("naga found 2 problems in shader.wgsl.");
    wgsl.diagnostics.push(
        Diagnostic::error("unknown type `vec5`")
            .at("shader.wgsl", Some(3), Some(9))
            .with_hint("Did you mean `vec4`?"),
    );
    let mut drawn = Diagnostic::error("expected `;` after this statement")
        .at("shader.wgsl", Some(7), Some(2))
        .with_hint("End the statement with `;`.");
    drawn.rendered = "error: expected `;` after this statement\n  ┌─ shader.wgsl:7:2\n  │\n7 │ }\n  │  ^ expected `;`\n"
        .to_string();
    drawn.original = Some("expected ';', found '}'".to_string());
    wgsl.diagnostics.push(drawn);

    let mut t0 = CheckResult::new("scene:t0", "scene t0 (256x256), t = 0 s", 5.0)
        .fail("Differs from the reference: SSIM 0.4100 over the drawn area, needs 0.95.")
        .diagnose(Diagnosis::IgnoresTime)
        .hint("Read the time uniform in vs_main and rotate by it.")
        .metric("ssim", 0.41)
        .metric("ssim_threshold", 0.95);
    for kind in ["actual", "expected", "difference"] {
        t0.artifacts.push(Artifact {
            kind: kind.to_string(),
            path: format!("target/kata/out/ex3/t0-{kind}.png"),
        });
    }
    GradeReport::new(
        "ex3",
        "Animate the triangle",
        "tests/fixtures/ex3/demo".to_string(),
        Some(adapter()),
        vec![
            CheckResult::new("files", "The exercise's files are there", 0.0)
                .pass("Found src/main.rs and shader.wgsl."),
            wgsl,
            CheckResult::new("build", "Rust builds", 0.0).pass("Built in 0.4 s."),
            t0,
            CheckResult::new("scene:t1", "scene t1 (256x256), t = 1 s", 5.0)
                .skip("Not run: shader.wgsl is not valid WGSL."),
        ],
        timings(400, 200, 700),
    )
}

/// [`passing`] plus a failed hidden-variant scene.
pub fn with_hidden() -> GradeReport {
    let mut report = passing();
    let mut hidden = CheckResult::new("scene:hidden-1", "scene variant 1 (256x256)", 5.0)
        .fail("Differs from the reference: SSIM 0.2000 over the drawn area, needs 0.95.");
    hidden.hidden = true;
    report.checks.push(hidden);
    rebuild(report)
}

/// ex1 with one failing check whose message is far over the cap.
pub fn long_message() -> GradeReport {
    GradeReport::new(
        "ex1",
        "Clear the target",
        "exercises/ex1".to_string(),
        None,
        vec![
            CheckResult::new("scene:clear", "scene clear (256x256)", 10.0)
                .fail("word ".repeat(2_000))
                .hint("A hint past the cap."),
        ],
        timings(0, 0, 10),
    )
}

/// A failing check with markup, quotes and control characters in every text field.
pub fn special_characters() -> GradeReport {
    let mut check = CheckResult::new(
        "scene:<&>\"'",
        format!("title {SPECIAL}"),
        1.0,
    )
    .fail(format!(
        "message {SPECIAL}\nNUL \u{0} ESC \u{1b}[31mred\u{1b}[0m BEL \u{7} tab \t CR \r VT \u{b} end {}",
        '\u{fffe}'
    ))
    .diagnose(Diagnosis::WrongColours)
    .hint(format!("hint {SPECIAL}"));
    check
        .diagnostics
        .push(Diagnostic::error(format!("diagnostic {SPECIAL}")).at(
            "src/<main>.rs",
            Some(1),
            None,
        ));
    check.artifacts.push(Artifact {
        kind: "actual".to_string(),
        path: "target/kata/out/a&b/\"x\".png".to_string(),
    });
    GradeReport::new(
        "ex&<1>",
        "Title with \"quotes\" & <markup>",
        "/tmp/it's here".to_string(),
        None,
        vec![check],
        timings(0, 0, 0),
    )
}

/// Re-derives `passed`, `score` and `max_score` after editing checks.
pub fn rebuild(report: GradeReport) -> GradeReport {
    GradeReport::new(
        &report.exercise,
        &report.title,
        report.submission,
        report.adapter,
        report.checks,
        report.timings,
    )
}
