//! How an open page follows `watch`: beside the pages, `watch --page` keeps
//! `target/kata/page/page-status.js`, one line that calls the page's own function:
//!
//! ```js
//! kataStatus({"generation":"1765900000123-4","grading":false,"page":"ex2.html"});
//! ```
//!
//! A live page (its `<body>` carries `data-live` and the generation it was written at) loads
//! that file every 700 ms with a fresh `<script src>`: while `grading` is true it shows
//! "grading…"; when the generation differs from its own it saves its scroll position in
//! `sessionStorage` and reloads; when `page` names another file (watch moved on to the next
//! exercise) it goes there.
//!
//! Why a script and not `fetch()`: from `file://` Chromium blocks `fetch` and `XMLHttpRequest`
//! of a sibling file, but a classic `<script src>` of one loads, and the page's
//! Content-Security-Policy allows it as `'self'` (its own folder) and nothing else. A meta
//! refresh would reload even when nothing changed and lose the scroll position. The same file
//! works unchanged when the page is served over HTTP (`watch --serve`).

use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The status file's name, beside the pages.
pub const STATUS_FILE: &str = "page-status.js";

/// A live page's generation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Live {
    /// Unique per page written: milliseconds since the epoch and a counter.
    pub generation: String,
}

static WRITTEN: AtomicU64 = AtomicU64::new(0);

impl Live {
    /// A fresh generation.
    pub fn next() -> Live {
        let millis = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_millis())
            .unwrap_or(0);
        Live {
            generation: format!("{millis}-{}", WRITTEN.fetch_add(1, Ordering::Relaxed)),
        }
    }
}

/// What `page-status.js` says.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Status {
    /// The generation of the newest page.
    pub generation: String,
    /// A check is running.
    pub grading: bool,
    /// The newest page's file name.
    pub page: String,
}

/// The status file's text.
pub fn script(status: &Status) -> String {
    // JSON is a JavaScript expression; `<` is escaped so the text is inert even if pasted into
    // HTML.
    let json = serde_json::to_string(status)
        .expect("status serialises")
        .replace('<', "\\u003c");
    format!("kataStatus({json});\n")
}

/// Writes `page-status.js` in `dir` (atomically).
pub fn write_status(dir: &Path, status: &Status) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(STATUS_FILE);
    let partial = dir.join(format!("{STATUS_FILE}.{}.partial", std::process::id()));
    std::fs::write(&partial, script(status))?;
    std::fs::rename(&partial, &path)?;
    Ok(path)
}

/// Tells open pages that a check of `page` is running (a failure to write is only a warning:
/// the page is a view, grading goes on).
pub fn grading(workspace: &crate::workspace::Workspace, page: &str) {
    let status = Status {
        generation: String::new(),
        grading: true,
        page: page.to_string(),
    };
    if let Err(e) = write_status(&super::dir(workspace), &status) {
        eprintln!("warning: could not update the page's status: {e}");
    }
}

/// Tells open pages that `page` was written at generation `live`.
pub fn graded(workspace: &crate::workspace::Workspace, page: &str, live: &Live) {
    let status = Status {
        generation: live.generation.clone(),
        grading: false,
        page: page.to_string(),
    };
    if let Err(e) = write_status(&super::dir(workspace), &status) {
        eprintln!("warning: could not update the page's status: {e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_status_is_one_call_with_json_and_generations_differ() {
        let status = Status {
            generation: "1-0".into(),
            grading: true,
            page: "ex2</script>.html".into(),
        };
        assert_eq!(
            script(&status),
            "kataStatus({\"generation\":\"1-0\",\"grading\":true,\"page\":\"ex2\\u003c/script>.html\"});\n"
        );
        assert_ne!(Live::next(), Live::next());
    }
}
