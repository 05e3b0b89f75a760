//! Named outputs graded as facts: bytes a scene collects from `Exercise::output`, compared with
//! what the course's reference function gives (Exercise 4's `checkerboard`).
//!
//! The checkerboard is graded on its bytes, not only through the picture: a mistake the image
//! cannot show (alpha 0 under a REPLACE blend still draws the right greys) or shows ambiguously
//! (with an even number of cells, a checkerboard with its colours swapped and one flipped upside
//! down are the same picture) is named exactly here, with the first pixel that differs.

use crate::course::SceneSpec;
use crate::report::CheckResult;
use crate::report::Diagnosis;

/// The course's call, `make_checkerboard(256, 256, 32)`: width, height, cell size.
pub const COURSE_CHECKERBOARD: (u32, u32, u32) = (256, 256, 32);

/// The light and dark grey of the course's checkerboard.
const LIGHT: u8 = 255;
const DARK: u8 = 80;

/// The facts the grader knows, by the output name a scene lists in `outputs` (the course model
/// holds the list, so that it can refuse others when it loads).
pub use kata_course::vocabulary::FACTS;

/// The title of the `output:SCENE:NAME` check: the course vocabulary's (the plan names the
/// check without linking the comparators).
pub fn title(name: &str, scene: &SceneSpec) -> String {
    kata_course::vocabulary::fact_title(name, &scene.name, scene.hidden)
}

/// Grades one named output; `check` is the planned `output:` check, `bytes` is `None` when
/// the submission did not produce it. Which fact grades it is the output's name (the course
/// loader refuses names not in [`FACTS`]); its points are the scene's `output_points`.
pub fn grade(check: CheckResult, name: &str, bytes: Option<&[u8]>) -> CheckResult {
    match name {
        "checkerboard" => grade_checkerboard(check, bytes),
        _ => check.fail(format!(
            "the harness has no grader for output `{name}` (a course file error)"
        )),
    }
}

/// The course's `make_checkerboard`, the reference the student's bytes are compared with.
pub fn make_checkerboard(width: u32, height: u32, cell_size: u32) -> Vec<u8> {
    let mut pixels = Vec::with_capacity((width * height * 4) as usize);
    for y in 0..height {
        for x in 0..width {
            let is_white = ((x / cell_size) + (y / cell_size)).is_multiple_of(2);
            let val = if is_white { LIGHT } else { DARK };
            pixels.extend_from_slice(&[val, val, val, 255]);
        }
    }
    pixels
}

/// A checkerboard mistake: its code, what is wrong, and what to try.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// The diagnosis code.
    pub code: Diagnosis,
    /// What is wrong, in the course's terms.
    pub message: String,
    /// What to try.
    pub hint: String,
}

fn grade_checkerboard(check: CheckResult, bytes: Option<&[u8]>) -> CheckResult {
    let Some(bytes) = bytes else {
        return check
            .fail(
                "Your code gave no `checkerboard` output: the grader cannot see what \
                 make_checkerboard returned.",
            )
            .diagnose(Diagnosis::OutputMissing)
            .hint(
                "Keep the bytes make_checkerboard(256, 256, 32) returns in your struct (the \
                 stub's `checkerboard` field) and return them from `output` for the name \
                 \"checkerboard\", as the stub does.",
            );
    };
    let (w, h, cell) = COURSE_CHECKERBOARD;
    match examine(bytes, w, h, cell) {
        None => check.pass(format!(
            "make_checkerboard(256, 256, 32) returned the course's {} bytes: {}x{} cells of \
             {cell} pixels, {LIGHT} and {DARK} grey, alpha 255.",
            bytes.len(),
            w / cell,
            h / cell
        )),
        Some(f) => check.fail(f.message).diagnose(f.code).hint(f.hint),
    }
}

/// What is wrong with `actual` as `make_checkerboard(width, height, cell)`, or `None` when it
/// is exactly the course's bytes.
pub fn examine(actual: &[u8], width: u32, height: u32, cell: u32) -> Option<Finding> {
    let expected = make_checkerboard(width, height, cell);
    if actual == expected.as_slice() {
        return None;
    }
    let call = format!("make_checkerboard({width}, {height}, {cell})");
    if actual.len() != expected.len() {
        return Some(Finding {
            code: Diagnosis::CheckerboardSize,
            message: format!(
                "{call} returned {} bytes; {width}x{height} RGBA pixels are {} (4 bytes per \
                 pixel). {}",
                actual.len(),
                expected.len(),
                what_length_means(actual.len(), width, height)
            ),
            hint: "Push 4 bytes (R, G, B, A) for every pixel: `for y in 0..height { for x in \
                   0..width { ... } }`, and call it as make_checkerboard(256, 256, 32), the size \
                   of the texture."
                .to_string(),
        });
    }
    let first = first_difference(actual, &expected, width);
    let inverted: Vec<u8> = expected
        .chunks_exact(4)
        .flat_map(|p| {
            let v = if p[0] == LIGHT { DARK } else { LIGHT };
            [v, v, v, 255]
        })
        .collect();
    if actual == inverted.as_slice() {
        return Some(Finding {
            code: Diagnosis::CheckerboardInverted,
            message: format!(
                "The light and dark cells are swapped: {DARK} where {LIGHT} belongs. The \
                 top-left cell, (x / cell_size + y / cell_size) even, is the light one. {first}"
            ),
            hint: format!(
                "`let val = if is_white {{ {LIGHT}u8 }} else {{ {DARK}u8 }};` with `is_white = \
                 ((x / cell_size) + (y / cell_size)) % 2 == 0`."
            ),
        });
    }
    // The course's pattern is symmetric in x and y: only a board that is not square shows
    // swapped loops.
    if width != height {
        let transposed = transpose(&expected, width, height);
        if actual == transposed.as_slice() {
            return Some(Finding {
                code: Diagnosis::CheckerboardTransposed,
                message: format!(
                    "Rows and columns are swapped: the bytes go down the columns instead of \
                     along the rows. {first}"
                ),
                hint: "The outer loop is over rows (`for y in 0..height`), the inner one over \
                       the pixels of a row (`for x in 0..width`): the texture's bytes are stored \
                       row by row, top row first."
                    .to_string(),
            });
        }
    }
    if let Some((size, swapped)) = other_cell_size(actual, width, height, cell) {
        let swapped = if swapped {
            ", and the light and dark cells are swapped"
        } else {
            ""
        };
        return Some(Finding {
            code: Diagnosis::CheckerboardCells,
            message: format!(
                "The cells are {size} pixels wide where the course's are {cell}{swapped}: \
                 {call} gives {}x{} cells of {cell} pixels. {first}",
                width / cell,
                height / cell
            ),
            hint: format!(
                "Call it as {call}: the third argument is the cell's size in pixels (the \
                 course's doc comment says \"8x8\": that counts the cells), and a pixel's cell \
                 is (x / cell_size, y / cell_size)."
            ),
        });
    }
    let alpha_off = actual.chunks_exact(4).filter(|p| p[3] != 255).count();
    let rgb_right = actual
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .all(|(a, e)| a[..3] == e[..3]);
    if alpha_off > 0 {
        let colours = if rgb_right {
            "The colours are right, but"
        } else {
            "The colours differ too, and"
        };
        return Some(Finding {
            code: Diagnosis::CheckerboardAlpha,
            message: format!(
                "{colours} {alpha_off} of {} pixels have an alpha other than 255 (the fourth \
                 byte of each pixel). {first}",
                actual.len() / 4
            ),
            hint: "Each pixel is 4 bytes in the order R, G, B, A: push the grey three times, \
                   then 255 for an opaque alpha."
                .to_string(),
        });
    }
    if let Some((light, dark)) = other_levels(actual, &expected) {
        return Some(Finding {
            code: Diagnosis::CheckerboardLevels,
            message: format!(
                "The pattern is right but its greys are {light} and {dark} where the course's \
                 are {LIGHT} and {DARK}. {first}"
            ),
            hint: format!(
                "Light cells are {LIGHT} (u8), dark cells {DARK}: bytes, not floats from 0 to 1."
            ),
        });
    }
    Some(Finding {
        code: Diagnosis::CheckerboardDiffers,
        message: format!("The bytes differ from {call}'s. {first}"),
        hint: format!(
            "Compare your make_checkerboard with the course's (section 12, step 4): {LIGHT} \
             where ((x / cell_size) + (y / cell_size)) % 2 == 0, {DARK} elsewhere, R, G, B the \
             same, alpha 255."
        ),
    })
}

/// What a wrong byte count can mean: every reading that fits, most likely first.
fn what_length_means(len: usize, width: u32, height: u32) -> String {
    let pixels = width as usize * height as usize;
    if len == 0 {
        return "It is empty.".to_string();
    }
    let mut readings = Vec::new();
    if len == pixels * 3 {
        readings.push("3 bytes per pixel: R, G, B without the alpha byte".to_string());
    }
    if len.is_multiple_of(4) {
        let n = len / 4;
        let side = (n as f64).sqrt().round() as usize;
        let (w, h) = (width as usize, height as usize);
        if side * side == n {
            readings.push(format!("{side}x{side} RGBA pixels"));
        } else if n.is_multiple_of(w) || n.is_multiple_of(h) {
            // One side kept, the other wrong (width x height, either way round).
            let kept = if n.is_multiple_of(w) { w } else { h };
            let other = n / kept;
            readings.push(format!("{other}x{kept} or {kept}x{other} RGBA pixels"));
        }
    }
    if len == pixels {
        readings.push("1 byte per pixel, where each needs R, G, B and A".to_string());
    }
    if readings.is_empty() {
        return if len.is_multiple_of(4) {
            format!("That is {} RGBA pixels.", len / 4)
        } else {
            format!("{len} is not a whole number of 4-byte pixels.")
        };
    }
    format!("That is {}.", readings.join(", or "))
}

/// "First difference at pixel (x, y): expected rgba(..), got rgba(..)." for two buffers of one
/// length.
fn first_difference(actual: &[u8], expected: &[u8], width: u32) -> String {
    let found = actual
        .chunks_exact(4)
        .zip(expected.chunks_exact(4))
        .position(|(a, e)| a != e);
    match found {
        None => String::new(),
        Some(i) => {
            let (a, e) = (&actual[i * 4..i * 4 + 4], &expected[i * 4..i * 4 + 4]);
            format!(
                "First difference at pixel ({}, {}): expected rgba({}, {}, {}, {}), got rgba({}, \
                 {}, {}, {}).",
                i as u32 % width,
                i as u32 / width,
                e[0],
                e[1],
                e[2],
                e[3],
                a[0],
                a[1],
                a[2],
                a[3]
            )
        }
    }
}

/// The pixels of a `width` x `height` RGBA image laid out column by column: what a loop over x
/// outside and y inside writes.
fn transpose(image: &[u8], width: u32, height: u32) -> Vec<u8> {
    let mut out = Vec::with_capacity(image.len());
    for x in 0..width as usize {
        for y in 0..height as usize {
            let i = (y * width as usize + x) * 4;
            out.extend_from_slice(&image[i..i + 4]);
        }
    }
    out
}

/// The cell size `actual` was made with, when it is the course's pattern with other cells
/// (and whether its colours are swapped too).
fn other_cell_size(actual: &[u8], width: u32, height: u32, cell: u32) -> Option<(u32, bool)> {
    // The first row's first run of one grey is the cell size (or the width, for one cell).
    let row = &actual[..(width as usize * 4).min(actual.len())];
    let run = row.chunks_exact(4).take_while(|p| p[0] == row[0]).count() as u32;
    if run == 0 || run == cell {
        return None;
    }
    let candidate = make_checkerboard(width, height, run);
    if actual == candidate.as_slice() {
        return Some((run, false));
    }
    let swapped: Vec<u8> = candidate
        .chunks_exact(4)
        .flat_map(|p| {
            let v = if p[0] == LIGHT { DARK } else { LIGHT };
            [v, v, v, 255]
        })
        .collect();
    (actual == swapped.as_slice()).then_some((run, true))
}

/// The two greys of `actual` when it has the course's pattern (light where the reference is
/// light, one other grey where it is dark, R = G = B) in other levels.
fn other_levels(actual: &[u8], expected: &[u8]) -> Option<(u8, u8)> {
    let (mut light, mut dark) = (None, None);
    for (a, e) in actual.chunks_exact(4).zip(expected.chunks_exact(4)) {
        if a[0] != a[1] || a[1] != a[2] {
            return None;
        }
        let slot = if e[0] == LIGHT { &mut light } else { &mut dark };
        match slot {
            None => *slot = Some(a[0]),
            Some(v) if *v == a[0] => {}
            Some(_) => return None,
        }
    }
    match (light, dark) {
        (Some(l), Some(d)) if l != d => Some((l, d)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn course() -> Vec<u8> {
        make_checkerboard(256, 256, 32)
    }

    #[test]
    fn the_course_bytes_pass_and_have_the_course_shape() {
        let bytes = course();
        assert_eq!(bytes.len(), 256 * 256 * 4);
        assert_eq!(&bytes[..4], &[255, 255, 255, 255]);
        assert_eq!(&bytes[32 * 4..32 * 4 + 4], &[80, 80, 80, 255]);
        assert_eq!(examine(&bytes, 256, 256, 32), None);
    }

    #[test]
    fn a_wrong_length_says_what_size_it_implies() {
        let f = examine(&make_checkerboard(128, 128, 32), 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardSize);
        assert!(f.message.contains("128x128 RGBA pixels"), "{}", f.message);
        let rgb: Vec<u8> = course()
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        let f = examine(&rgb, 256, 256, 32).unwrap();
        assert!(f.message.contains("without the alpha"), "{}", f.message);
        let f = examine(&make_checkerboard(264, 256, 32), 256, 256, 32).unwrap();
        assert!(
            f.message
                .contains("That is 264x256 or 256x264 RGBA pixels."),
            "{}",
            f.message
        );
    }

    #[test]
    fn inverted_cells_other_cells_alpha_and_levels_are_named() {
        let inverted: Vec<u8> = course()
            .chunks_exact(4)
            .flat_map(|p| {
                if p[0] == 255 {
                    [80, 80, 80, 255]
                } else {
                    [255; 4]
                }
            })
            .collect();
        let f = examine(&inverted, 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardInverted);
        assert!(
            f.message
                .contains("First difference at pixel (0, 0): expected rgba(255, 255, 255, 255), got rgba(80, 80, 80, 255)"),
            "{}",
            f.message
        );

        let f = examine(&make_checkerboard(256, 256, 8), 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardCells);
        assert!(f.message.contains("8 pixels wide"), "{}", f.message);
        assert!(f.message.contains("pixel (8, 0)"), "{}", f.message);

        let mut no_alpha = course();
        no_alpha.iter_mut().skip(3).step_by(4).for_each(|a| *a = 0);
        let f = examine(&no_alpha, 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardAlpha);
        assert!(
            f.message.starts_with("The colours are right"),
            "{}",
            f.message
        );

        let dim: Vec<u8> = course()
            .chunks_exact(4)
            .flat_map(|p| {
                if p[0] == 255 {
                    [200, 200, 200, 255]
                } else {
                    [80, 80, 80, 255]
                }
            })
            .collect();
        let f = examine(&dim, 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardLevels);
        assert!(f.message.contains("200 and 80"), "{}", f.message);
    }

    #[test]
    fn swapped_loops_show_only_on_a_non_square_board() {
        // At 256x256 the course's pattern is its own transpose: the loop order cannot matter.
        let square = transpose(&course(), 256, 256);
        assert_eq!(examine(&square, 256, 256, 32), None);
        let wide = make_checkerboard(64, 32, 8);
        let f = examine(&transpose(&wide, 64, 32), 64, 32, 8).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardTransposed);
        assert!(
            f.message.contains("First difference at pixel"),
            "{}",
            f.message
        );
    }

    #[test]
    fn anything_else_names_the_first_differing_pixel() {
        let mut bytes = course();
        let i = (3 * 256 + 40) * 4;
        bytes[i..i + 3].copy_from_slice(&[1, 2, 3]);
        let f = examine(&bytes, 256, 256, 32).unwrap();
        assert_eq!(f.code, Diagnosis::CheckerboardDiffers);
        assert!(
            f.message
                .contains("(40, 3): expected rgba(80, 80, 80, 255), got rgba(1, 2, 3, 255)"),
            "{}",
            f.message
        );
    }
}
