//! The `colour` comparison: the whole target must be one colour, the reference's. Used for
//! Exercise 1, where a fact (one pixel value) says more than an image metric.

use super::diagnose::{channel_permutation, Permutation};
use super::{close, fraction_not, rgb, stored_in};
use crate::report::{CheckResult, Diagnosis};
use headless::protocol::TargetFormat;
use image::RgbaImage;

/// Largest share of pixels allowed to differ from the top-left one in a "uniform" image.
const UNIFORM_SLACK: f64 = 0.001;

/// sRGB-encoded value (0..1) to linear light.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light (0..1) to sRGB-encoded.
pub fn linear_to_srgb(l: f64) -> f64 {
    if l <= 0.003_130_8 {
        12.92 * l
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

fn map_bytes(p: [u8; 3], f: fn(f64) -> f64) -> [u8; 3] {
    p.map(|c| (f(c as f64 / 255.0) * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// Grades a uniform-colour scene. Colours are quoted as the bytes of `target`, the scene's
/// target format, and say so (as `picture.rs` does).
pub fn grade(
    check: CheckResult,
    actual: &RgbaImage,
    expected: &RgbaImage,
    tolerance: u8,
    target: Option<TargetFormat>,
) -> CheckResult {
    let stored = stored_in(target);
    let e = *expected.get_pixel(0, 0);
    let a = *actual.get_pixel(0, 0);
    let (a3, e3) = ([a[0], a[1], a[2]], [e[0], e[1], e[2]]);
    let uneven = fraction_not(actual, a3, tolerance);
    if uneven > UNIFORM_SLACK {
        return check
            .fail(format!(
                "The target is not one colour: {:.1}% of pixels differ from the top-left one, \
                 {}{stored}. Exercise 1 only clears: the whole target should be {}.",
                uneven * 100.0,
                rgb(a),
                rgb(e)
            ))
            .diagnose(Diagnosis::NotUniform)
            .hint(
                "Exercise 1 needs no draw call: a render pass whose load op is Clear does it all.",
            );
    }
    if a.0 == [0, 0, 0, 0] {
        return check
            .fail(
                "The target is still transparent black, rgb(0, 0, 0) with alpha 0: nothing cleared \
                 it.",
            )
            .diagnose(Diagnosis::NothingRendered)
            .hint(
                "Begin a render pass on target.view with `load: wgpu::LoadOp::Clear(...)` and \
                 `store: wgpu::StoreOp::Store`, then submit the encoder with gpu.queue.submit.",
            );
    }
    if close(a3, e3, tolerance) {
        return check.pass(format!("The target is {} as expected.", rgb(e)));
    }
    let clear = |p: [u8; 3]| {
        format!(
            "({:.3}, {:.3}, {:.3})",
            p[0] as f64 / 255.0,
            p[1] as f64 / 255.0,
            p[2] as f64 / 255.0
        )
    };
    let srgb_tolerance = tolerance.max(2);
    if close(a3, map_bytes(e3, linear_to_srgb), srgb_tolerance) {
        return check
            .fail(format!(
                "The target is {}{stored}, but should be {}: your colour was gamma-encoded once \
                 too often. The course's values {} are already sRGB-encoded, and this target \
                 stores them as written.",
                rgb(a),
                rgb(e),
                clear(e3)
            ))
            .diagnose(Diagnosis::SrgbEncodedTwice)
            .hint(format!(
                "Clear with {} directly, without converting them. (On an Rgba8UnormSrgb target \
                 the GPU would encode them itself and you would see this same washed-out {}.)",
                clear(e3),
                rgb(a)
            ));
    }
    if close(a3, map_bytes(e3, srgb_to_linear), srgb_tolerance) {
        return check
            .fail(format!(
                "The target is {}{stored}, but should be {}: your clear values are cornflower \
                 blue converted to linear light. That is right for an sRGB target, where the GPU \
                 encodes on store, but this target stores values as written.",
                rgb(a),
                rgb(e)
            ))
            .diagnose(Diagnosis::SrgbDecoded)
            .hint(format!(
                "Clear with the sRGB values {} as the course does.",
                clear(e3)
            ));
    }
    if let Some(p) = channel_permutation(a3, e3, tolerance) {
        return swapped(check, p, a, e, &stored, &clear(e3));
    }
    check
        .fail(format!(
            "The target is {}{stored}, but should be {} (clear values {}). Your clear values look \
             like {}.",
            rgb(a),
            rgb(e),
            clear(e3),
            clear(a3)
        ))
        .diagnose(Diagnosis::WrongColour)
        .hint("wgpu::Color takes r, g, b, a from 0.0 to 1.0: divide 0-255 values by 255.")
}

fn swapped(
    check: CheckResult,
    p: Permutation,
    a: image::Rgba<u8>,
    e: image::Rgba<u8>,
    stored: &str,
    values: &str,
) -> CheckResult {
    check
        .fail(format!(
            "The target is {}{stored}, but should be {}: {}.",
            rgb(a),
            rgb(e),
            p.describe()
        ))
        .diagnose(Diagnosis::ChannelsSwapped)
        // wgpu::Color's fields are named, so "in that order" was no help (student trial):
        // the values themselves are.
        .hint(format!(
            "Give each of wgpu::Color's fields its own value: (r, g, b) = {values}, a: 1.0."
        ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(c: [u8; 4]) -> RgbaImage {
        RgbaImage::from_pixel(64, 64, image::Rgba(c))
    }

    fn verdict(actual: [u8; 4]) -> (bool, Option<Diagnosis>) {
        let r = grade(
            CheckResult::new("scene:clear", "clear", 10.0),
            &solid(actual),
            &solid([100, 149, 237, 255]),
            2,
            Some(TargetFormat::Rgba8Unorm),
        );
        (r.passed, r.diagnosis)
    }

    #[test]
    fn colours_are_quoted_as_the_bytes_of_the_target() {
        let r = grade(
            CheckResult::new("scene:clear", "clear", 10.0),
            &solid([255, 0, 0, 255]),
            &solid([100, 149, 237, 255]),
            2,
            Some(TargetFormat::Rgba8Unorm),
        );
        assert!(
            r.message
                .starts_with("The target is rgb(255, 0, 0) (bytes of the Rgba8Unorm target), but"),
            "{}",
            r.message
        );
    }

    #[test]
    fn transfer_functions_invert_each_other() {
        for i in 0..=255 {
            let c = i as f64 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-9);
        }
    }

    #[test]
    fn each_mistake_gets_its_diagnosis() {
        assert_eq!(verdict([100, 149, 237, 255]), (true, None));
        assert_eq!(verdict([101, 148, 237, 255]), (true, None));
        assert_eq!(verdict([0, 0, 0, 0]).1, Some(Diagnosis::NothingRendered));
        assert_eq!(
            verdict([168, 201, 245, 255]).1,
            Some(Diagnosis::SrgbEncodedTwice)
        );
        assert_eq!(verdict([32, 76, 216, 255]).1, Some(Diagnosis::SrgbDecoded));
        assert_eq!(
            verdict([237, 149, 100, 255]).1,
            Some(Diagnosis::ChannelsSwapped)
        );
        assert_eq!(verdict([255, 0, 0, 255]).1, Some(Diagnosis::WrongColour));
    }

    #[test]
    fn a_target_of_two_colours_is_not_uniform() {
        let mut img = solid([100, 149, 237, 255]);
        for x in 0..64 {
            img.put_pixel(x, 10, image::Rgba([0, 0, 0, 255]));
        }
        let r = grade(
            CheckResult::new("scene:c", "c", 1.0),
            &img,
            &solid([100, 149, 237, 255]),
            2,
            Some(TargetFormat::Rgba8Unorm),
        );
        assert_eq!(r.diagnosis, Some(Diagnosis::NotUniform));
    }
}
