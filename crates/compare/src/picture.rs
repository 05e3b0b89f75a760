//! The `ssim` comparison: canonical SSIM (lowest of R, G, B) against the reference, and on
//! failure the diagnosis that explains it.

use super::diagnose::{Mask, PERMUTATIONS};
use super::{fraction_not, rgb, stored_in};
use crate::metric::ssim::ColourSsim;
use crate::report::{CheckResult, Diagnosis};
use image::RgbaImage;

/// Overlap of drawn pixels above which two shapes count as the same.
const SAME_SHAPE_IOU: f64 = 0.9;

/// What the picture check knows beyond the two images.
pub struct PictureContext<'a> {
    /// The texture diagnoses apply (`diagnoses = ["texture"]` in the course file).
    pub texture: bool,
    /// The signed distance field diagnoses and edge band apply (`diagnoses = ["sdf"]`).
    pub sdf: bool,
    /// The pass mark.
    pub min_ssim: f64,
    /// The scene's variant (`frame.variant`): exercise 7's placement of the glyph.
    pub variant: Option<&'a str>,
    /// The exercise animates with time (a mirrored shape then means a reversed rotation).
    pub animated: bool,
    /// For animated exercises: the student's image of the first scene, when this is another
    /// scene at a different time, with that scene's name.
    pub first_scene: Option<(&'a str, &'a RgbaImage, &'a RgbaImage)>,
    /// For animated exercises: how fast the student's shape turns beside the reference's,
    /// measured over every scene (`turn.rs`), when it could be.
    pub turning: Option<super::turn::Turning>,
    /// For the `sdf` diagnoses: how the student's edge band behaves across every fill scene
    /// (`sdf::scaling`), which tells a fixed band from a band from fwidth with the wrong factor.
    pub band_scaling: Option<super::sdf::Scaling>,
    /// The scene's target format, named where colours are quoted (they are the stored bytes).
    pub target: Option<headless::protocol::TargetFormat>,
    /// The student's Rust clears the target (no framework runner draws the background), so a
    /// background unlike the reference's is their clear colour.
    pub clears: bool,
}

// The graded score lives below this dispatcher and the comparators that use it (`score.rs`);
// re-exported so `picture::graded_ssim` is what it was.
pub use crate::score::{graded_and_whole_ssim, graded_ssim};

/// Grades one scene by SSIM and explains a failure.
pub fn grade(
    check: CheckResult,
    actual: &RgbaImage,
    expected: &RgbaImage,
    ctx: &PictureContext<'_>,
) -> CheckResult {
    let (score, whole) = match graded_and_whole_ssim(actual, expected) {
        Ok((s, whole)) => (s, whole.score()),
        Err(e) => return check.fail(format!("The image could not be compared: {e}.")),
    };
    let mut check = with_metrics(check, &score, ctx.min_ssim).metric("ssim_whole_image", whole);
    // Exercise 7 also grades the anti-aliasing band's width (compare/sdf.rs).
    let bands = super::sdf::measure(ctx.sdf, ctx.variant, actual, expected);
    if let Some(b) = bands {
        check = check
            .metric("edge_band_px", b.actual)
            .metric("edge_band_px_reference", b.expected);
    }
    let s = score.score();
    let bands_hold = bands.is_none_or(|b| b.holds());
    if s >= ctx.min_ssim && bands_hold {
        let edge = bands.map_or(String::new(), |b| {
            format!(
                " Edge {:.1} px wide (reference {:.1} px).",
                b.actual, b.expected
            )
        });
        return check.pass(format!(
            "Matches the reference: similarity {s:.4}, needs {:.2} (SSIM of the drawn area).{edge}",
            ctx.min_ssim
        ));
    }
    let headline = if s >= ctx.min_ssim {
        format!(
            "Looks like the reference (similarity {s:.4}, needs {:.2}), but the edge does not \
             hold its quality.",
            ctx.min_ssim
        )
    } else {
        format!(
            "Differs from the reference: similarity {s:.4}, needs {:.2} (SSIM of the drawn area, \
             lowest colour channel: red {:.3}, green {:.3}, blue {:.3}).",
            ctx.min_ssim, score.red, score.green, score.blue
        )
    };
    explain(check, &headline, actual, expected, ctx)
}

/// The right shape on another background: the clear colour differs. (why, hint), with the clear
/// values that give the reference's background on this target.
fn wrong_background(
    actual: &RgbaImage,
    expected: &RgbaImage,
    target: Option<headless::protocol::TargetFormat>,
) -> Option<(String, String)> {
    let (a, e) = (*actual.get_pixel(0, 0), *expected.get_pixel(0, 0));
    let (own, theirs) = ([a[0], a[1], a[2]], [e[0], e[1], e[2]]);
    if super::close(own, theirs, 2) {
        return None;
    }
    let shape = Mask::drawn(actual, own).iou(&Mask::drawn(expected, theirs));
    if shape < SAME_SHAPE_IOU {
        return None;
    }
    // An sRGB target encodes the clear values on store: the bytes are their encoding.
    let srgb = target == Some(headless::protocol::TargetFormat::Rgba8UnormSrgb);
    let value = |byte: u8| {
        let stored = byte as f64 / 255.0;
        if srgb {
            super::colour::srgb_to_linear(stored)
        } else {
            stored
        }
    };
    Some((
        format!(
            "The shape is right, but the background is {} where the reference's is {}{}: the \
             clear colour differs.",
            rgb(a),
            rgb(e),
            stored_in(target)
        ),
        format!(
            "Clear the render pass to the reference's background: LoadOp::Clear(wgpu::Color {{ r: \
             {:.3}, g: {:.3}, b: {:.3}, a: 1.0 }}).",
            value(e[0]),
            value(e[1]),
            value(e[2])
        ),
    ))
}

fn with_metrics(check: CheckResult, score: &ColourSsim, threshold: f64) -> CheckResult {
    check
        .metric("ssim", score.score())
        .metric("ssim_threshold", threshold)
        .metric("ssim_red", score.red)
        .metric("ssim_green", score.green)
        .metric("ssim_blue", score.blue)
}

fn explain(
    check: CheckResult,
    headline: &str,
    actual: &RgbaImage,
    expected: &RgbaImage,
    ctx: &PictureContext<'_>,
) -> CheckResult {
    let bg = *expected.get_pixel(0, 0);
    let background = [bg[0], bg[1], bg[2]];
    let first = *actual.get_pixel(0, 0);

    if fraction_not(actual, [0, 0, 0], 0) == 0.0 && actual.pixels().all(|p| p[3] == 0) {
        return check
            .fail(format!(
                "{headline} The target is still transparent black: nothing cleared it or drew \
                 into it."
            ))
            .diagnose(Diagnosis::NothingRendered)
            .hint(
                "Begin a render pass on target.view (load: Clear, store: Store), draw in it, and \
                 submit the encoder with gpu.queue.submit.",
            );
    }
    if let Some((code, why, hint)) =
        super::sdf::diagnose(ctx.sdf, ctx.variant, actual, expected, ctx.band_scaling)
    {
        return check
            .fail(format!("{headline} {why}"))
            .diagnose(code)
            .hint(hint);
    }
    if fraction_not(actual, [first[0], first[1], first[2]], 2) == 0.0 {
        if super::close([first[0], first[1], first[2]], background, 2) {
            return check
                .fail(format!(
                    "{headline} Only the background {}{} was drawn: no triangle reached the \
                     target.",
                    rgb(bg),
                    stored_in(ctx.target)
                ))
                .diagnose(Diagnosis::NothingDrawn)
                .hint(
                    "Check the winding order and cull mode (with front_face Ccw and cull_mode \
                     Back, clockwise triangles are dropped), the vertex layout (stride, offsets, \
                     formats), the draw call's vertex count, and that the vertex shader writes \
                     the clip position with w = 1.0.",
                );
        }
        return check
            .fail(format!(
                "{headline} The whole target is one colour, {}, where the reference shows a \
                 triangle on {}{}.",
                rgb(first),
                rgb(bg),
                stored_in(ctx.target)
            ))
            .diagnose(Diagnosis::Uniform)
            .hint("Check the clear colour of the render pass and that the draw call runs.");
    }
    if let Some(wrong) = ctx
        .clears
        .then(|| wrong_background(actual, expected, ctx.target))
        .flatten()
    {
        return check
            .fail(format!("{headline} {}", wrong.0))
            .diagnose(Diagnosis::WrongBackground)
            .hint(wrong.1);
    }
    if let Some((code, why, hint)) = super::texture::diagnose(ctx.texture, actual, expected) {
        return check
            .fail(format!("{headline} {why}"))
            .diagnose(code)
            .hint(hint);
    }
    for p in PERMUTATIONS {
        let permuted = p.apply_image(actual);
        if graded_ssim(&permuted, expected).is_ok_and(|s| s.score() >= ctx.min_ssim) {
            return check
                .fail(format!(
                    "{headline} The shape is right but {}.",
                    p.describe()
                ))
                .diagnose(Diagnosis::ChannelsSwapped)
                .hint(
                    "Check the order of the colour components in the vertex data and in what \
                     the fragment shader returns, and the vertex attribute offsets.",
                );
        }
    }
    if let Some((name, first_actual, first_expected)) = ctx.first_scene {
        let same_as_first = graded_ssim(actual, first_actual).is_ok_and(|s| s.score() >= 0.999);
        let reference_moves =
            graded_ssim(expected, first_expected).is_ok_and(|s| s.score() < ctx.min_ssim);
        if same_as_first && reference_moves {
            return check
                .fail(format!(
                    "{headline} Your image is the same as at scene {name}: the triangle does not \
                     move with time."
                ))
                .diagnose(Diagnosis::IgnoresTime)
                .hint(
                    "Write frame.time into the uniform buffer every frame (queue.write_buffer), \
                     bind its group, and use the time in the vertex shader. Where the course \
                     writes start_time.elapsed().as_secs_f32(), use frame.time: the grader \
                     chooses each scene's time, and your own clock never matches it.",
                );
        }
    }
    // The image undone by a flip, turn, shift or scale, or re-toned, matches: name that.
    if let Some((code, why, hint)) =
        super::geometry::diagnose(actual, expected, background, ctx.min_ssim)
            .or_else(|| super::tone::diagnose(actual, expected, background, ctx.min_ssim))
    {
        return check
            .fail(format!("{headline} {why}"))
            .diagnose(code)
            .hint(hint);
    }
    // A shape that turns, at the wrong speed or the wrong way: say how fast.
    if let Some((code, why, hint)) = ctx
        .first_scene
        .and(ctx.turning.as_ref())
        .and_then(super::turn::diagnose)
    {
        return check
            .fail(format!("{headline} {why}"))
            .diagnose(code)
            .hint(hint);
    }
    let drawn = Mask::drawn(actual, background);
    let wanted = Mask::drawn(expected, background);
    let direct = drawn.iou(&wanted);
    if drawn.iou(&wanted.mirrored_x()) >= SAME_SHAPE_IOU && direct < SAME_SHAPE_IOU {
        let (code, why, hint) = if ctx.animated {
            (
                Diagnosis::RotatesWrongWay,
                "The shape is the reference's mirrored left to right: the triangle turns the \
                 wrong way (clockwise).",
                "The course turns counter-clockwise: x' = x * cos(a) - y * sin(a), y' = x * \
                 sin(a) + y * cos(a). Check the signs.",
            )
        } else {
            (
                Diagnosis::Mirrored,
                "The shape is the reference's mirrored left to right.",
                "Check the signs of the x coordinates in the vertex data and in the vertex \
                 shader.",
            )
        };
        return check
            .fail(format!("{headline} {why}"))
            .diagnose(code)
            .hint(hint);
    }
    if drawn.iou(&wanted.flipped_y()) >= SAME_SHAPE_IOU && direct < SAME_SHAPE_IOU {
        return check
            .fail(format!(
                "{headline} The shape is the reference's upside down."
            ))
            .diagnose(Diagnosis::UpsideDown)
            .hint("Clip space has y pointing up: check the signs of the y coordinates.");
    }
    if direct >= SAME_SHAPE_IOU {
        return check
            .fail(format!(
                "{headline} The shape is in the right place but its colours are off."
            ))
            .diagnose(Diagnosis::WrongColours)
            .hint(
                "Check where the colours come from (the vertex data, a uniform, a texture, or what \
                 the fragment shader computes from them) and what the fragment shader returns.",
            );
    }
    check
        .fail(format!(
            "{headline} The drawn area overlaps the reference's by {:.0}%.",
            direct * 100.0
        ))
        .diagnose(Diagnosis::Differs)
        .hint("Open the actual, expected and difference images named below side by side.")
}
