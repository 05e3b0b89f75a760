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
