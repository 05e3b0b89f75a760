//! The names a course file may use that the comparators give meaning to. The course model holds
//! them so that [`crate::course::Course::load`] can refuse any other name when it loads (a
//! hint that would never show, an output no fact grades); the comparators (kata-compare's
//! `hints` and `facts`) re-export them and their tests keep them true.

/// The diagnoses an exercise's course file may give its own hint for: those the shared image
/// comparators make (a hint for any other code would never be shown, so the course refuses it).
pub const HINTABLE: &[&str] = &[
    "nothing_rendered",
    "nothing_drawn",
    "w_zero",
    "culled",
    "uniform",
    "channels_swapped",
    "ignores_time",
    "upside_down",
    "mirrored",
    "rotated",
    "offset",
    "scaled",
    "srgb_encoded_twice",
    "srgb_decoded",
    "too_dark",
    "too_bright",
    "turns_in_degrees",
    "rotates_wrong_way",
    "rotation_speed",
    "wrong_colours",
    "differs",
];

/// The facts the grader knows, by the output name a scene lists in `outputs`.
pub const FACTS: [&str; 1] = ["checkerboard"];

/// The title of the `output:SCENE:NAME` check of the fact `name` in scene `scene` (hidden or
/// not): here, with the facts' names, so that the plan (kata-plan) names its checks without
/// linking the comparators (`compare::facts::title` is this).
pub fn fact_title(name: &str, scene: &str, hidden: bool) -> String {
    match name {
        "checkerboard" if hidden => format!(
            "make_checkerboard(256, 256, 32) returns the course's bytes (hidden scene {scene})"
        ),
        "checkerboard" => "make_checkerboard(256, 256, 32) returns the course's bytes".to_string(),
        _ => format!("{name} of scene {scene}"),
    }
}
