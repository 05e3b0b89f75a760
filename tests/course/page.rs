//! The student's page (`check --page`, `watch --page`, `watch --serve`) in a real headless
//! Chromium: it loads with a clean console, every image decodes, each image sits where the
//! report says (the screenshot's pixels there are the image's), and the page is the JSON
//! report rendered a second time. One grading per fixture (the ex5 solution's is
//! `course::every_solution_scores_full_marks`'s).

use crate::browser;
use crate::support::{harness, materialise, root, Run};
use harness::report::GradeReport;
use image::RgbaImage;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Window size for every page load here, so that the layout the page measures and the
/// screenshot are the same.
const WINDOW: (u32, u32) = (1400, 4000);

/// `check … --format json --page`: the JSON report, the page's path and its text.
fn check_page(args: &[&str]) -> (Run, GradeReport, PathBuf, String) {
    let mut all = vec!["check"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--format", "json", "--page", "-q"]);
    let run = harness(&all);
    let (report, path, html) = page_of(&run);
    (run, report, path, html)
}

/// The JSON report of a `check --format json --page` run, the page's path and its text.
fn page_of(run: &Run) -> (GradeReport, PathBuf, String) {
    let json: GradeReport = serde_json::from_value(run.json()).expect("a report");
    let stderr = String::from_utf8_lossy(&run.output.stderr).into_owned();
    let path = stderr
        .lines()
        .find_map(|l| l.strip_prefix("page: ").map(PathBuf::from))
        .unwrap_or_else(|| panic!("no page path on stderr: {}", run.explain()));
    assert!(
        path.starts_with(root().join("target/kata/page")),
        "{}",
        path.display()
    );
    let html = std::fs::read_to_string(&path).unwrap();
    (json, path, html)
}

/// The page is the JSON report rendered again: the report embedded in it is the same object.
fn assert_same_report(json: &GradeReport, html: &str) {
    let embedded = harness::page::html::report_of(html).expect("the page embeds its report");
    assert_eq!(
        serde_json::to_value(&embedded).unwrap(),
        serde_json::to_value(json).unwrap()
    );
    // Each check once, with its verdict and score, in words and marks.
    assert_eq!(
        html.matches("<div class=\"check\" data-check=").count(),
        json.checks.len()
    );
    for check in &json.checks {
        let verdict = serde_json::to_value(check.verdict).unwrap();
        let opening = format!(
            "data-check=\"{}\" data-verdict=\"{}\" data-score=\"{}\"",
            harness::diff::html::escape(&check.name.to_string()),
            verdict.as_str().unwrap(),
            check.score
        );
        assert!(html.contains(&opening), "{opening}");
    }
    assert!(html.contains(&harness::diff::html::escape(
        &harness::page::html::score_line(json)
    )));
    // Self-contained: nothing refers outside the page.
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert!(!html.contains("src=\"file:"));
}

/// Chromium on `url` with the fixed window: the DOM after load and, when asked, a screenshot
/// (a second browser run; a 1x1 placeholder otherwise).
fn open(url: &str, name: &str, screenshot: bool) -> (String, Vec<String>, RgbaImage) {
    let profile =
        std::env::temp_dir().join(format!("shader-kata-page-{}-{name}", std::process::id()));
    let shot = profile.with_extension("png");
    let chromium = |extra: &[String]| {
        let output = Command::new(browser::chromium())
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--no-first-run",
                "--hide-scrollbars",
                "--force-device-scale-factor=1",
                "--enable-logging=stderr",
                "--v=0",
                "--virtual-time-budget=3000",
                &format!("--window-size={},{}", WINDOW.0, WINDOW.1),
                &format!("--user-data-dir={}", profile.display()),
            ])
            .args(extra)
            .arg(url)
            .output()
            .expect("chromium runs");
        assert!(
            output.status.success(),
            "chromium failed on {url}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        output
    };
    let dom = chromium(&["--dump-dom".to_string()]);
    let image = if screenshot {
        chromium(&[format!("--screenshot={}", shot.display())]);
        image::open(&shot).expect("a screenshot").to_rgba8()
    } else {
        RgbaImage::new(1, 1)
    };
    let _ = std::fs::remove_dir_all(&profile);
    let _ = std::fs::remove_file(&shot);
    let console = String::from_utf8_lossy(&dom.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect();
    (
        String::from_utf8_lossy(&dom.stdout).into_owned(),
        console,
        image,
    )
}

/// Where the page's script measured each image: (scene, kind, x, y, width, height).
fn layout(dom: &str) -> Vec<(String, String, u32, u32, u32, u32)> {
    let text = browser::attribute(dom, "kata-check", "data-layout").unwrap_or_default();
    text.split(';')
        .filter(|e| !e.is_empty())
        .map(|entry| {
            let (who, at) = entry.split_once('@').expect("scene/kind@x,y,w,h");
            let (scene, kind) = who.split_once('/').expect("scene/kind");
            let n: Vec<u32> = at.split(',').map(|v| v.parse().unwrap()).collect();
            (scene.to_string(), kind.to_string(), n[0], n[1], n[2], n[3])
        })
        .collect()
}

/// The page loaded cleanly: no console message, every image decoded, every check shown.
fn assert_loaded(dom: &str, console: &[String], html: &str, report: &GradeReport) {
    assert!(console.is_empty(), "console: {console:#?}");
    assert!(
        dom.contains(harness::page::html::OK_MARKER),
        "the page's self-check did not pass"
    );
    let images = html.matches("<img ").count();
    assert_eq!(
        browser::attribute(dom, "kata-check", "data-images-ok"),
        Some(images.to_string())
    );
    assert_eq!(
        browser::attribute(dom, "kata-check", "data-checks"),
        Some(report.checks.len().to_string())
    );
}

/// The screenshot is not blank: many colours, and not mostly one.
fn assert_not_blank(shot: &RgbaImage) {
    let mut colours = std::collections::HashSet::new();
    for p in shot.pixels() {
        colours.insert(p.0);
    }
    assert!(colours.len() > 50, "{} colours", colours.len());
}

/// The screenshot shows `image` where the page measured it: the pixel at the rectangle's centre
/// is the image's centre pixel (within 3 levels: the browser's colour conversion).
fn assert_shown_at(shot: &RgbaImage, rect: (u32, u32, u32, u32), image: &RgbaImage, what: &str) {
    let (x, y, w, h) = rect;
    let (cx, cy) = (x + w / 2, y + h / 2);
    assert!(
        cx < shot.width() && cy < shot.height(),
        "{what} is off screen"
    );
    let seen = shot.get_pixel(cx, cy).0;
    let want = image.get_pixel(image.width() / 2, image.height() / 2).0;
    assert!(
        (0..3).all(|c| seen[c].abs_diff(want[c]) <= 3),
        "{what}: the screenshot has {seen:?} at ({cx}, {cy}), the image {want:?}"
    );
}

#[test]
fn a_failed_ex2_page_shows_the_report_and_each_image_where_it_says() {
    let (dir, _) = materialise("ex2", "channels_swapped");
    // --preview too: stdout is not a terminal here, so it must add nothing to the JSON.
    let (run, report, path, html) =
        check_page(&["ex2", "--submission", dir.to_str().unwrap(), "--preview"]);
    assert_eq!(run.code(), 1, "{}", run.explain());
    assert!(
        !run.stdout().contains('\u{1b}'),
        "no escape sequence off a terminal"
    );
    assert_same_report(&report, &html);
    let scene = report
        .checks
        .iter()
        .find(|c| c.name == "scene:triangle")
        .unwrap();
    assert_eq!(
        scene.diagnosis,
        Some(harness::report::Diagnosis::ChannelsSwapped)
    );
    // The scene's section says failed, in words, with the text report's hint.
    let section = &html[html.find("id=\"scene-triangle\"").unwrap()..];
    assert!(section.contains("✗</span> scene triangle (256x256) <span class=\"word fail\">failed"));
    assert!(section.contains("hint: "));
    assert!(section.contains("<code>channels_swapped</code>"));
    let url = format!("file://{}", path.display());
    let (dom, console, shot) = open(&url, "ex2", true);
    assert_loaded(&dom, &console, &html, &report);
    assert_not_blank(&shot);
    // Each image where the report's artifacts say: yours and the expected one.
    let measured = layout(&dom);
    for kind in ["actual", "expected"] {
        let artifact = scene.artifacts.iter().find(|a| a.kind == kind).unwrap();
        let image = image::open(root().join(&artifact.path)).unwrap().to_rgba8();
        let (_, _, x, y, w, h) = measured
            .iter()
            .find(|m| m.0 == "triangle" && m.1 == kind)
            .unwrap_or_else(|| panic!("no {kind} image measured: {measured:?}"))
            .clone();
        assert_eq!(
            (w, h),
            (258, 258),
            "pixel-exact: 256x256 at scale 1, in a 1 px border"
        );
        assert_shown_at(&shot, (x, y, w, h), &image, kind);
    }
    assert!(measured
        .iter()
        .any(|m| m.0 == "triangle" && m.1 == "difference"));
}

/// The page of the passing ex5 solution shows every particle scene with nothing marked. Called
/// from `course::every_solution_scores_full_marks` on its `check ex5 --solution --page` run, so
/// the solution is graded once for both.
pub fn assert_passed_ex5_page(run: &Run) {
    let (report, path, html) = page_of(run);
    assert_same_report(&report, &html);
    let scenes: Vec<&str> = report
        .checks
        .iter()
        .filter_map(|c| match &c.name {
            harness::check_id::CheckId::Scene(s) => Some(s.as_str()),
            _ => None,
        })
        .collect();
    assert!(scenes.len() >= 5, "{scenes:?}");
    for scene in &scenes {
        for kind in ["actual", "expected", "marked"] {
            assert!(
                html.contains(&format!("data-scene=\"{scene}\" data-kind=\"{kind}\"")),
                "{scene} {kind}"
            );
        }
    }
    assert_eq!(
        html.matches("Every particle matches the CPU reference")
            .count(),
        scenes.len()
    );
    assert!(html.contains(" of 10000 particles out of tolerance"));
    let (dom, console, shot) = open(&format!("file://{}", path.display()), "ex5", true);
    assert_loaded(&dom, &console, &html, &report);
    assert_not_blank(&shot);
    assert_eq!(
        browser::attribute(&dom, "kata-check", "data-scenes"),
        Some(scenes.len().to_string())
    );
}

/// One HTTP GET on loopback: the status line and the body.
fn get(address: &str, path: &str) -> String {
    let mut stream = std::net::TcpStream::connect(address).unwrap();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut out = String::new();
    stream.read_to_string(&mut out).unwrap();
    out
}

/// Kills the watcher when the test ends, passed or not.
struct Child(std::process::Child);

impl Drop for Child {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn watch_serves_a_live_page_on_loopback_and_nothing_else() {
    let (fixture, _) = materialise("ex2", "channels_swapped");
    let dir = fixture
        .parent()
        .unwrap()
        .join(format!("serve-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::rename(&fixture, dir.join("ex2")).unwrap();
    let state = dir.join("state.json");
    let mut child = Child(
        Command::new(env!("CARGO_BIN_EXE_harness"))
            .args([
                "watch",
                "ex2",
                "-q",
                "--serve=127.0.0.1:0",
                "--exercises-dir",
            ])
            .arg(&dir)
            .env("NO_COLOR", "1")
            .env("KATA_STATE", &state)
            .env_remove("KATA_ADAPTER")
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the harness runs"),
    );
    let stdout = child.0.stdout.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let started = Instant::now();
    let (mut url, mut page) = (None, None);
    while url.is_none() && started.elapsed() < Duration::from_secs(240) {
        if let Ok(line) = rx.recv_timeout(Duration::from_secs(1)) {
            if let Some(p) = line.strip_prefix("page: ") {
                page = Some(PathBuf::from(p));
            }
            url = line.strip_prefix("served at ").map(str::to_string);
        }
    }
    let url = url.expect("watch prints where it serves");
    let page = page.expect("watch prints the page's path");
    let address = url
        .trim_start_matches("http://")
        .split('/')
        .next()
        .unwrap()
        .to_string();
    assert!(address.starts_with("127.0.0.1:"), "{address}");
    let file = page.file_name().unwrap().to_str().unwrap();
    // The status file names the page and its generation; the page carries the same.
    let status = std::fs::read_to_string(page.with_file_name("page-status.js")).unwrap();
    let html = std::fs::read_to_string(&page).unwrap();
    let generation = html
        .split("data-generation=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap();
    assert!(
        status.contains(&format!(
            "\"generation\":\"{generation}\",\"grading\":false,\"page\":\"{file}\""
        )),
        "{status}"
    );
    // Served: the page, the status script and a redirect from /; nothing else.
    assert!(get(&address, &format!("/{file}")).starts_with("HTTP/1.1 200"));
    assert!(get(&address, "/page-status.js").contains("kataStatus("));
    assert!(get(&address, "/").contains(&format!("Location: /{file}")));
    for outside in [
        "/../Cargo.toml",
        "/..%2f..%2fCargo.toml",
        "/kata-state.json",
        "/x/../ex2.html",
    ] {
        assert!(
            get(&address, outside).starts_with("HTTP/1.1 404"),
            "{outside}"
        );
    }
    // Served and from file://, the live page loads its status script and says it is live.
    for (where_, name) in [
        (url.clone(), "served"),
        (format!("file://{}", page.display()), "file"),
    ] {
        let (dom, console, _) = open(&where_, name, false);
        assert!(console.is_empty(), "{name}: {console:#?}");
        assert!(dom.contains(harness::page::html::OK_MARKER), "{name}");
        assert!(
            dom.contains("Live: this page follows watch"),
            "{name}: {dom}"
        );
    }
    // While a check runs, the page says so.
    std::fs::write(
        page.with_file_name("page-status.js"),
        format!("kataStatus({{\"generation\":\"\",\"grading\":true,\"page\":\"{file}\"}});\n"),
    )
    .unwrap();
    let (dom, _, _) = open(&url, "grading", false);
    assert!(dom.contains("grading…"), "{dom}");
    drop(child);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn preview_shows_thumbnails_under_the_failed_scene_in_a_kitty_terminal_only() {
    let (dir, _) = materialise("ex2", "channels_swapped");
    // `script` gives the harness a terminal; TERM says which kind.
    let command = format!(
        "{} check ex2 --submission {} --preview -q",
        env!("CARGO_BIN_EXE_harness"),
        dir.display()
    );
    let output = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .env("TERM", "xterm-kitty")
        .env("NO_COLOR", "1")
        .env_remove("KATA_ADAPTER")
        .output()
        .expect("script(1) runs (util-linux)");
    let text = String::from_utf8_lossy(&output.stdout);
    let scene = text.find("scene triangle (256x256) [0/10]").expect(&text);
    let image = text.find("\u{1b}_Gf=100,a=T").expect("a kitty image");
    let score = text.find("Score 0/10").unwrap();
    assert!(
        scene < image && image < score,
        "under the failed scene: {text}"
    );
    assert!(text.contains("yours | expected"));
}
