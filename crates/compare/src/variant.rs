//! Bonus scenes told apart by `frame.variant`: a failing one whose image is the very image the
//! submission drew for another scene of the same size and another variant (or none), while the
//! two references differ, shows that the variant had no effect. The bonus was then not
//! attempted, which the text report says instead of "not passed" (`render/text.rs`).

use crate::course::{ExerciseSpec, SceneSpec};
use crate::report::{CheckResult, Diagnosis};
use crate::score::graded_ssim;
use crate::SceneImage;
use image::RgbaImage;

/// `check` (scene `i`'s failed image check) refined when the evidence shows that its variant
/// had no effect; otherwise unchanged.
pub fn explain(
    check: CheckResult,
    i: usize,
    exercise: &ExerciseSpec,
    scenes: &[SceneSpec],
    images: &[SceneImage],
    expected: &[RgbaImage],
) -> CheckResult {
    let scene = &scenes[i];
    // Only where the student's own code reads the variant (a framework's runner reads it for
    // itself, as Exercise 7's placements), and only for a bonus scene that failed.
    let (Some(variant), true, None, false) = (
        scene.variant.as_deref(),
        scene.bonus,
        exercise.framework,
        check.passed,
    ) else {
        return check;
    };
    let Some(Ok(mine)) = images.get(i) else {
        return check;
    };
    let min_ssim = scene.pass_mark();
    let twin = scenes.iter().enumerate().find(|&(j, other)| {
        j != i
            && other.variant.as_deref() != Some(variant)
            && (other.width, other.height) == (scene.width, scene.height)
            && other.time == scene.time
            && matches!(images.get(j), Some(Ok(o)) if o.image == mine.image)
            // The references must tell the two apart, or the same image proves nothing.
            && graded_ssim(&expected[j], &expected[i]).is_ok_and(|s| s.score() < min_ssim)
    });
    let Some((_, other)) = twin else {
        return check;
    };
    let drawn_as = match other.variant.as_deref() {
        Some(v) => format!("scene {} (variant \"{v}\")", other.name),
        None => format!("scene {} (no variant)", other.name),
    };
    let mut check = check;
    check.message = format!(
        "{} Your code does not act on frame.variant \"{variant}\": this image is exactly the one \
         it drew for {drawn_as}, whose reference differs. This bonus was not attempted.",
        check.message.trim_end()
    );
    check.hints.clear();
    check.diagnose(Diagnosis::VariantIgnored).hint(
        "A bonus scene passes its challenge to render as frame.variant (Some(\"...\"), None in \
         the course's own scenes): match on it and draw what that challenge asks for (the top of \
         your src/main.rs lists them). Bonus points never fail the exercise.",
    )
}
