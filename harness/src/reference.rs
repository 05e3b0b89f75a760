//! Reference outputs: PNGs made from the solutions by `bless`, and the manifest of their hashes.
//!
//! `check` only reads references and refuses one whose bytes no longer match the manifest;
//! only `bless` writes them, and it says what it wrote.

use anyhow::{bail, Context};
use headless::protocol::AdapterReport;
use image::RgbaImage;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// File name of the manifest inside `reference/`.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The manifest's shape version.
pub const MANIFEST_VERSION: u32 = 1;

/// `reference/manifest.json`: every reference file with its hash and how it was made.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_VERSION`].
    pub format_version: u32,
    /// One entry per reference file, keyed by its path inside `reference/` (`ex2/triangle.png`).
    pub references: BTreeMap<String, ReferenceEntry>,
    /// SHA-256 of each exercise's scene file at bless time, keyed by its path
    /// (`harness/course/ex2.toml`): references are only valid for the scenes they were made
    /// from ([`crate::integrity`]).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub scene_files: BTreeMap<String, String>,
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

/// SHA-256 of some bytes, lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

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
        Ok(References {
            dir: dir.to_path_buf(),
            manifest,
        })
    }

    /// The manifest as read.
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Refuses references made from other scenes than the harness's: the exercise's scene file
    /// (compiled in) must hash as it did when the references were blessed.
    pub fn verify_scene_file(&self, exercise: &str) -> anyhow::Result<()> {
        let Some((path, hash)) = crate::integrity::scene_file_hash(exercise) else {
            return Ok(());
        };
        match self.manifest.scene_files.get(&path) {
            Some(recorded) if *recorded == hash => Ok(()),
            Some(_) => bail!(
                "{path} changed after the references of {exercise} were blessed (its hash no longer matches reference/{MANIFEST_FILE}), so they may not show what its scenes now ask for. Restore it with `git checkout -- {path}` and rebuild, or (instructors) re-bless with `cargo run -p harness -- bless {exercise}`"
            ),
            None => bail!(
                "reference/{MANIFEST_FILE} does not record the hash of {path}, so the references of {exercise} cannot be checked against its scenes. Restore the manifest with `git checkout -- reference/`, or (instructors) re-bless with `cargo run -p harness -- bless {exercise}`"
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
        if let Some((path, hash)) = crate::integrity::scene_file_hash(exercise) {
            self.manifest.scene_files.insert(path, hash);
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
