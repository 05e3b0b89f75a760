//! Evidence from the source for Exercise 7's edge-band diagnoses: the image tells how wide the
//! band is and how it scales (`sdf.rs`), the WGSL of `fs_fill` tells why. Read as literal text,
//! as `clues.rs` reads: what `fwidth` takes, the factor that multiplies it, and a `smoothstep`
//! whose edges are two number literals (a fixed band). Anything else leaves the image's
//! diagnosis as it was, so a hint names code only where the source has it.

use crate::report::{CheckResult, Diagnosis};
use crate::submission::SourceFile;

/// What `fs_fill` does with its band, as written.
#[derive(Debug, Default, PartialEq)]
struct Fill {
    /// The variable holding the sampled distance (`let distance = textureSample(...).r;`).
    distance: Option<String>,
    /// The first `fwidth(ARG)`: its 1-based line, ARG, and a literal factor after `* `.
    fwidth: Option<(usize, String, Option<String>)>,
    /// The first `smoothstep(A, B, ...)` with number literals A and B: its line, A and B.
    fixed: Option<(usize, String, String)>,
}

/// Refines the edge-band checks of `checks` from `fs_fill` in the WGSL of `files`.
pub fn refine(checks: &mut [CheckResult], files: &[SourceFile]) {
    let Some((file, fill)) = files
        .iter()
        .filter(|f| f.relative.ends_with(".wgsl"))
        .find_map(|f| read(&String::from_utf8_lossy(&f.bytes)).map(|fill| (f, fill)))
    else {
        return;
    };
    // The check that explains a cause carries the hints; the later ones point at it.
    let explains = |c: &CheckResult, code: &Diagnosis| c.diagnosis.as_ref() == Some(code);
    if let (Some(distance), Some((line, arg, factor))) = (&fill.distance, &fill.fwidth) {
        if arg != distance {
            // The UV (or another coordinate) changes by about 1 / (the glyph's size) per
            // pixel, far less than the distance does: the band follows the pixels but is far
            // narrower. The image saw that (`band_factor`); the line says why.
            let what = if arg.contains("uv") {
                "the UV".to_string()
            } else {
                format!("`{arg}`")
            };
            let factor = factor.as_deref().unwrap_or("0.75");
            for check in checks
                .iter_mut()
                .filter(|c| explains(c, &Diagnosis::BandFactor))
            {
                check.set_diagnosis(Diagnosis::FwidthNotDistance);
                if check.hints.is_empty() {
                    continue;
                }
                check.message = format!(
                    "{} {}:{line} takes fwidth({arg}): how fast {what} changes per pixel, not the \
                     distance, whose change per pixel is what the band must span.",
                    check.message, file.display
                );
                check.hints = vec![format!(
                    "fwidth must take the distance, not {what}: aa_width = fwidth({distance}) * \
                     {factor}."
                )];
            }
            return;
        }
        if let Some(written) = factor.as_deref().and_then(|f| Some((f, number(f)?))) {
            // The factor the image measured (the band over the reference's), from the same
            // figures `sdf::scaling` used: every fill scene's metrics where a band shows.
            if let Some(measured) = measured_factor(checks) {
                let wanted = written.1 / measured;
                for check in checks
                    .iter_mut()
                    .filter(|c| explains(c, &Diagnosis::BandFactor) && !c.hints.is_empty())
                {
                    check.hints = vec![format!(
                        "Keep fwidth({distance}) and change its factor: {}:{line} multiplies \
                         fwidth({distance}) by {}, and {} / {measured:.1} = {wanted:.2} gives \
                         about the reference's width.",
                        file.display, written.0, written.0
                    )];
                }
            }
        }
    }
    if let Some((line, a, b)) = &fill.fixed {
        for check in checks
            .iter_mut()
            .filter(|c| explains(c, &Diagnosis::FixedBand) && !c.hints.is_empty())
        {
            check.message = format!(
                "{} {}:{line} blends over the fixed smoothstep({a}, {b}, ...).",
                check.message, file.display
            );
            check.hints = vec![format!(
                "Scale the band with fwidth: aa_width = fwidth(distance) * 0.75 and \
                 smoothstep(0.5 - aa_width, 0.5 + aa_width, distance), instead of the fixed \
                 ({a}, {b}), so it stays about 1.5 px wide at any size."
            )];
        }
    }
}

/// The geometric mean of the band over the reference's, over the checks measured with a
/// band (`edge_band_px` of at least 0.1 px, as `sdf::scaling` counts them).
fn measured_factor(checks: &[CheckResult]) -> Option<f64> {
    let logs: Vec<f64> = checks
        .iter()
        .filter_map(|c| {
            let metric = |name: &str| c.metrics.iter().find(|m| m.name == name).map(|m| m.value);
            let (actual, expected) = (metric("edge_band_px")?, metric("edge_band_px_reference")?);
            (actual >= 0.1 && expected > 0.0).then(|| (actual / expected).ln())
        })
        .collect();
    (!logs.is_empty()).then(|| (logs.iter().sum::<f64>() / logs.len() as f64).exp())
}

/// A WGSL number literal's value (`2.0`, `0.75f`, `2`).
fn number(text: &str) -> Option<f64> {
    text.trim().trim_end_matches(['f', 'h']).parse().ok()
}

/// `fs_fill`'s band, from the WGSL text; `None` without an `fs_fill`.
fn read(source: &str) -> Option<Fill> {
    let lines: Vec<&str> = source
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect();
    let start = lines.iter().position(|l| l.contains("fn fs_fill"))?;
    let mut fill = Fill::default();
    let mut depth = 0i32;
    let mut opened = false;
    for (i, code) in lines.iter().enumerate().skip(start) {
        if let Some(rest) = code.trim().strip_prefix("let ") {
            if let Some((name, value)) = rest.split_once('=') {
                if value.contains("textureSample") && fill.distance.is_none() {
                    fill.distance = Some(name.trim().trim_end_matches(": f32").to_string());
                }
            }
        }
        if let Some(at) = code.find("fwidth(").filter(|_| fill.fwidth.is_none()) {
            let inner = &code[at + "fwidth(".len()..];
            if let Some(end) = closing(inner) {
                let arg = inner[..end].trim().to_string();
                let factor = inner[end + 1..]
                    .trim_start()
                    .strip_prefix('*')
                    .map(|f| {
                        f.trim()
                            .chars()
                            .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'f' | 'e'))
                            .collect::<String>()
                    })
                    .filter(|f| number(f).is_some());
                fill.fwidth = Some((i + 1, arg, factor));
            }
        }
        if let Some(at) = code.find("smoothstep(").filter(|_| fill.fixed.is_none()) {
            let inner = &code[at + "smoothstep(".len()..];
            let args: Vec<&str> = inner.splitn(3, ',').map(str::trim).collect();
            if let [a, b, _] = args.as_slice() {
                if number(a).is_some() && number(b).is_some() {
                    fill.fixed = Some((i + 1, a.to_string(), b.to_string()));
                }
            }
        }
        for c in code.chars() {
            match c {
                '{' => {
                    depth += 1;
                    opened = true;
                }
                '}' => depth -= 1,
                _ => {}
            }
        }
        if opened && depth <= 0 {
            break;
        }
    }
    Some(fill)
}

/// The index of the `)` that closes an argument list whose `(` came just before `text`.
fn closing(text: &str) -> Option<usize> {
    let mut depth = 0i32;
    for (i, c) in text.char_indices() {
        match c {
            '(' => depth += 1,
            ')' if depth == 0 => return Some(i),
            ')' => depth -= 1,
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A right `fs_fill` in other words than the solution's, and the course's `fs_outline`,
    /// whose fixed thresholds are no band of `fs_fill`'s.
    const SOLUTION: &str = "@fragment
fn fs_fill(in: VertexOutput) -> @location(0) vec4<f32> {
    let d = textureSample(sdf_texture, samp, in.uv).r; // the distance
    let w = fwidth(d) * 0.75;
    let alpha = smoothstep(0.5 - w, 0.5 + w, d);
    return vec4f(style.fill_color.rgb, alpha);
}

@fragment
fn fs_outline(in: VertexOutput) -> @location(0) vec4<f32> {
    let d = textureSample(sdf_texture, samp, in.uv).r;
    let fill_alpha = smoothstep(0.45, 0.55, d);
    return vec4f(style.fill_color.rgb, fill_alpha);
}
";

    fn file(text: &str) -> SourceFile {
        SourceFile {
            relative: "sdf.wgsl".to_string(),
            display: "exercises/ex7/sdf.wgsl".to_string(),
            bytes: text.as_bytes().to_vec(),
        }
    }

    /// A fill scene's check failed with `code`, with its band's figures.
    fn failed(code: Diagnosis, band: f64, reference: f64, hinted: bool) -> CheckResult {
        let mut check = CheckResult::new("scene:small", "scene small", 2.0)
            .fail("Your edge is ...")
            .diagnose(code)
            .metric("edge_band_px", band)
            .metric("edge_band_px_reference", reference);
        if hinted {
            check = check.hint("the image's hint");
        }
        check
    }

    #[test]
    fn fs_fill_is_read_and_fs_outline_is_not() {
        let fill = read(SOLUTION).unwrap();
        assert_eq!(fill.distance.as_deref(), Some("d"));
        let (line, arg, factor) = fill.fwidth.unwrap();
        assert_eq!(
            (line, arg.as_str(), factor.as_deref()),
            (4, "d", Some("0.75"))
        );
        // fs_outline's fixed (0.45, 0.55) is the course's, not a fixed band of fs_fill.
        assert_eq!(fill.fixed, None);
        let fixed = SOLUTION.replace(
            "smoothstep(0.5 - w, 0.5 + w, d)",
            "smoothstep(0.45, 0.55, d)",
        );
        let (_, a, b) = read(&fixed).unwrap().fixed.unwrap();
        assert_eq!((a.as_str(), b.as_str()), ("0.45", "0.55"));
    }

    #[test]
    fn fwidth_of_the_uv_is_named() {
        let uv = SOLUTION.replace("fwidth(d)", "fwidth(in.uv.x)");
        let mut checks = [
            failed(Diagnosis::BandFactor, 0.17, 1.41, true),
            failed(Diagnosis::BandFactor, 0.0, 1.42, false),
        ];
        refine(&mut checks, &[file(&uv)]);
        assert!(checks
            .iter()
            .all(|c| c.diagnosis == Some(Diagnosis::FwidthNotDistance)));
        assert!(
            checks[0].message.contains("takes fwidth(in.uv.x)"),
            "{}",
            checks[0].message
        );
        assert_eq!(
            checks[0].hints,
            ["fwidth must take the distance, not the UV: aa_width = fwidth(d) * 0.75."]
        );
        assert!(checks[1].hints.is_empty());
    }

    #[test]
    fn the_factor_is_derived_from_the_code_and_the_measure() {
        let wide = SOLUTION.replace("fwidth(d) * 0.75", "fwidth(d) * 2.0");
        let mut checks = [
            failed(Diagnosis::BandFactor, 3.82, 1.41, true),
            failed(Diagnosis::BandFactor, 3.89, 1.42, false),
        ];
        refine(&mut checks, &[file(&wide)]);
        assert_eq!(checks[0].diagnosis, Some(Diagnosis::BandFactor));
        let hint = &checks[0].hints[0];
        assert!(
            hint.contains("multiplies fwidth(d) by 2.0, and 2.0 / 2.7 = 0.73"),
            "{hint}"
        );
        // The solution's own source gives no clue for a check it did not fail.
        let mut checks = [failed(Diagnosis::FixedBand, 16.0, 1.6, true)];
        refine(&mut checks, &[file(SOLUTION)]);
        assert_eq!(checks[0].hints, ["the image's hint"]);
    }

    #[test]
    fn a_fixed_band_is_named_only_where_the_source_has_one() {
        let fixed = SOLUTION.replace("smoothstep(0.5 - w, 0.5 + w, d)", "smoothstep(0.4, 0.6, d)");
        let mut checks = [failed(Diagnosis::FixedBand, 16.0, 1.6, true)];
        refine(&mut checks, &[file(&fixed)]);
        assert!(checks[0].hints[0].contains("instead of the fixed (0.4, 0.6)"));
        assert!(checks[0]
            .message
            .contains("sdf.wgsl:5 blends over the fixed smoothstep(0.4, 0.6, ...)."));
    }
}
