//! The diff report as one self-contained HTML file: images embedded as `data:` PNGs, inline CSS,
//! and a Content-Security-Policy that allows nothing from outside (no network request can leave
//! the page) and only the page's own script, by hash, so even a flaw in escaping could not run
//! a student's text as code. Every piece of text goes through [`escape`].
//!
//! The script checks, once the page has loaded, that every image decoded, and writes the result
//! into `#kata-check` (`data-images-ok`, `data-images-failed`, `data-scenes`): a headless
//! browser test reads it back from the DOM.

use super::source::LineKind;
use super::{shell, DiffReport, Picture, SceneDiff};
use std::fmt::Write;

/// The marker text `#kata-check` holds when every image decoded.
pub const OK_MARKER: &str = "kata-report-ok";

// Escaping lives with the shell every page shares (shell.rs, which escapes the title), below
// this report and the student's page; re-exported so `diff::html::escape` is what it was.
pub use super::shell::escape;

/// The report's own style, after [`shell::BASE_STYLE`].
const STYLE: &str = "
.pictures img { width: 200px; height: auto; }
.diff span { display: block; white-space: pre; } .diff .sol { background: #ffebe9; } .diff .sub { background: #dafbe1; } .diff .hunk { color: #6639ba; }
";

/// The script: counts decoded images and scenes into `#kata-check` after load.
const SCRIPT: &str = "(function () {
  function check() {
    var images = document.images, ok = 0, failed = [];
    for (var i = 0; i < images.length; i++) {
      var image = images[i];
      if (image.complete && image.naturalWidth > 0) { ok++; } else { failed.push(image.alt); }
    }
    var out = document.getElementById('kata-check');
    out.setAttribute('data-images-ok', String(ok));
    out.setAttribute('data-images-failed', String(failed.length));
    out.setAttribute('data-scenes', String(document.querySelectorAll('section.scene').length));
    out.textContent = failed.length === 0 ? 'kata-report-ok' : 'kata-report-broken: ' + failed.join(', ');
  }
  if (document.readyState === 'complete') { check(); } else { window.addEventListener('load', check); }
})();";

/// Renders the report.
pub fn render(report: &DiffReport) -> anyhow::Result<String> {
    let mut html = shell::head(&report.title, STYLE, SCRIPT, shell::Scripts::Inline, "");
    let _ = writeln!(html, "<h1>{}</h1>", escape(&report.title));
    for line in &report.summary {
        let _ = writeln!(html, "<p>{}</p>", escape(line));
    }
    html.push_str("<nav><ul>\n");
    for scene in &report.scenes {
        let _ = writeln!(
            html,
            "<li><a href=\"#scene-{}\">{}</a> <span class=\"{}\">{}</span></li>",
            escape(&scene.name),
            escape(&scene.title),
            verdict_class(&scene.verdict),
            escape(&scene.verdict)
        );
    }
    for source in &report.sources {
        let _ = writeln!(
            html,
            "<li><a href=\"#source-{}\">{}</a></li>",
            escape(&source.file),
            escape(&source.file)
        );
    }
    html.push_str("</ul></nav>\n");
    for scene in &report.scenes {
        scene_section(&mut html, scene)?;
    }
    for source in &report.sources {
        let _ = writeln!(
            html,
            "<section class=\"source\" id=\"source-{}\">\n<h2>{} against the solution</h2>",
            escape(&source.file),
            escape(&source.file)
        );
        if let Some(problem) = &source.problem {
            let _ = writeln!(html, "<p class=\"other\">{}</p>", escape(problem));
        } else if source.lines.is_empty() {
            html.push_str("<p class=\"pass\">Identical to the solution.</p>\n");
        } else {
            let _ = writeln!(
                html,
                "<p>{} line(s) only in the submission (green), {} only in the solution (red).</p>\n<pre class=\"diff\">",
                source.added, source.removed
            );
            for line in &source.lines {
                let (class, sign, number) = match line.kind {
                    LineKind::Hunk => ("hunk", "", String::new()),
                    LineKind::Context => (
                        "ctx",
                        " ",
                        format!("{:>4} ", line.submission_line.unwrap_or(0)),
                    ),
                    LineKind::Solution => (
                        "sol",
                        "-",
                        format!("{:>4} ", line.solution_line.unwrap_or(0)),
                    ),
                    LineKind::Submission => (
                        "sub",
                        "+",
                        format!("{:>4} ", line.submission_line.unwrap_or(0)),
                    ),
                };
                let _ = writeln!(
                    html,
                    "<span class=\"{class}\">{number}{sign}{}</span>",
                    escape(&line.text)
                );
            }
            html.push_str("</pre>\n");
        }
        html.push_str("</section>\n");
    }
    html.push_str(&shell::tail(SCRIPT));
    Ok(html)
}

fn verdict_class(verdict: &str) -> &'static str {
    match verdict {
        "pass" | "unchanged" => "pass",
        "fail" | "changed" => "fail",
        "skipped" => "skipped",
        _ => "other",
    }
}

fn scene_section(html: &mut String, scene: &SceneDiff) -> anyhow::Result<()> {
    let _ = writeln!(
        html,
        "<section class=\"scene\" id=\"scene-{}\" data-scene=\"{}\">\n<h2>{} <span class=\"{}\">{}</span></h2>",
        escape(&scene.name),
        escape(&scene.name),
        escape(&scene.title),
        verdict_class(&scene.verdict),
        escape(&scene.verdict)
    );
    if !scene.message.is_empty() {
        let _ = writeln!(html, "<p class=\"message\">{}</p>", escape(&scene.message));
    }
    html.push_str("<div class=\"pictures\">\n");
    for picture in &scene.pictures {
        figure(html, &scene.name, picture)?;
    }
    html.push_str("</div>\n");
    if !scene.metrics.is_empty() {
        html.push_str("<table class=\"metrics\">\n");
        for (name, value) in &scene.metrics {
            let _ = writeln!(
                html,
                "<tr><th>{}</th><td>{}</td></tr>",
                escape(name),
                escape(value)
            );
        }
        html.push_str("</table>\n");
    }
    for (name, verdict, message) in &scene.checks {
        let _ = writeln!(
            html,
            "<p><b>{}</b> <span class=\"{}\">{}</span>: <span class=\"message\">{}</span></p>",
            escape(name),
            verdict_class(verdict),
            escape(verdict),
            escape(message)
        );
    }
    if !scene.buffers.is_empty() {
        html.push_str("<table class=\"buffers\">\n<tr><th>buffer</th><th>submission against the solution</th></tr>\n");
        for buffer in &scene.buffers {
            let _ = write!(
                html,
                "<tr><td>{}</td><td>{}",
                escape(&buffer.name),
                escape(&buffer.headline)
            );
            if !buffer.details.is_empty() {
                html.push_str("<ul>");
                for detail in &buffer.details {
                    let _ = write!(html, "<li>{}</li>", escape(detail));
                }
                html.push_str("</ul>");
            }
            html.push_str("</td></tr>\n");
        }
        html.push_str("</table>\n");
    }
    html.push_str("</section>\n");
    Ok(())
}

fn figure(html: &mut String, scene: &str, picture: &Picture) -> anyhow::Result<()> {
    match &picture.image {
        Ok(image) => {
            // Small targets are shown at least 256 px wide, pixels kept sharp by the CSS.
            let scale = (256 / image.width().max(1)).max(1);
            let _ = writeln!(
                html,
                "<figure><img src=\"{}\" width=\"{}\" height=\"{}\" alt=\"{} {}\"><figcaption>{} ({}x{})</figcaption></figure>",
                shell::png_data_uri(image)?,
                image.width() * scale,
                image.height() * scale,
                escape(scene),
                escape(&picture.label),
                escape(&picture.label),
                image.width(),
                image.height()
            );
        }
        Err(why) => {
            let _ = writeln!(
                html,
                "<figure><div class=\"absent\">{}</div><figcaption>{}</figcaption></figure>",
                escape(why),
                escape(&picture.label)
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diff::source;

    #[test]
    fn student_text_is_escaped_everywhere() {
        let evil = "</pre><script>alert('x')</script>\u{1b}[31m";
        let report = DiffReport {
            title: format!("ex2 {evil}"),
            summary: vec![evil.into()],
            scenes: vec![SceneDiff {
                name: "a\"b".into(),
                title: evil.into(),
                verdict: "fail".into(),
                message: evil.into(),
                pictures: vec![
                    Picture::new(evil, image::RgbaImage::new(64, 4)),
                    Picture::absent("submission", evil),
                ],
                metrics: vec![(evil.into(), evil.into())],
                checks: vec![(evil.into(), "fail".into(), evil.into())],
                buffers: vec![],
            }],
            sources: vec![source::diff("shader.wgsl", "x\n", &format!("{evil}\n"))],
        };
        let html = render(&report).unwrap();
        assert!(!html.contains("<script>alert"), "{html}");
        assert!(!html.contains('\u{1b}'));
        assert!(html.contains("&lt;/pre&gt;&lt;script&gt;alert(&#39;x&#39;)"));
        assert_eq!(
            html.matches("<script>").count(),
            1,
            "only the page's own script"
        );
        assert!(html.contains("id=\"scene-a&quot;b\""));
        // Nothing refers outside the page.
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert_eq!(html.matches("<img ").count(), 1);
    }
}
