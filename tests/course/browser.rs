//! A real headless browser (Debian's `chromium`) for the HTML reports: it loads a file, lets the
//! page's own self-check run, and returns the DOM and every console message. Absent chromium is
//! a failure that says what to install, never a silent pass: the report is for browsers, so
//! only a browser can test it.

use std::path::Path;
use std::process::Command;

/// What the browser saw.
pub struct Page {
    /// The DOM after load, as `--dump-dom` prints it.
    pub dom: String,
    /// Console messages (script errors, Content-Security-Policy violations, logs).
    pub console: Vec<String>,
}

/// The browser binary: `KATA_CHROMIUM`, else the first of the usual names on PATH.
pub fn chromium() -> String {
    if let Ok(path) = std::env::var("KATA_CHROMIUM") {
        return path;
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        let found = Command::new("sh")
            .args(["-c", &format!("command -v {name}")])
            .output()
            .is_ok_and(|o| o.status.success());
        if found {
            return name.to_string();
        }
    }
    panic!(
        "these tests open the diff report in a real headless browser, and none was found: \
         install Debian's chromium (`sudo apt-get update && sudo apt-get install -y chromium`) \
         or set KATA_CHROMIUM to a Chrome or Chromium binary"
    );
}

/// Loads `file` in headless Chromium.
pub fn load(file: &Path) -> Page {
    let url = format!("file://{}", file.canonicalize().unwrap().display());
    let profile = std::env::temp_dir().join(format!(
        "shader-kata-chromium-{}-{}",
        std::process::id(),
        file.file_stem().unwrap().to_string_lossy()
    ));
    let output = Command::new(chromium())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            // Give the load event and the page's script time to finish before the dump.
            "--virtual-time-budget=5000",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &url,
        ])
        .output()
        .expect("chromium runs");
    let _ = std::fs::remove_dir_all(&profile);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "chromium failed ({}) on {url}:\n{stderr}",
        output.status
    );
    Page {
        dom: String::from_utf8_lossy(&output.stdout).into_owned(),
        // Chromium logs each console message as `...:INFO:CONSOLE(line)] "text", source: ...`.
        console: stderr
            .lines()
            .filter(|l| l.contains(":CONSOLE"))
            .map(str::to_string)
            .collect(),
    }
}

/// The value of attribute `name` on the element with id `id` in a dumped DOM.
pub fn attribute(dom: &str, id: &str, name: &str) -> Option<String> {
    let start = dom.find(&format!("id=\"{id}\""))?;
    let tag_start = dom[..start].rfind('<')?;
    let tag_end = start + dom[start..].find('>')?;
    let tag = &dom[tag_start..tag_end];
    let key = format!("{name}=\"");
    let at = tag.find(&key)? + key.len();
    Some(tag[at..at + tag[at..].find('"')?].to_string())
}

#[test]
fn the_browser_reports_console_errors_and_blocked_requests() {
    // The console scan must be able to fail: a page with a script error and a blocked image.
    let dir = std::env::temp_dir().join("shader-kata-browser");
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("broken.html");
    std::fs::write(
        &page,
        "<!DOCTYPE html><html><head><meta http-equiv=\"Content-Security-Policy\" \
         content=\"default-src 'none'; img-src data:; script-src 'unsafe-inline'\"></head><body>\
         <img src=\"https://example.invalid/x.png\"><script>undefinedFunction();</script></body></html>",
    )
    .unwrap();
    let seen = load(&page);
    assert!(
        seen.console.iter().any(|l| l.contains("undefinedFunction")),
        "{:?}",
        seen.console
    );
    assert!(
        seen.console
            .iter()
            .any(|l| l.contains("Content Security Policy")),
        "{:?}",
        seen.console
    );
}
