//! `reference/manifest.json` against the files and the course: every image-graded scene has a
//! reference whose bytes hash to the manifest's SHA-256 and whose size is the scene's, and the
//! manifest lists nothing else.

use super::Finding;
use crate::course::Course;
use crate::reference::{relative_path, sha256_hex, References, MANIFEST_FILE};
use std::path::Path;

/// Findings for the references of every exercise of the course.
pub fn check(dir: &Path, course: &Course) -> Vec<Finding> {
    let references = match References::open(dir) {
        Ok(r) => r,
        Err(e) => {
            return vec![Finding::new(
                "manifest",
                format!("reference/{MANIFEST_FILE}"),
                format!("{e:#}"),
            )]
        }
    };
    let manifest = references.manifest();
    let mut findings = Vec::new();
    let mut expected = Vec::new();
    for exercise in &course.exercises {
        let named = exercise
            .scenes
            .iter()
            .flat_map(|s| s.reference_names().into_iter().map(move |n| (s, n)));
        for (scene, name) in named {
            let relative = relative_path(&exercise.id, &name);
            expected.push(relative.clone());
            let bless = format!("`cargo run -p harness -- bless {}`", exercise.id);
            let Some(entry) = manifest.references.get(&relative) else {
                findings.push(Finding::new(
                    "manifest",
                    format!("reference/{relative}"),
                    format!("is not in reference/{MANIFEST_FILE}: make it with {bless}"),
                ));
                continue;
            };
            let bytes = match std::fs::read(dir.join(&relative)) {
                Ok(b) => b,
                Err(_) => {
                    findings.push(Finding::new(
                        "manifest",
                        format!("reference/{relative}"),
                        format!(
                            "is missing: restore it with `git checkout -- reference/` or {bless}"
                        ),
                    ));
                    continue;
                }
            };
            if sha256_hex(&bytes) != entry.sha256 {
                findings.push(Finding::new(
                    "manifest",
                    format!("reference/{relative}"),
                    format!(
                        "does not hash to the manifest's sha256 {}: it changed after it was \
                         blessed; restore it or re-bless with {bless}",
                        entry.sha256
                    ),
                ));
            }
            if (entry.width, entry.height) != (scene.width, scene.height)
                || (entry.exercise.as_str(), entry.scene.as_str())
                    != (exercise.id.as_str(), name.as_str())
            {
                findings.push(Finding::new(
                    "manifest",
                    format!("reference/{relative}"),
                    format!(
                        "the manifest records {}/{} at {}x{}, the course {}/{} at {}x{}: re-bless \
                         with {bless}",
                        entry.exercise,
                        entry.scene,
                        entry.width,
                        entry.height,
                        exercise.id,
                        scene.name,
                        scene.width,
                        scene.height
                    ),
                ));
            }
        }
    }
    for relative in manifest.references.keys() {
        if !expected.contains(relative) {
            findings.push(Finding::new(
                "manifest",
                format!("reference/{MANIFEST_FILE}"),
                format!(
                    "lists {relative}, which is no image-graded scene of the course: remove the \
                     entry (and the file)"
                ),
            ));
        }
    }
    findings
}
