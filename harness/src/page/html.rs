//! The student's page as HTML, on the diff report's shell ([`crate::diff::shell`]).
//!
//! Readable without colour: every verdict is a mark and a word (`✓ passed`, `✗ failed`,
//! `– skipped`). Each check's text is the text report's own ([`crate::render::text`], capped
//! the same way), so the page says what the terminal says. The report itself is embedded as
//! JSON (`<script type="application/json" id="kata-report">`, a data block that never runs)
//! for tests and tools.
//!
//! The script (allowed by hash) zooms a row of images on click (1x, 2x, 4x of their
//! pixel-exact size, the row together so the images stay aligned), follows `watch` on a live
//! page (`live.rs`), and runs the self-check the browser tests read: `#kata-check` gets
//! `kata-page-ok`, `data-images-ok`, `data-images-failed`, `data-scenes`, `data-checks` and
//! `data-layout` (where each image is: `scene/kind@x,y,width,height;…`).

use super::{Page, Row, ScenePictures, Shot};
use crate::diff::html::escape;
use crate::diff::shell::{self, Scripts};
use crate::render::style::Style;
use crate::render::text::{check_body, points};
use crate::report::{CheckResult, GradeReport, Verdict};
use std::fmt::Write;

/// The marker text `#kata-check` holds when every image decoded.
pub const OK_MARKER: &str = "kata-page-ok";

/// The page's own style, after the shell's.
const STYLE: &str = "
h1 .mark, h2 .mark { font-weight: bold; }
.word { font-size: 0.85em; font-weight: 600; text-transform: uppercase; letter-spacing: 0.04em; }
.check { margin: 0.5em 0; } .check h3 { font-size: 1em; margin: 0.3em 0; }
.check pre { margin: 0.2em 0 0.6em 1.6em; white-space: pre-wrap; }
.diagnosis { font-size: 0.85em; color: #555; margin-left: 1.6em; }
.row { margin: 0.8em 0; } .row h3 { font-size: 0.95em; margin: 0.2em 0; }
.shots { display: flex; gap: 1em; overflow-x: auto; padding-bottom: 0.4em; align-items: flex-start; }
.shots figure { flex: none; }
.shots img, .strip img { max-width: none; cursor: zoom-in; }
.note { font-size: 0.9em; color: #444; }
.strip { overflow-x: auto; } .strip td, .strip th { padding: 0.3em; }
#kata-live { position: sticky; top: 0; padding: 0.4em 0.8em; border-radius: 4px; background: #eef3ff; border: 1px solid #b8c8ee; }
#kata-live.grading { background: #fff4d6; border-color: #e3c46a; }
nav ul { padding-left: 1.2em; }
summary { cursor: pointer; } summary h2 { display: inline; font-size: 1.05em; }
";

/// The page's script.
const SCRIPT: &str = "(function () {
  var body = document.body;
  function zoom(img) {
    var row = img.closest('.shots') || img.closest('table') || img.parentNode;
    var z = Number(row.getAttribute('data-zoom') || '1');
    z = z >= 4 ? 1 : z * 2;
    row.setAttribute('data-zoom', String(z));
    var images = row.querySelectorAll('img[data-scale]');
    for (var i = 0; i < images.length; i++) {
      var s = Number(images[i].getAttribute('data-scale')) * z;
      images[i].width = images[i].naturalWidth * s;
      images[i].height = images[i].naturalHeight * s;
    }
  }
  document.addEventListener('click', function (e) {
    var t = e.target;
    if (t && t.tagName === 'IMG' && t.hasAttribute('data-scale')) { zoom(t); }
  });
  function check() {
    var images = document.images, ok = 0, failed = [];
    for (var i = 0; i < images.length; i++) {
      var image = images[i];
      if (image.complete && image.naturalWidth > 0) { ok++; } else { failed.push(image.alt); }
    }
    var out = document.getElementById('kata-check');
    out.setAttribute('data-images-ok', String(ok));
    out.setAttribute('data-images-failed', String(failed.length));
    out.setAttribute('data-scenes', String(document.querySelectorAll('[data-scene-pictures]').length));
    out.setAttribute('data-checks', String(document.querySelectorAll('[data-check]').length));
    var layout = [], shown = document.querySelectorAll('img[data-scene]');
    for (var j = 0; j < shown.length; j++) {
      var r = shown[j].getBoundingClientRect();
      layout.push(shown[j].getAttribute('data-scene') + '/' + shown[j].getAttribute('data-kind') + '@' +
        Math.round(r.left + window.scrollX) + ',' + Math.round(r.top + window.scrollY) + ',' +
        Math.round(r.width) + ',' + Math.round(r.height));
    }
    out.setAttribute('data-layout', layout.join(';'));
    out.textContent = failed.length === 0 ? 'kata-page-ok' : 'kata-page-broken: ' + failed.join(', ');
  }
  function restore() {
    try {
      var key = 'kata-scroll:' + location.pathname, y = sessionStorage.getItem(key);
      if (y !== null) { sessionStorage.removeItem(key); window.scrollTo(0, Number(y)); }
    } catch (e) {}
  }
  function loaded() { check(); if (body.getAttribute('data-live') === '1') { restore(); } }
  if (document.readyState === 'complete') { loaded(); } else { window.addEventListener('load', loaded); }
  if (body.getAttribute('data-live') !== '1') { return; }
  var banner = document.getElementById('kata-live');
  var own = body.getAttribute('data-generation'), file = body.getAttribute('data-page');
  window.kataStatus = function (s) {
    if (s.grading) {
      banner.className = 'grading';
      banner.textContent = 'grading\\u2026 (this page reloads when the check is done)';
      return;
    }
    if (s.page !== file) { location.href = s.page; return; }
    if (s.generation !== own) {
      try { sessionStorage.setItem('kata-scroll:' + location.pathname, String(window.scrollY)); } catch (e) {}
      location.reload();
      return;
    }
    banner.className = '';
    banner.textContent = 'Live: this page follows watch, and reloads after each save.';
  };
  function poll() {
    var old = document.getElementById('kata-status');
    if (old) { old.parentNode.removeChild(old); }
    var e = document.createElement('script');
    e.id = 'kata-status';
    e.src = 'page-status.js?' + Date.now();
    document.head.appendChild(e);
  }
  poll();
  setInterval(poll, 700);
})();";

fn mark(verdict: Verdict) -> (&'static str, &'static str, &'static str) {
    match verdict {
        Verdict::Pass => ("✓", "passed", "pass"),
        Verdict::Fail => ("✗", "failed", "fail"),
        Verdict::Skipped => ("–", "skipped", "skipped"),
    }
}

/// The report's last line, as the text report prints it.
pub fn score_line(report: &GradeReport) -> String {
    let adapter = report
        .adapter
        .as_ref()
        .map(|a| format!(" · rendered on {}, {}", a.name, a.driver_info))
        .unwrap_or_default();
    // The score in the text report's own words ("10/10 + 4 bonus"): the page said "14/10".
    format!(
        "Score {} · {}{adapter}",
        crate::render::text::score_line(report),
        if report.passed {
            "passed"
        } else {
            "not passed"
        }
    )
}

/// The report as JSON, safe inside a `<script type="application/json">` block.
pub fn embedded_json(report: &GradeReport) -> String {
    serde_json::to_string(report)
        .expect("reports serialise")
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
}

/// Reads the report back out of a page (for tests and tools).
pub fn report_of(html: &str) -> Option<GradeReport> {
    let start = "<script type=\"application/json\" id=\"kata-report\">";
    let at = html.find(start)? + start.len();
    let end = at + html[at..].find("</script>")?;
    serde_json::from_str(&html[at..end]).ok()
}

fn write_check(html: &mut String, check: &CheckResult) {
    let (sign, word, class) = mark(check.verdict);
    let _ = writeln!(
        html,
        "<div class=\"check\" data-check=\"{}\" data-verdict=\"{class}\" data-score=\"{}\">\n\
         <h3><span class=\"mark {class}\">{sign}</span> {}{} <span class=\"word {class}\">{word}</span></h3>",
        escape(&check.name.to_string()),
        check.score,
        escape(&check.title),
        escape(&points(check)),
    );
    let body = check_body(check, &Style::plain());
    let body = crate::render::cap::cap(body.trim_end_matches('\n'));
    if !body.trim().is_empty() {
        let _ = writeln!(html, "<pre class=\"message\">{}</pre>", escape(&body));
    }
    if let Some(diagnosis) = &check.diagnosis {
        let _ = writeln!(
            html,
            "<p class=\"diagnosis\">diagnosis: <code>{}</code></p>",
            escape(diagnosis.as_str())
        );
    }
    html.push_str("</div>\n");
}

fn shot(html: &mut String, scene: &str, shot: &Shot) -> anyhow::Result<()> {
    match &shot.image {
        Ok(image) => {
            // Pixel-exact: an integer multiple of the image's size, at least 256 px wide.
            let scale = (256 / image.width().max(1)).max(1);
            let _ = writeln!(
                html,
                "<figure><img src=\"{}\" width=\"{}\" height=\"{}\" data-scale=\"{scale}\" \
                 data-scene=\"{}\" data-kind=\"{}\" alt=\"{} {}\"><figcaption>{} ({}x{})</figcaption></figure>",
                shell::png_data_uri(image)?,
                image.width() * scale,
                image.height() * scale,
                escape(scene),
                shot.kind,
                escape(scene),
                escape(&shot.label),
                escape(&shot.label),
                image.width(),
                image.height()
            );
        }
        Err(why) => {
            let _ = writeln!(
                html,
                "<figure data-scene=\"{}\" data-kind=\"{}\"><div class=\"absent\">{}</div><figcaption>{}</figcaption></figure>",
                escape(scene),
                shot.kind,
                escape(why),
                escape(&shot.label)
            );
        }
    }
    Ok(())
}

fn row(html: &mut String, report: &GradeReport, scene: &str, row: &Row) -> anyhow::Result<()> {
    let verdict = row
        .check
        .as_ref()
        .and_then(|name| report.checks.iter().find(|c| c.name.to_string() == *name))
        .map(|c| {
            let (sign, word, class) = mark(c.verdict);
            format!(" <span class=\"mark {class}\">{sign}</span> <span class=\"word {class}\">{word}</span>")
        })
        .unwrap_or_default();
    let _ = writeln!(
        html,
        "<div class=\"row\" data-row=\"{}\">\n<h3>{}{verdict}</h3>\n<div class=\"shots\">",
        escape(&row.label),
        escape(&row.label)
    );
    for s in &row.shots {
        shot(html, scene, s)?;
    }
    html.push_str("</div>\n");
    if let Some(note) = &row.note {
        let _ = writeln!(html, "<p class=\"note\">{}</p>", escape(note));
    }
    html.push_str("</div>\n");
    Ok(())
}

/// An animated exercise's scenes as one strip: a column per time, rows yours, expected and
/// the difference.
fn strip(html: &mut String, report: &GradeReport, scenes: &[ScenePictures]) -> anyhow::Result<()> {
    html.push_str(
        "<section class=\"strip\" id=\"strip\">\n<h2>Over time</h2>\n\
         <p class=\"note\">Each column is one graded time; click an image to zoom the strip.</p>\n<table>\n<tr><th></th>",
    );
    for scene in scenes {
        let verdict = report
            .checks
            .iter()
            .find(|c| c.name == crate::check_id::CheckId::Scene(scene.name.clone()))
            .map(|c| {
                let (sign, word, class) = mark(c.verdict);
                format!(" <span class=\"mark {class}\">{sign}</span> <span class=\"word {class}\">{word}</span>")
            })
            .unwrap_or_default();
        let _ = write!(
            html,
            "<th data-scene-pictures=\"{}\"><a href=\"#scene-{}\">t = {} s</a>{verdict}</th>",
            escape(&scene.name),
            escape(&scene.name),
            scene.time
        );
    }
    html.push_str("</tr>\n");
    let kinds: Vec<(&str, &str)> = vec![
        ("actual", "yours"),
        ("expected", "expected"),
        ("difference", "difference"),
    ];
    for (kind, label) in kinds {
        let _ = write!(html, "<tr><th>{label}</th>");
        for scene in scenes {
            html.push_str("<td>");
            if let Some(s) = scene
                .rows
                .last()
                .and_then(|r| r.shots.iter().find(|s| s.kind == kind))
            {
                shot(html, &scene.name, s)?;
            }
            html.push_str("</td>");
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</table>\n</section>\n");
    Ok(())
}

/// Renders the page.
pub fn render(page: &Page) -> anyhow::Result<String> {
    let report = &page.report;
    let title = format!("{} {}", report.exercise, report.title);
    let (scripts, body_attributes) = match &page.live {
        Some(live) => (
            Scripts::InlineAndSelf,
            format!(
                " data-live=\"1\" data-generation=\"{}\" data-page=\"{}\"",
                escape(&live.generation),
                escape(&page.file)
            ),
        ),
        None => (Scripts::Inline, String::new()),
    };
    let mut html = shell::head(&title, STYLE, SCRIPT, scripts, &body_attributes);
    let (sign, word, class) = if report.passed {
        ("✓", "passed", "pass")
    } else {
        ("✗", "not passed", "fail")
    };
    let _ = writeln!(
        html,
        "<h1><span class=\"mark {class}\">{sign}</span> {} <span class=\"word {class}\">{word}</span></h1>\n\
         <p>{}</p>\n<p id=\"kata-score\"><b>{}</b></p>",
        escape(&title),
        escape(&report.submission),
        escape(&score_line(report))
    );
    if page.live.is_some() {
        html.push_str("<p id=\"kata-live\">Live: this page follows watch.</p>\n");
    }
    // The checks up to the first scene, then one section per scene with its checks and images.
    let groups = crate::diff::group_by_scene(report.checks.clone());
    let (gates, scene_groups): (Vec<_>, Vec<_>) = groups.into_iter().partition(|g| {
        !g.first()
            .is_some_and(|c| matches!(c.name, crate::check_id::CheckId::Scene(_)))
    });
    html.push_str("<nav><ul>\n");
    for group in &scene_groups {
        let first = &group[0];
        let (sign, word, class) = mark(group_verdict(group));
        let name = first.name.scene().unwrap_or_default();
        let _ = writeln!(
            html,
            "<li><a href=\"#scene-{}\">{}</a> <span class=\"mark {class}\">{sign}</span> <span class=\"word {class}\">{word}</span></li>",
            escape(name),
            escape(&first.title)
        );
    }
    html.push_str("</ul></nav>\n");
    // Checks before the scenes (files, WGSL, build): folded away when all passed, so the
    // images come first; open when one did not.
    let gates: Vec<&CheckResult> = gates.iter().flatten().collect();
    let all_passed = gates.iter().all(|c| c.passed);
    let _ = writeln!(
        html,
        "<section class=\"gates\" id=\"gates\">\n<details{}>\n<summary><h2>{} {} check(s) before the scenes: {}</h2></summary>",
        if all_passed { "" } else { " open" },
        if all_passed { "✓" } else { "✗" },
        gates.len(),
        if all_passed { "all passed (click to show)" } else { "not all passed" },
    );
    for check in gates {
        write_check(&mut html, check);
    }
    html.push_str("</details>\n</section>\n");
    if page.animated && !page.scenes.is_empty() {
        strip(&mut html, report, &page.scenes)?;
    }
    for group in &scene_groups {
        let name = group[0].name.scene().unwrap_or_default();
        let (sign, word, class) = mark(group_verdict(group));
        let pictures = page.scenes.iter().find(|s| s.name == name);
        let attribute = if pictures.is_some() && !page.animated {
            format!(" data-scene-pictures=\"{}\"", escape(name))
        } else {
            String::new()
        };
        let _ = writeln!(
            html,
            "<section class=\"scene\" id=\"scene-{}\" data-scene=\"{}\"{attribute}>\n\
             <h2><span class=\"mark {class}\">{sign}</span> {} <span class=\"word {class}\">{word}</span></h2>",
            escape(name),
            escape(name),
            escape(&group[0].title)
        );
        for check in group {
            write_check(&mut html, check);
        }
        match pictures {
            Some(pictures) if !page.animated => {
                for r in &pictures.rows {
                    row(&mut html, report, name, r)?;
                }
            }
            Some(_) => {
                let _ = writeln!(
                    html,
                    "<p class=\"note\"><a href=\"#strip\">Its images are in the strip above.</a></p>"
                );
            }
            None => html.push_str("<p class=\"note\">No images: the scene did not run.</p>\n"),
        }
        html.push_str("</section>\n");
    }
    let _ = writeln!(
        html,
        "<script type=\"application/json\" id=\"kata-report\">{}</script>",
        embedded_json(report)
    );
    html.push_str(&shell::tail(SCRIPT));
    Ok(html)
}

/// A scene's verdict with its other checks (particles, passes, outputs): failed when any
/// failed.
fn group_verdict(group: &[CheckResult]) -> Verdict {
    if group.iter().any(|c| c.verdict == Verdict::Fail && !c.bonus) {
        Verdict::Fail
    } else {
        group[0].verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::{Page, Row, ScenePictures, Shot};
    use crate::report::Diagnosis;

    fn page(evil: &str) -> Page {
        let scene = CheckResult::new("scene:t\"1", format!("scene {evil}"), 10.0)
            .fail(evil)
            .diagnose(Diagnosis::ChannelsSwapped)
            .hint(evil);
        let gate = CheckResult::new("files", "The files", 0.0).pass("Found them.");
        let report = GradeReport::new(
            "ex2",
            evil,
            "exercises/ex2".into(),
            None,
            vec![gate, scene],
            Default::default(),
        );
        Page {
            report,
            animated: false,
            scenes: vec![ScenePictures {
                name: "t\"1".into(),
                time: 0.0,
                rows: vec![Row {
                    label: evil.into(),
                    check: Some("scene:t\"1".into()),
                    note: Some(evil.into()),
                    shots: vec![
                        Shot::new("actual", evil, image::RgbaImage::new(64, 4)),
                        Shot::absent("expected", evil, evil),
                    ],
                }],
            }],
            live: None,
            file: "ex2.html".into(),
        }
    }

    #[test]
    fn the_page_gives_bonus_points_as_the_terminal_does() {
        let mut bonus = CheckResult::new(
            crate::check_id::CheckId::Particles("gravity".into()),
            "bonus: gravity",
            4.0,
        )
        .pass("ok");
        bonus.bonus = true;
        let base = CheckResult::new(
            crate::check_id::CheckId::Particles("bounce".into()),
            "bounce",
            10.0,
        )
        .pass("ok");
        let report = GradeReport::new(
            "ex5",
            "Particles",
            "exercises/ex5".into(),
            None,
            vec![base, bonus],
            Default::default(),
        );
        // Not "Score 14/10", which reads as a bug.
        assert_eq!(score_line(&report), "Score 10/10 + 4 bonus · passed");
    }

    #[test]
    fn an_animated_exercise_shows_its_times_as_one_strip_in_order() {
        let checks = ["t0", "t1"]
            .iter()
            .map(|n| {
                CheckResult::new(
                    crate::check_id::CheckId::Scene(n.to_string()),
                    format!("scene {n}"),
                    5.0,
                )
                .pass("ok")
            })
            .collect();
        let report = GradeReport::new(
            "ex3",
            "Animate",
            "exercises/ex3".into(),
            None,
            checks,
            Default::default(),
        );
        let scene = |name: &str, time: f32| ScenePictures {
            name: name.into(),
            time,
            rows: vec![Row {
                label: "final image".into(),
                check: Some(format!("scene:{name}")),
                note: None,
                shots: ["actual", "expected", "difference"]
                    .into_iter()
                    .map(|k| Shot::new(k, k, image::RgbaImage::new(256, 256)))
                    .collect(),
            }],
        };
        let page = Page {
            report,
            animated: true,
            scenes: vec![scene("t0", 0.0), scene("t1", 1.0)],
            live: None,
            file: "ex3.html".into(),
        };
        let html = render(&page).unwrap();
        let strip = &html[html.find("id=\"strip\"").unwrap()..html.find("</table>").unwrap()];
        let (t0, t1) = (
            strip.find("t = 0 s").unwrap(),
            strip.find("t = 1 s").unwrap(),
        );
        assert!(t0 < t1, "columns in time order");
        assert_eq!(strip.matches("<img ").count(), 6, "3 rows x 2 times");
        let rows: Vec<usize> = ["<th>yours</th>", "<th>expected</th>", "<th>difference</th>"]
            .iter()
            .map(|r| strip.find(r).unwrap())
            .collect();
        assert!(rows.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(html.matches("<img ").count(), 6, "images only in the strip");
        assert_eq!(html.matches("href=\"#strip\"").count(), 2);
    }

    #[test]
    fn text_is_escaped_the_report_round_trips_and_nothing_is_fetched() {
        let evil = "</script><script>alert('x')</script>\u{1b}[31m & <img src=x>";
        let p = page(evil);
        let html = render(&p).unwrap();
        assert!(!html.contains("<script>alert"), "{html}");
        assert!(!html.contains("<img src=x"));
        assert!(!html.contains('\u{1b}'));
        assert_eq!(
            html.matches("<script>").count(),
            1,
            "only the page's own script"
        );
        assert_eq!(report_of(&html).as_ref(), Some(&p.report));
        assert!(!html.contains("http://") && !html.contains("https://"));
        // Words and marks, not colour alone; the text report's hint line.
        assert!(html.contains("✗</span>") && html.contains(">failed</span>"));
        assert!(html.contains("hint: &lt;/script&gt;"));
        assert!(html.contains("<code>channels_swapped</code>"));
        // Pixel-exact: 64 px wide shown at 4x.
        assert!(html.contains("width=\"256\" height=\"16\" data-scale=\"4\""));
        assert_eq!(html.matches("data-check=").count(), 2);
        assert!(
            !html.contains("'self'"),
            "a page that is not live loads no script"
        );
        let mut live = p.clone();
        live.live = Some(crate::page::live::Live {
            generation: "7-1".into(),
        });
        let html = render(&live).unwrap();
        assert!(html.contains("data-live=\"1\" data-generation=\"7-1\" data-page=\"ex2.html\""));
        assert!(html.contains("'self'"));
    }
}
