//! The diff report: for every scene, a submission's output beside the solution's and the
//! committed reference, with a difference heatmap, the grader's metrics and a summary of where
//! buffers differ; then each source file's diff against the solution. One model, written as
//! one self-contained HTML file (`html.rs`) by `harness diff` and `harness bless`.

pub mod base64;
pub mod buffers;
pub mod heatmap;
pub mod html;
pub mod shell;
pub mod source;

use crate::report::CheckResult;
use image::RgbaImage;

/// The whole report.
#[derive(Debug, Clone)]
pub struct DiffReport {
    /// The page's heading, e.g. `ex2 Draw a coloured triangle: exercises/ex2 against the solution`.
    pub title: String,
    /// Lines under the heading: what was compared, on which adapter, the score.
    pub summary: Vec<String>,
    /// One section per scene, in course order.
    pub scenes: Vec<SceneDiff>,
    /// One diff per source file.
    pub sources: Vec<source::SourceDiff>,
}

/// One scene.
#[derive(Debug, Clone)]
pub struct SceneDiff {
    /// The scene's name (`triangle`).
    pub name: String,
    /// Its title as the grader prints it (`scene triangle (256x256)`).
    pub title: String,
    /// `pass`, `fail`, `skipped`, or a word of the caller's (`changed`), with the message.
    pub verdict: String,
    /// The grader's message for the scene.
    pub message: String,
    /// The images side by side.
    pub pictures: Vec<Picture>,
    /// Name and value, already formatted.
    pub metrics: Vec<(String, String)>,
    /// Other checks of the scene (particle buffer, named outputs): name, verdict, message.
    pub checks: Vec<(String, String, String)>,
    /// Where buffers differ.
    pub buffers: Vec<buffers::BufferSummary>,
}

/// One image, or why there is none.
#[derive(Debug, Clone)]
pub struct Picture {
    /// Caption, e.g. `submission`, `difference from the reference`.
    pub label: String,
    /// The image.
    pub image: Result<RgbaImage, String>,
}

impl Picture {
    /// An image with a caption.
    pub fn new(label: impl Into<String>, image: RgbaImage) -> Self {
        Picture {
            label: label.into(),
            image: Ok(image),
        }
    }

    /// A caption and why there is no image.
    pub fn absent(label: impl Into<String>, why: impl Into<String>) -> Self {
        Picture {
            label: label.into(),
            image: Err(why.into()),
        }
    }
}

/// The checks of `grade_scenes`, one group per scene (each scene check opens a group): the diff
/// report's and the student's page's (`page/html.rs`) sections.
pub fn group_by_scene(checks: Vec<CheckResult>) -> Vec<Vec<CheckResult>> {
    let mut groups: Vec<Vec<CheckResult>> = Vec::new();
    for check in checks {
        if matches!(check.name, crate::check_id::CheckId::Scene(_)) || groups.is_empty() {
            groups.push(Vec::new());
        }
        groups.last_mut().expect("pushed").push(check);
    }
    groups
}
