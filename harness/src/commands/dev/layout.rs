//! What the course's folders may hold: an exercise folder is `Cargo.toml`, `src/**/*.rs` and
//! the shaders its course file declares; `reference/` is the manifest and one PNG per
//! image-graded scene. Anything else is a stray file (a leftover `.orig`, notes, a misspelt
//! shader) that `dev check` reports, because a stub ships to students as it is.

use super::Finding;
use crate::course::{Course, ExerciseSpec};
use std::path::Path;

/// The graded source files of an exercise folder, relative to it (`src/main.rs`,
/// `shader.wgsl`), sorted; and its stray entries.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Listing {
    /// `src/**/*.rs` and the declared shaders that exist.
    pub sources: Vec<String>,
    /// Entries that are none of those, nor `Cargo.toml`.
    pub stray: Vec<String>,
}

/// Lists an exercise folder (stub or solution).
pub fn list_exercise(dir: &Path, exercise: &ExerciseSpec) -> Listing {
    let mut listing = Listing::default();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return listing;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let path = entry.path();
        if name == "src" && path.is_dir() {
            walk_src(&path, "src", &mut listing);
        } else if name == "Cargo.toml" && path.is_file() {
        } else if path.is_file() && exercise.shaders.iter().any(|s| s.file == name) {
            listing.sources.push(name);
        } else {
            listing
                .stray
                .push(if path.is_dir() { name + "/" } else { name });
        }
    }
    listing.sources.sort();
    listing.stray.sort();
    listing
}

fn walk_src(dir: &Path, relative: &str, listing: &mut Listing) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let rel = format!("{relative}/{name}");
        let path = entry.path();
        if path.is_dir() {
            walk_src(&path, &rel, listing);
        } else if path.is_file() && name.ends_with(".rs") {
            listing.sources.push(rel);
        } else {
            listing.stray.push(rel);
        }
    }
}

/// Stray and missing entries of `exercises/` or `solutions/` (`kind` names which): one folder
/// per course exercise, each holding only what [`list_exercise`] accepts.
pub fn check_exercise_folders(root: &Path, kind: &str, course: &Course) -> Vec<Finding> {
    let mut findings = Vec::new();
    for exercise in &course.exercises {
        let dir = root.join(&exercise.id);
        if !dir.is_dir() {
            findings.push(Finding::new(
                "layout",
                format!("{kind}/{}", exercise.id),
                format!(
                    "is missing: the course lists {} but there is no folder for it",
                    exercise.id
                ),
            ));
            continue;
        }
        let listing = list_exercise(&dir, exercise);
        if !listing
            .sources
            .iter()
            .any(|s| s == crate::submission::MAIN_RS)
        {
            findings.push(Finding::new(
                "layout",
                format!("{kind}/{}/src/main.rs", exercise.id),
                "is missing",
            ));
        }
        for shader in &exercise.shaders {
            if !listing.sources.contains(&shader.file) {
                findings.push(Finding::new(
                    "layout",
                    format!("{kind}/{}/{}", exercise.id, shader.file),
                    "is missing: the course file declares this shader",
                ));
            }
        }
        for stray in listing.stray {
            findings.push(Finding::new(
                "stray",
                format!("{kind}/{}/{stray}", exercise.id),
                "is not part of the exercise (Cargo.toml, src/**/*.rs and the declared shaders): \
                 delete it, or declare the shader in harness/course/",
            ));
        }
    }
    for name in entries(root) {
        if !course
            .exercises
            .iter()
            .any(|e| e.id == name.trim_end_matches('/'))
        {
            findings.push(Finding::new(
                "stray",
                format!("{kind}/{name}"),
                "is not an exercise of the course this harness was built with: delete it, or add \
                 harness/course/NAME.toml (named for the exercise's id) and rebuild the harness \
                 (`cargo run -p harness` rebuilds it; the course is compiled in)",
            ));
        }
    }
    findings
}

/// Names in a folder (folders with a trailing `/`), sorted; none when it cannot be read.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if e.path().is_dir() {
                        name + "/"
                    } else {
                        name
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// Stray entries of `reference/`: anything but the manifest and `EX/SCENE.png` for the course's
/// image-graded scenes. Missing references are the manifest check's business.
pub fn check_reference_folder(dir: &Path, course: &Course) -> Vec<Finding> {
    let mut findings = Vec::new();
    for name in entries(dir) {
        if name == crate::reference::MANIFEST_FILE {
            continue;
        }
        let id = name.trim_end_matches('/');
        let Some(exercise) = course
            .exercises
            .iter()
            .find(|e| e.id == id && name.ends_with('/'))
        else {
            findings.push(Finding::new(
                "stray",
                format!("reference/{name}"),
                "is not a course exercise's reference folder: delete it",
            ));
            continue;
        };
        for file in entries(&dir.join(id)) {
            let graded = exercise
                .scenes
                .iter()
                .flat_map(|s| s.reference_names())
                .any(|name| file == format!("{name}.png"));
            if !graded {
                findings.push(Finding::new(
                    "stray",
                    format!("reference/{id}/{file}"),
                    format!(
                        "is no reference of an image-graded scene of {id}: delete it (bless writes \
                         only the scenes harness/course/{id}.toml lists)"
                    ),
                ));
            }
        }
    }
    findings
}
