//! Reference outputs: PNGs made from the solutions by `bless`, and the manifest of their hashes.
//!
//! `check` only reads references and refuses one whose bytes no longer match the manifest;
//! only `bless` writes them, and it says what it wrote.

use anyhow::{bail, Context};
use headless::protocol::AdapterReport;
use image::RgbaImage;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// File name of the manifest inside `reference/`.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The manifest's shape version: 2 records each exercise's reference fingerprint
/// (`fingerprints`); version 1 recorded the hash of the whole course file (`scene_files`), and
/// is migrated when read ([`Manifest::migrate`]).
pub const MANIFEST_VERSION: u32 = 2;

/// `reference/manifest.json`: every reference file with its hash and how it was made.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_VERSION`].
    pub format_version: u32,
    /// One entry per reference file, keyed by its path inside `reference/` (`ex2/triangle.png`).
    pub references: BTreeMap<String, ReferenceEntry>,
    /// Each exercise's reference fingerprint at bless time
    /// ([`crate::course::ExerciseSpec::reference_fingerprint`]: what decides its references,
    /// not its hints or points), keyed by exercise id: references are only valid for the scenes
    /// they were made from.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub fingerprints: BTreeMap<String, String>,
    /// Version 1's record: SHA-256 of each exercise's whole course file, keyed by its path
    /// (`harness/course/ex2.toml`). Read only to migrate; never written.
    #[serde(default, skip_serializing)]
    pub scene_files: BTreeMap<String, String>,
}

impl Manifest {
    /// Moves version 1's `scene_files` to `fingerprints`: an exercise whose recorded file hash
    /// is the compiled-in file's gets that file's fingerprint (its references were blessed from
    /// exactly these scenes); any other is left unrecorded, and `check` then refuses its
    /// references with how to restore or re-bless, as version 1 did.
    pub fn migrate(&mut self) {
        for (path, recorded) in std::mem::take(&mut self.scene_files) {
            let Some(exercise) = path
                .strip_prefix("harness/course/")
                .and_then(|f| f.strip_suffix(".toml"))
            else {
                continue;
            };
            let Some((_, hash)) = crate::integrity::scene_file_hash(exercise) else {
                continue;
            };
            if hash != recorded || self.fingerprints.contains_key(exercise) {
                continue;
            }
            if let Some(fingerprint) = crate::integrity::fingerprint(exercise) {
                self.fingerprints.insert(exercise.to_string(), fingerprint);
            }
        }
    }
}

/// One reference file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceEntry {
    /// Exercise id.
    pub exercise: String,
    /// Scene name.
    pub scene: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// SHA-256 of the file's bytes, lowercase hex.
    pub sha256: String,
    /// The adapter the solution was rendered on.
    pub adapter: AdapterReport,
    /// The wgpu version of the framework that rendered it.
    pub wgpu: String,
}

/// The committed references of a workspace.
pub struct References {
    dir: PathBuf,
    manifest: Manifest,
}

/// The path of a scene's reference inside `reference/`.
pub fn relative_path(exercise: &str, scene: &str) -> String {
    format!("{exercise}/{scene}.png")
}

/// SHA-256 of some bytes, lowercase hex (the course model's, which fingerprints with it).
pub use crate::course::sha256_hex;

impl References {
    /// Reads `dir/manifest.json`; a missing manifest is an empty one (nothing blessed yet).
    pub fn open(dir: &Path) -> anyhow::Result<References> {
        let path = dir.join(MANIFEST_FILE);
        let manifest = match std::fs::read(&path) {
            Err(_) => Manifest {
                format_version: MANIFEST_VERSION,
                ..Manifest::default()
            },
            Ok(bytes) => serde_json::from_slice(&bytes)
                .with_context(|| format!("{} is not a valid manifest", path.display()))?,
        };
        let mut manifest = manifest;
        manifest.migrate();
        Ok(References {
            dir: dir.to_path_buf(),
            manifest,
        })
    }

    /// The manifest as read.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Refuses references made from other scenes than the harness's: the exercise's reference
    /// fingerprint (from the compiled-in course) must be the one recorded when they were
    /// blessed.
    pub fn verify_scene_file(&self, exercise: &str) -> anyhow::Result<()> {
        let Some(fingerprint) = crate::integrity::fingerprint(exercise) else {
            return Ok(());
        };
        let path = crate::integrity::scene_file_path(exercise);
        match self.manifest.fingerprints.get(exercise) {
            Some(recorded) if *recorded == fingerprint => Ok(()),
            Some(_) => bail!(
                "the scenes of {exercise} in {path} changed after its references were blessed (their sizes, times, variants, chains or simulations no longer match the fingerprint in reference/{MANIFEST_FILE}), so the references may not show what the scenes now ask for. Restore it with `git checkout -- {path}` and rebuild, or (instructors) re-bless with `cargo run -p harness -- bless {exercise}`"
            ),
            None => bail!(
                "reference/{MANIFEST_FILE} does not record the fingerprint of {exercise}'s scenes ({path}), so its references cannot be checked against them. Restore the manifest with `git checkout -- reference/`, or (instructors) re-bless with `cargo run -p harness -- bless {exercise}`"
            ),
        }
    }

    /// The reference image of a scene, verified against the manifest's hash (and the scene
    /// file against its recorded hash).
    pub fn load(&self, exercise: &str, scene: &str) -> anyhow::Result<RgbaImage> {
        self.verify_scene_file(exercise)?;
        let relative = relative_path(exercise, scene);
        let path = self.dir.join(&relative);
        let Some(entry) = self.manifest.references.get(&relative) else {
            bail!(
                "there is no reference for {exercise}/{scene} in reference/{MANIFEST_FILE}; an \
                 instructor makes it with `cargo run -p harness -- bless {exercise}`"
            );
        };
        let bytes = std::fs::read(&path).with_context(|| {
            format!(
                "reference/{relative} is missing; restore it with `git checkout -- reference/` or \
                 re-bless with `cargo run -p harness -- bless {exercise}`"
            )
        })?;
        if sha256_hex(&bytes) != entry.sha256 {
            bail!(
                "reference/{relative} does not match its hash in reference/{MANIFEST_FILE}: it was \
                 changed after it was blessed. Restore it with `git checkout -- reference/`, or \
                 (instructors) re-bless with `cargo run -p harness -- bless {exercise}`"
            );
        }
        let image = image::load_from_memory(&bytes)
            .with_context(|| format!("reference/{relative} is not a readable PNG"))?
            .to_rgba8();
        Ok(image)
    }

    /// Writes a scene's reference and records it in the manifest (call [`References::save`]
    /// after the last one). Returns what changed, for bless to report.
    pub fn bless(
        &mut self,
        exercise: &str,
        scene: &str,
        image: &RgbaImage,
        adapter: &AdapterReport,
    ) -> anyhow::Result<BlessChange> {
        let relative = relative_path(exercise, scene);
        let path = self.dir.join(&relative);
        let png = crate::images::png_bytes(image)?;
        let sha256 = sha256_hex(&png);
        let previous = std::fs::read(&path).ok();
        let change = match &previous {
            None => BlessChange::New,
            Some(old) if sha256_hex(old) == sha256 => BlessChange::Unchanged,
            Some(old) => match image::load_from_memory(old) {
                Ok(old) => BlessChange::Changed {
                    ssim: crate::metric::ssim::ssim_rgb(&old.to_rgba8(), image)
                        .map(|s| s.score())
                        .ok(),
                },
                Err(_) => BlessChange::Changed { ssim: None },
            },
        };
        if change != BlessChange::Unchanged {
            std::fs::create_dir_all(path.parent().expect("has a parent"))?;
            std::fs::write(&path, &png).with_context(|| format!("writing {}", path.display()))?;
        }
        if let Some(fingerprint) = crate::integrity::fingerprint(exercise) {
            self.manifest
                .fingerprints
                .insert(exercise.to_string(), fingerprint);
        }
        self.manifest.references.insert(
            relative,
            ReferenceEntry {
                exercise: exercise.to_string(),
                scene: scene.to_string(),
                width: image.width(),
                height: image.height(),
                sha256,
                adapter: adapter.clone(),
                wgpu: crate::WGPU_VERSION.to_string(),
            },
        );
        Ok(change)
    }

    /// Writes the manifest.
    pub fn save(&mut self) -> anyhow::Result<()> {
        self.manifest.format_version = MANIFEST_VERSION;
        let path = self.dir.join(MANIFEST_FILE);
        let mut json = serde_json::to_string_pretty(&self.manifest)?;
        json.push('\n');
        std::fs::write(&path, json).with_context(|| format!("writing {}", path.display()))
    }
}

/// What bless did to one reference.
#[derive(Debug, Clone, PartialEq)]
pub enum BlessChange {
    /// There was no reference before.
    New,
    /// The new render is byte-identical to the old reference.
    Unchanged,
    /// The render differs; `ssim` compares old and new.
    Changed {
        /// Canonical SSIM between old and new, when the old one was readable.
        ssim: Option<f64>,
    },
}

#[cfg(test)]
mod scene_file_tests {
    //! The manifest against the course file: tampered references, the version-1 migration
    //! and stale fingerprints (the fingerprints themselves are `integrity.rs`'s).
    use super::References;

    fn references_with(scene_files: &str) -> References {
        let dir = std::env::temp_dir().join(format!(
            "kata-scene-files-{}-{}",
            std::process::id(),
            scene_files.len()
        ));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("manifest.json"),
            format!(r#"{{"format_version": 1, "references": {{}}, "scene_files": {scene_files}}}"#),
        )
        .unwrap();
        References::open(&dir).unwrap()
    }

    #[test]
    fn a_modified_reference_is_refused_with_how_to_restore_and_bless() {
        let dir = std::env::temp_dir().join(format!("kata-tampered-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let adapter = headless::protocol::AdapterReport {
            name: "llvmpipe".into(),
            driver: "llvmpipe".into(),
            driver_info: "Mesa".into(),
            backend: "Vulkan".into(),
            device_type: "Cpu".into(),
        };
        let image = image::RgbaImage::from_pixel(64, 64, image::Rgba([10, 20, 30, 255]));
        let mut refs = References::open(&dir).unwrap();
        refs.bless("ex2", "triangle", &image, &adapter).unwrap();
        refs.save().unwrap();
        let blessed = References::open(&dir).unwrap();
        assert_eq!(blessed.load("ex2", "triangle").unwrap(), image);
        // The same picture with one pixel changed, written over the reference.
        let mut other = image.clone();
        other.put_pixel(0, 0, image::Rgba([255, 0, 0, 255]));
        other.save(dir.join("ex2/triangle.png")).unwrap();
        let e = blessed.load("ex2", "triangle").unwrap_err().to_string();
        assert!(e.contains("does not match its hash"), "{e}");
        assert!(e.contains("git checkout -- reference/"), "{e}");
        assert!(e.contains("bless ex2"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_version_1_manifest_migrates_only_the_scene_files_it_can_vouch_for() {
        let (path, hash) = crate::integrity::scene_file_hash("ex2").unwrap();
        let same = references_with(&format!(r#"{{"{path}": "{hash}"}}"#));
        same.verify_scene_file("ex2").unwrap();
        assert_eq!(
            same.manifest().fingerprints.get("ex2"),
            crate::integrity::fingerprint("ex2").as_ref()
        );
        let changed = references_with(&format!(r#"{{"{path}": "{}"}}"#, "0".repeat(64)));
        let e = changed.verify_scene_file("ex2").unwrap_err().to_string();
        assert!(e.contains("does not record the fingerprint"), "{e}");
        assert!(e.contains("bless ex2"), "{e}");
        let e = changed.load("ex2", "triangle").unwrap_err().to_string();
        assert!(e.contains("fingerprint"), "{e}");
    }

    #[test]
    fn scenes_that_changed_since_bless_are_refused_but_hints_and_points_are_not_scenes() {
        let course = crate::course::Course::load().unwrap();
        let ex2 = course.exercise("ex2").unwrap();
        let mut edited = ex2.clone();
        edited.hints.push("a new hint".into());
        edited.scenes[0].points += 1.0;
        edited.scenes[0].min_ssim = Some(0.9);
        edited.title.push('!');
        assert_eq!(edited.reference_fingerprint(), ex2.reference_fingerprint());
        let mut moved = ex2.clone();
        moved.scenes[0].width += 64;
        assert_ne!(moved.reference_fingerprint(), ex2.reference_fingerprint());

        let dir = std::env::temp_dir().join(format!("kata-fingerprint-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("manifest.json"),
            format!(
                r#"{{"format_version": 2, "references": {{}}, "fingerprints": {{"ex2": "{}"}}}}"#,
                moved.reference_fingerprint()
            ),
        )
        .unwrap();
        let stale = References::open(&dir).unwrap();
        let e = stale.verify_scene_file("ex2").unwrap_err().to_string();
        assert!(
            e.contains("changed after its references were blessed"),
            "{e}"
        );
        assert!(e.contains("bless ex2"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
