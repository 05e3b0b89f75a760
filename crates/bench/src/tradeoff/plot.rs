//! The trade-off plot, written as SVG by hand (no plotting crate to build): one panel per knob,
//! time on a logarithmic x axis, the cost in accuracy on y, each setting a labelled point, red
//! where it misjudges a fixture or raises a false alarm.

use std::fmt::Write;

/// One point of a panel.
pub struct Point {
    /// Its label.
    pub label: String,
    /// Time (positive; logarithmic axis).
    pub x: f64,
    /// Accuracy cost.
    pub y: f64,
    /// Whether it gets a verdict wrong.
    pub wrong: bool,
}

/// One panel.
pub struct Panel {
    /// Title above it.
    pub title: String,
    /// The x axis' caption.
    pub x_label: String,
    /// The y axis' caption.
    pub y_label: String,
    /// Its points.
    pub points: Vec<Point>,
}

const W: f64 = 420.0;
const H: f64 = 320.0;
const MARGIN: f64 = 60.0;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The panels side by side, as an SVG document.
pub fn svg(panels: &[Panel]) -> String {
    let total = W * panels.len() as f64;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{total}" height="{H}" viewBox="0 0 {total} {H}" font-family="sans-serif" font-size="10">"#
    );
    let _ = writeln!(out, r#"<rect width="{total}" height="{H}" fill="white"/>"#);
    for (i, panel) in panels.iter().enumerate() {
        let ox = i as f64 * W;
        let (x0, x1, y0, y1) = (ox + MARGIN, ox + W - 20.0, H - MARGIN + 10.0, 30.0);
        let xs: Vec<f64> = panel.points.iter().map(|p| p.x.max(1e-9).log10()).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = ((lo - 0.2).floor(), (hi + 0.2).ceil());
        let ymax = panel
            .points
            .iter()
            .map(|p| p.y)
            .fold(0.0f64, f64::max)
            .max(1e-9)
            * 1.15;
        let px = |v: f64| x0 + (v.max(1e-9).log10() - lo) / (hi - lo).max(1e-9) * (x1 - x0);
        let py = |v: f64| y0 - v / ymax * (y0 - y1);
        let _ = writeln!(
            out,
            r#"<text x="{}" y="18" font-size="12" font-weight="bold">{}</text>"#,
            ox + 10.0,
            escape(&panel.title)
        );
        let _ = writeln!(
            out,
            r#"<path d="M{x0},{y1} V{y0} H{x1}" stroke="black" fill="none"/>"#
        );
        for decade in (lo as i32)..=(hi as i32) {
            let x = px(10f64.powi(decade));
            let _ = writeln!(
                out,
                r##"<line x1="{x}" y1="{y0}" x2="{x}" y2="{}" stroke="#999"/><text x="{x}" y="{}" text-anchor="middle">1e{decade}</text>"##,
                y0 + 4.0,
                y0 + 15.0
            );
        }
        for k in 0..=4 {
            let v = ymax / 1.15 * f64::from(k) / 4.0;
            let y = py(v);
            let _ = writeln!(
                out,
                r##"<line x1="{}" y1="{y}" x2="{x0}" y2="{y}" stroke="#999"/><text x="{}" y="{}" text-anchor="end">{}</text>"##,
                x0 - 4.0,
                x0 - 6.0,
                y + 3.0,
                trim(v)
            );
        }
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            (x0 + x1) / 2.0,
            H - 12.0,
            escape(&panel.x_label)
        );
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle" transform="rotate(-90 {} {})">{}</text>"#,
            ox + 14.0,
            (y0 + y1) / 2.0,
            ox + 14.0,
            (y0 + y1) / 2.0,
            escape(&panel.y_label)
        );
        for p in &panel.points {
            let colour = if p.wrong { "#c0392b" } else { "#1f6fb4" };
            let (x, y) = (px(p.x), py(p.y));
            let _ = writeln!(
                out,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="3.5" fill="{colour}"/><text x="{:.1}" y="{:.1}" fill="{colour}">{}</text>"#,
                x + 5.0,
                y - 4.0,
                escape(&p.label)
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_one_circle_per_point_and_escapes_labels() {
        let panel = Panel {
            title: "a & b".into(),
            x_label: "ms".into(),
            y_label: "error".into(),
            points: vec![
                Point {
                    label: "x<1".into(),
                    x: 0.5,
                    y: 0.0,
                    wrong: false,
                },
                Point {
                    label: "y".into(),
                    x: 20.0,
                    y: 0.3,
                    wrong: true,
                },
            ],
        };
        let s = svg(&[panel]);
        assert!(s.starts_with("<svg") && s.ends_with("</svg>\n"));
        assert_eq!(s.matches("<circle").count(), 2);
        assert!(s.contains("a &amp; b") && s.contains("x&lt;1"));
        assert!(s.contains("#c0392b"));
        assert!(!s.contains("NaN"));
    }
}
