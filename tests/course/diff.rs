//! `harness diff`: the HTML report of a submission beside the solution and the references,
//! opened in a real headless browser.

use crate::browser;
use crate::support::{check, harness, listing, materialise, root};
use std::path::PathBuf;

/// Runs `diff` and returns the exit code, the report's path and its text.
fn diff(exercise: &str, dir: &std::path::Path) -> (i32, PathBuf, String, crate::support::Run) {
    let run = harness(&[
        "diff",
        exercise,
        "--submission",
        dir.to_str().unwrap(),
        "-q",
    ]);
    let path = run
        .stdout()
        .lines()
        .find_map(|l| l.strip_prefix("report: ").map(PathBuf::from))
        .unwrap_or_else(|| panic!("no report path printed: {}", run.explain()));
    assert!(
        path.starts_with(root().join("target/kata/diff")),
        "{}",
        path.display()
    );
    let html = std::fs::read_to_string(&path).unwrap();
    (run.code(), path, html, run)
}

/// The report loads with no console message, every image decodes, and every scene shows.
fn assert_loads(path: &std::path::Path, html: &str, scenes: usize) {
    let page = browser::load(path);
    assert!(page.console.is_empty(), "console: {:#?}", page.console);
    let images = html.matches("<img ").count();
    assert!(
        page.dom.contains(harness::diff::html::OK_MARKER),
        "the page's self-check did not pass: {}",
        &page.dom[page.dom.find("kata-check").unwrap_or(0)..][..200.min(page.dom.len())]
    );
    assert_eq!(
        browser::attribute(&page.dom, "kata-check", "data-images-ok"),
        Some(images.to_string())
    );
    assert_eq!(
        browser::attribute(&page.dom, "kata-check", "data-images-failed"),
        Some("0".into())
    );
    assert_eq!(
        browser::attribute(&page.dom, "kata-check", "data-scenes"),
        Some(scenes.to_string())
    );
    // Self-contained: nothing is fetched from anywhere.
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert!(!html.contains("src=\"file:"));
}

#[test]
fn a_diff_report_shows_every_scene_in_a_browser_and_escapes_student_text() {
    let (dir, _) = materialise("ex3", "wrong_direction");
    // Student text that would break out of the page if it were not escaped.
    let shader = dir.join("shader.wgsl");
    let text = std::fs::read_to_string(&shader).unwrap();
    std::fs::write(
        &shader,
        format!("// </pre><script>document.title='pwned'</script><img src=x>\n{text}"),
    )
    .unwrap();
    let before = listing(&dir);
    let (code, path, html, run) = diff("ex3", &dir);
    assert_eq!(code, 1, "a failing submission: {}", run.explain());
    assert_eq!(listing(&dir), before, "diff never touches the submission");
    assert_eq!(html.matches("<section class=\"scene\"").count(), 4);
    for scene in ["t0", "t1", "t2.5", "t4"] {
        assert!(html.contains(&format!("data-scene=\"{scene}\"")), "{scene}");
    }
    assert!(!html.contains("<script>document.title"));
    assert!(html.contains("&lt;/pre&gt;&lt;script&gt;document.title"));
    // The WGSL diff shows the edit, and metrics and heatmaps are there.
    assert!(html.contains("-in.position.x * sin_a + in.position.y * cos_a,"));
    assert!(html.contains("difference from the reference"));
    assert!(html.contains("grader: ssim"));
    assert!(html.contains("rotate"), "the grader's diagnosis message");
    assert_loads(&path, &html, 4);
}

#[test]
fn a_diff_report_summarises_where_buffers_differ() {
    let (dir, _) = materialise("ex4", "checkerboard_inverted");
    let (code, path, html, run) = diff("ex4", &dir);
    assert_eq!(code, 1, "{}", run.explain());
    assert!(html.contains("<td>checkerboard</td>"), "{}", run.explain());
    assert!(
        html.contains("of 262144 compared bytes differ, 65536 of 65536 pixels"),
        "every pixel of the inverted board differs"
    );
    assert!(html.contains("byte 0 (pixel x 0, y 0, channel R): submission 80, solution 255"));
    assert_loads(&path, &html, 3);
}

#[test]
fn a_diff_report_is_written_even_when_the_submission_does_not_build() {
    let (dir, _) = materialise("ex2", "rust_compile_error");
    let (code, path, html, run) = diff("ex2", &dir);
    assert_eq!(code, 1, "{}", run.explain());
    assert!(html.contains("does not compile"), "{}", run.explain());
    assert!(html.contains("let device = gpu.device;"), "the Rust diff");
    // One build-and-run path (engine.rs): the report says what `check` says of the build.
    let checked = harness(&[
        "check",
        "ex2",
        "--submission",
        dir.to_str().unwrap(),
        "--format",
        "json",
        "-q",
    ]);
    assert_eq!(checked.code(), 1, "{}", checked.explain());
    let build = check(&checked.json(), "build")["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        build.starts_with("The Rust code does not compile: "),
        "{build}"
    );
    let escaped = harness::diff::html::escape(&build);
    assert!(
        html.contains(&format!("The submission was not run: {escaped}")),
        "the diff report gives check's reason ({build}): {}",
        run.explain()
    );
    assert_loads(&path, &html, 1);
}

#[test]
fn the_solution_against_itself_is_identical_without_its_markers() {
    let dir = root().join("solutions/ex2");
    let (code, path, html, run) = diff("ex2", &dir);
    assert_eq!(code, 0, "{}", run.explain());
    assert!(!html.contains("kata:solution"), "markers are not shown");
    assert_eq!(html.matches("Identical to the solution.").count(), 2);
    assert!(html.contains("0 of 65536 (largest channel difference 0 levels)"));
    assert_loads(&path, &html, 1);
}
