//! Evidence from the submission's source for a scene where nothing was drawn (`nothing_drawn`):
//! the image alone cannot tell a culled triangle from one at w = 0, so the WGSL and the Rust are
//! read for the one that applies. Only literal text is read (the vertex array written out as
//! `position: [x, y, z]`, `front_face` and `cull_mode` as paths, the clip position as a
//! `vec4f(..., w)` literal); anything else leaves the image's diagnosis as it was.

use crate::report::CheckResult;
use crate::submission::SourceFile;

/// A more specific cause for `nothing_drawn`: (code, why, hint).
type Clue = (&'static str, String, String);

/// Refines every `nothing_drawn` check in `checks` with the source's evidence.
pub fn refine(checks: &mut [CheckResult], files: &[SourceFile]) {
    let Some(clue) = find(files) else { return };
    for check in checks
        .iter_mut()
        .filter(|c| c.diagnosis.as_deref() == Some("nothing_drawn"))
    {
        check.diagnosis = Some(clue.0.to_string());
        check.message = format!("{} {}", check.message, clue.1);
        check.hints = vec![clue.2.clone()];
    }
}

/// The first clue the files give.
pub fn find(files: &[SourceFile]) -> Option<Clue> {
    let text = |f: &SourceFile| String::from_utf8_lossy(&f.bytes).into_owned();
    for f in files.iter().filter(|f| f.relative.ends_with(".wgsl")) {
        if let Some(line) = w_zero_line(&text(f)) {
            return Some((
                "w_zero",
                format!(
                    "{}:{line} writes the clip position with w = 0.0: the GPU divides x, y and z \
                     by w, so every vertex is at infinity and nothing is drawn.",
                    f.display
                ),
                "Write the clip position with w = 1.0.".to_string(),
            ));
        }
    }
    for f in files.iter().filter(|f| f.relative.ends_with(".rs")) {
        if let Some(clue) = culled(&text(f), &f.display) {
            return Some(clue);
        }
    }
    None
}

/// The 1-based line where a `clip_position` is assigned a `vec4` literal whose last argument
/// is a literal zero.
fn w_zero_line(source: &str) -> Option<usize> {
    source.lines().enumerate().find_map(|(i, line)| {
        let code = line.split("//").next().unwrap_or("");
        let (target, value) = code.split_once('=')?;
        if !target.contains("clip_position") && !target.contains("position") {
            return None;
        }
        let value = value.trim().trim_end_matches(';').trim();
        let args = value
            .strip_prefix("vec4f(")
            .or_else(|| value.strip_prefix("vec4<f32>("))
            .or_else(|| value.strip_prefix("vec4("))?
            .strip_suffix(')')?;
        let last = top_level_args(args).pop()?;
        matches!(last.trim(), "0.0" | "0" | "0." | "0.0f" | "0f" | "0.0e0").then_some(i + 1)
    })
}

/// Comma-separated arguments, commas inside parentheses kept.
fn top_level_args(args: &str) -> Vec<String> {
    let (mut out, mut depth, mut current) = (Vec::new(), 0i32, String::new());
    for c in args.chars() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    out.push(current);
    out
}

/// The winding of the first triangle of `VERTICES` against `front_face` and `cull_mode`.
fn culled(source: &str, display: &str) -> Option<Clue> {
    let start = source.find("VERTICES")?;
    let array = &source[start..];
    let end = array.find("];")?;
    let array = &array[..end];
    let mut points = Vec::new();
    let mut rest = array;
    while let Some(at) = rest.find("position:") {
        rest = &rest[at + "position:".len()..];
        let inner = rest.trim_start().strip_prefix('[')?;
        let close = inner.find(']')?;
        let values: Vec<f64> = inner[..close]
            .split(',')
            .filter_map(|v| {
                v.trim()
                    .trim_end_matches("f32")
                    .trim_end_matches('_')
                    .parse()
                    .ok()
            })
            .collect();
        if values.len() < 2 {
            return None;
        }
        points.push((values[0], values[1]));
        if points.len() == 3 {
            break;
        }
    }
    let [a, b, c] = points.as_slice() else {
        return None;
    };
    // Positive: counter-clockwise in clip space (y up).
    let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    if area == 0.0 {
        return None;
    }
    let front_ccw = if source.contains("FrontFace::Cw") {
        false
    } else if source.contains("FrontFace::Ccw") {
        true
    } else {
        return None;
    };
    let culls_back = if source.contains("Some(wgpu::Face::Back)")
        || source.contains("Some(Face::Back)")
    {
        true
    } else if source.contains("Some(wgpu::Face::Front)") || source.contains("Some(Face::Front)") {
        false
    } else {
        return None;
    };
    let ccw = area > 0.0;
    let is_front = ccw == front_ccw;
    // Back faces are culled with Face::Back, front faces with Face::Front.
    if is_front != culls_back {
        // The triangle's side is the culled one.
        let winding = if ccw {
            "counter-clockwise"
        } else {
            "clockwise"
        };
        let front = if front_ccw { "Ccw" } else { "Cw" };
        let cull = if culls_back { "Back" } else { "Front" };
        let side = if is_front { "front" } else { "back" };
        let why = format!(
            "The triangle is culled: in {display} the first three VERTICES go {winding} on \
             screen, front_face is {front}, so it is a {side} face, and cull_mode \
             Some(Face::{cull}) drops it."
        );
        let hint = if ccw {
            "The course's triangle is counter-clockwise: keep front_face: wgpu::FrontFace::Ccw \
             with cull_mode: Some(wgpu::Face::Back)."
        } else {
            "List the vertices counter-clockwise (top, bottom-left, bottom-right), as the \
             course does, with front_face Ccw and cull_mode Some(Face::Back)."
        };
        return Some(("culled", why, hint.to_string()));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const RUST: &str = "const VERTICES: &[Vertex] = &[
    Vertex { position: [0.0, 0.5, 0.0], color: [1.0, 0.0, 0.0] },
    Vertex { position: [-0.5, -0.5, 0.0], color: [0.0, 1.0, 0.0] },
    Vertex { position: [0.5, -0.5, 0.0], color: [0.0, 0.0, 1.0] },
];
front_face: wgpu::FrontFace::Ccw,
cull_mode: Some(wgpu::Face::Back),";

    fn file(relative: &str, text: &str) -> SourceFile {
        SourceFile {
            relative: relative.to_string(),
            display: format!("exercises/ex2/{relative}"),
            bytes: text.as_bytes().to_vec(),
        }
    }

    #[test]
    fn w_zero_culled_and_neither_are_told_apart() {
        let fine = "    out.clip_position = vec4f(in.position, 1.0);";
        let zero = "    out.clip_position = vec4f(in.position, 0.0); // oops";
        assert_eq!(
            find(&[file("shader.wgsl", zero), file("src/main.rs", RUST)]).map(|c| c.0),
            Some("w_zero")
        );
        assert_eq!(
            find(&[file("shader.wgsl", fine), file("src/main.rs", RUST)]),
            None
        );
        let cw = RUST.replace("FrontFace::Ccw", "FrontFace::Cw");
        let clue = find(&[file("shader.wgsl", fine), file("src/main.rs", &cw)]).unwrap();
        assert_eq!(clue.0, "culled");
        assert!(clue.1.contains("front_face is Cw"), "{}", clue.1);
        let swapped = RUST
            .replace("[-0.5, -0.5, 0.0]", "[X]")
            .replace("[0.5, -0.5, 0.0]", "[-0.5, -0.5, 0.0]")
            .replace("[X]", "[0.5, -0.5, 0.0]");
        let clue = find(&[file("shader.wgsl", fine), file("src/main.rs", &swapped)]).unwrap();
        assert!(clue.1.contains("go clockwise"), "{}", clue.1);
        let no_cull = RUST.replace("Some(wgpu::Face::Back)", "None");
        assert_eq!(
            find(&[file("src/main.rs", &no_cull.replace("Ccw", "Cw"))]),
            None
        );
    }
}
