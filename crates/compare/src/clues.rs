//! Evidence from the submission's source for a scene where nothing was drawn (`nothing_drawn`):
//! the image alone cannot tell a culled triangle from one at w = 0, so the WGSL and the Rust are
//! read for the one that applies. Only literal text is read (the vertex array written out as
//! `position: [x, y, z]`, `front_face` and `cull_mode` as paths, the clip position as a
//! `vec4f(..., w)` literal); anything else leaves the image's diagnosis as it was. The same
//! reading explains pixels lit where no particle is (`stray_pixels`, Exercise 5): a pipeline
//! whose `PrimitiveTopology` is not `PointList` joins the particles into lines or triangles.

use crate::report::CheckResult;
use crate::report::Diagnosis;
use crate::submission::SourceFile;

/// A more specific cause for `nothing_drawn`: (code, why, hint).
type Clue = (Diagnosis, String, String);

/// Refines every `nothing_drawn` check in `checks` with the source's evidence (a `uniform` one
/// too where the clip position's w is 0: what a GPU draws for it differs), and says why
/// a `stray_pixels` check's pixels are lit when the source shows it.
pub fn refine(checks: &mut [CheckResult], files: &[SourceFile]) {
    if let Some(clue) = find(files) {
        // What a GPU draws for w = 0 is not defined: lavapipe draws nothing, NVIDIA's driver
        // fills the whole target with one colour (measured on an H100). The shader's line is
        // the cause either way; the other clues explain an empty picture only.
        let symptoms: &[Diagnosis] = if clue.0 == Diagnosis::WZero {
            &[Diagnosis::NothingDrawn, Diagnosis::Uniform]
        } else {
            &[Diagnosis::NothingDrawn]
        };
        for check in checks
            .iter_mut()
            .filter(|c| c.diagnosis.as_ref().is_some_and(|d| symptoms.contains(d)))
        {
            check.set_diagnosis(clue.0.clone());
            check.message = format!("{} {}", check.message, clue.1);
            check.hints = vec![clue.2.clone()];
        }
    }
    // Only the check that explains a cause gets the evidence: the later ones with the same
    // cause point at it and carry no hints (`grade::said_once`).
    let explains =
        |c: &CheckResult, code: Diagnosis| c.diagnosis == Some(code) && !c.hints.is_empty();
    if let Some((why, hint)) = not_cleared(files) {
        for check in checks
            .iter_mut()
            .filter(|c| explains(c, Diagnosis::NothingRendered))
        {
            check.message = format!("{} {why}", check.message);
            check.hints = vec![hint.clone()];
        }
    }
    if let Some((why, hint)) = not_points(files) {
        for check in checks.iter_mut().filter(|c| {
            explains(c, Diagnosis::StrayPixels) || explains(c, Diagnosis::ParticlesNotDrawn)
        }) {
            check.message = format!("{} {why}", check.message);
            check.hints = vec![hint.clone()];
        }
    }
    // Exercise 7's edge band: what fs_fill's fwidth takes, its factor, a fixed smoothstep.
    crate::sdf_clues::refine(checks, files);
    let rust = || files.iter().filter(|f| f.relative.ends_with(".rs"));
    let written_late = rust_line(files, "write_buffer")
        .zip(rust_line(files, ".submit("))
        .filter(|((wf, wl), (sf, sl))| wf == sf && wl > sl);
    if let Some(((file, line), (_, submitted))) = written_late {
        for check in checks
            .iter_mut()
            .filter(|c| explains(c, Diagnosis::IgnoresTime))
        {
            check.message = format!(
                "{} {file}:{line} writes the uniform after line {submitted} submits the pass: the \
                 draw has already been sent with the old value, and the grader renders one frame \
                 per scene.",
                check.message
            );
            check.hints = vec![
                "Write the buffer first, before the pass and its submit: queue.write_buffer \
                 takes effect at the next submit."
                    .to_string(),
            ];
        }
    } else if rust().next().is_some() && !rust().any(|f| contains(f, "write_buffer")) {
        for check in checks
            .iter_mut()
            .filter(|c| explains(c, Diagnosis::IgnoresTime))
        {
            check.message = format!(
                "{} Your Rust never calls queue.write_buffer, so the uniform keeps the value it \
                 was created with.",
                check.message
            );
            check.hints = vec![
                "In render, before the pass: gpu.queue.write_buffer(&buffer, 0, \
                 bytemuck::cast_slice(&[frame.time])), with the buffer your bind group binds \
                 (its usage needs UNIFORM | COPY_DST)."
                    .to_string(),
            ];
        }
    }
}

/// True when the file's text contains `needle`.
fn contains(f: &SourceFile, needle: &str) -> bool {
    String::from_utf8_lossy(&f.bytes).contains(needle)
}

/// A render pipeline that draws lines or triangles where points are wanted: (why, hint), when
/// the Rust names a `PrimitiveTopology` and none of them is `PointList`.
fn not_points(files: &[SourceFile]) -> Option<(String, String)> {
    const TOPOLOGY: &str = "PrimitiveTopology::";
    let rust: Vec<(&SourceFile, String)> = files
        .iter()
        .filter(|f| f.relative.ends_with(".rs"))
        .map(|f| (f, String::from_utf8_lossy(&f.bytes).into_owned()))
        .collect();
    if rust
        .iter()
        .any(|(_, text)| text.contains("PrimitiveTopology::PointList"))
    {
        return None;
    }
    rust.iter().find_map(|(f, text)| {
        text.lines().enumerate().find_map(|(i, line)| {
            let code = line.split("//").next().unwrap_or("");
            let at = code.find(TOPOLOGY)? + TOPOLOGY.len();
            let name: String = code[at..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric())
                .collect();
            let joins = if name.starts_with("Line") {
                "lines"
            } else if name.starts_with("Triangle") {
                "triangles"
            } else {
                return None;
            };
            Some((
                format!(
                    "{}:{} draws with PrimitiveTopology::{name}, which joins the particles into \
                     {joins} instead of drawing each as a point.",
                    f.display,
                    i + 1
                ),
                "Set `topology: wgpu::PrimitiveTopology::PointList` in the render pipeline's \
                 primitive state: each particle is one vertex, drawn as one pixel."
                    .to_string(),
            ))
        })
    })
}

/// The first clue the files give.
pub fn find(files: &[SourceFile]) -> Option<Clue> {
    let text = |f: &SourceFile| String::from_utf8_lossy(&f.bytes).into_owned();
    for f in files.iter().filter(|f| f.relative.ends_with(".wgsl")) {
        if let Some(line) = w_zero_line(&text(f)) {
            return Some((
                Diagnosis::WZero,
                format!(
                    "{}:{line} writes the clip position with w = 0.0: the GPU divides x, y and z \
                     by w, so every vertex is at infinity, and what is drawn then depends on the \
                     GPU (nothing on some, one colour over the whole target on others).",
                    f.display
                ),
                "Write the clip position with w = 1.0.".to_string(),
            ));
        }
    }
    for f in files.iter().filter(|f| f.relative.ends_with(".rs")) {
        if let Some(clue) = too_few_vertices(&text(f), &f.display) {
            return Some(clue);
        }
        if let Some(clue) = culled(&text(f), &f.display) {
            return Some(clue);
        }
    }
    None
}

/// A `draw(0..N, ...)` of fewer than three vertices: no triangle can be made of them.
fn too_few_vertices(source: &str, display: &str) -> Option<Clue> {
    source.lines().enumerate().find_map(|(i, line)| {
        let code = line.split("//").next().unwrap_or("");
        let at = code.find(".draw(0..")? + ".draw(0..".len();
        let count: String = code[at..]
            .chars()
            .take_while(|c| c.is_ascii_digit())
            .collect();
        let n: u32 = count.parse().ok()?;
        (n < 3).then(|| {
            (
                Diagnosis::TooFewVertices,
                format!(
                    "{display}:{} draws {n} vertices (draw(0..{n}, ...)): a triangle needs 3, so \
                     nothing is drawn.",
                    i + 1
                ),
                "Draw every vertex of your vertex data: the first range of draw(first..end, \
                 0..1) is the vertices (three for each triangle), the second the instances."
                    .to_string(),
            )
        })
    })
}

/// The first line of a Rust file with `needle` outside a comment: (file, line).
fn rust_line<'a>(files: &'a [SourceFile], needle: &str) -> Option<(&'a str, usize)> {
    files
        .iter()
        .filter(|f| f.relative.ends_with(".rs"))
        .find_map(|f| {
            String::from_utf8_lossy(&f.bytes)
                .lines()
                .position(|l| l.split("//").next().unwrap_or("").contains(needle))
                .map(|i| (f.display.as_str(), i + 1))
        })
}

/// Why a target is still transparent black, from the render pass's load and store ops, or a
/// missing submit.
fn not_cleared(files: &[SourceFile]) -> Option<(String, String)> {
    if rust_line(files, ".submit(").is_none() {
        if let Some((file, line)) = rust_line(files, "finish()") {
            return Some((
                format!(
                    "{file}:{line} finishes the encoder, but nothing submits it: recorded \
                     commands run only once gpu.queue.submit hands them to the GPU."
                ),
                "Submit what you recorded: gpu.queue.submit(std::iter::once(encoder.finish()));"
                    .to_string(),
            ));
        }
    }
    if let Some((file, line)) = rust_line(files, "StoreOp::Discard") {
        return Some((
            format!(
                "{file}:{line} ends the pass with StoreOp::Discard: what the pass wrote, the \
                 clear included, is thrown away."
            ),
            "Keep the pass's pixels: store: wgpu::StoreOp::Store.".to_string(),
        ));
    }
    if rust_line(files, "LoadOp::Clear").is_none() {
        if let Some((file, line)) = rust_line(files, "LoadOp::Load") {
            return Some((
                format!(
                    "{file}:{line} starts the pass with LoadOp::Load, which keeps what the target \
                     held (a fresh target: transparent black) instead of clearing it."
                ),
                "Clear instead: load: wgpu::LoadOp::Clear(wgpu::Color { r: ..., g: ..., b: ..., \
                 a: 1.0 })."
                    .to_string(),
            ));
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
        return Some((Diagnosis::Culled, why, hint.to_string()));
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

    /// A scene check failed with `code`, as the picture comparator leaves it.
    fn failed(code: Diagnosis) -> CheckResult {
        CheckResult::new("scene:triangle", "scene triangle", 10.0)
            .fail("Differs from the reference.")
            .diagnose(code)
    }

    #[test]
    fn w_zero_explains_an_empty_or_a_uniform_target_and_the_other_clues_only_an_empty_one() {
        let zero = "    out.clip_position = vec4f(in.position, 0.0);";
        let fine = "    out.clip_position = vec4f(in.position, 1.0);";
        // lavapipe draws nothing for w = 0; NVIDIA's driver fills the target with one colour.
        for symptom in [Diagnosis::NothingDrawn, Diagnosis::Uniform] {
            let mut checks = [failed(symptom.clone())];
            refine(
                &mut checks,
                &[file("shader.wgsl", zero), file("src/main.rs", RUST)],
            );
            assert_eq!(checks[0].diagnosis, Some(Diagnosis::WZero), "{symptom}");
            assert!(checks[0]
                .message
                .contains("shader.wgsl:1 writes the clip position with w = 0.0"));
            assert_eq!(checks[0].hints, ["Write the clip position with w = 1.0."]);
        }
        // A culled triangle cannot fill the target: a uniform one keeps its own diagnosis.
        let cw = RUST.replace("FrontFace::Ccw", "FrontFace::Cw");
        let mut checks = [failed(Diagnosis::Uniform), failed(Diagnosis::NothingDrawn)];
        refine(
            &mut checks,
            &[file("shader.wgsl", fine), file("src/main.rs", &cw)],
        );
        assert_eq!(checks[0].diagnosis, Some(Diagnosis::Uniform));
        assert_eq!(checks[1].diagnosis, Some(Diagnosis::Culled));
    }

    #[test]
    fn w_zero_culled_and_neither_are_told_apart() {
        let fine = "    out.clip_position = vec4f(in.position, 1.0);";
        let zero = "    out.clip_position = vec4f(in.position, 0.0); // oops";
        assert_eq!(
            find(&[file("shader.wgsl", zero), file("src/main.rs", RUST)]).map(|c| c.0),
            Some(Diagnosis::WZero)
        );
        assert_eq!(
            find(&[file("shader.wgsl", fine), file("src/main.rs", RUST)]),
            None
        );
        let cw = RUST.replace("FrontFace::Ccw", "FrontFace::Cw");
        let clue = find(&[file("shader.wgsl", fine), file("src/main.rs", &cw)]).unwrap();
        assert_eq!(clue.0, Diagnosis::Culled);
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

    #[test]
    fn a_short_draw_and_an_uncleared_pass_are_named_with_their_line() {
        let short = format!("{RUST}\n    pass.draw(0..2, 0..1);");
        let clue = find(&[file("src/main.rs", &short)]).unwrap();
        assert_eq!(clue.0, "too_few_vertices");
        assert!(clue.1.contains("main.rs:8 draws 2 vertices"), "{}", clue.1);
        let fine = format!("{RUST}\n    pass.draw(0..3, 0..1);");
        assert_eq!(find(&[file("src/main.rs", &fine)]), None);
        let discard = "load: wgpu::LoadOp::Clear(c),\nstore: wgpu::StoreOp::Discard,";
        let (why, _) = not_cleared(&[file("src/main.rs", discard)]).unwrap();
        assert!(
            why.contains("main.rs:2 ends the pass with StoreOp::Discard"),
            "{why}"
        );
        let load = "load: wgpu::LoadOp::Load,\nstore: wgpu::StoreOp::Store,";
        let (why, _) = not_cleared(&[file("src/main.rs", load)]).unwrap();
        assert!(
            why.contains("main.rs:1 starts the pass with LoadOp::Load"),
            "{why}"
        );
        assert_eq!(
            not_cleared(&[file("src/main.rs", "load: wgpu::LoadOp::Clear(c),")]),
            None
        );
    }

    #[test]
    fn lines_where_points_are_wanted_are_named_with_their_line() {
        let points =
            "primitive: wgpu::PrimitiveState {\n    topology: wgpu::PrimitiveTopology::PointList,";
        assert_eq!(not_points(&[file("src/main.rs", points)]), None);
        let lines = points.replace("PointList", "LineList");
        let (why, hint) = not_points(&[file("src/main.rs", &lines)]).unwrap();
        assert!(
            why.starts_with("exercises/ex2/src/main.rs:2 draws with PrimitiveTopology::LineList"),
            "{why}"
        );
        assert!(hint.contains("PointList"), "{hint}");
        assert_eq!(not_points(&[file("src/main.rs", "no pipeline")]), None);
    }
}
