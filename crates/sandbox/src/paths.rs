//! Where the staged builds' files are: the shared target folder and the files beneath a set of
//! folders. Below both [`crate::cargo_build`] and [`crate::sandbox`], which each use them (the
//! sandbox to seed the framework's target and hash its sources), so neither imports the other
//! for them.

use crate::workspace::Workspace;
use std::path::PathBuf;

/// The target directory staged builds share with the workspace.
pub fn target_dir(workspace: &Workspace) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace.root.join("target"))
}

/// Every file under `dirs`, recursively (folders left out), in no particular order: what the
/// framework's content keys hash (`cargo_build.rs` and `sandbox.rs`).
pub fn files_under(mut pending: Vec<PathBuf>) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    while let Some(dir) = pending.pop() {
        for entry in std::fs::read_dir(&dir)?.flatten() {
            let path = entry.path();
            if path.is_dir() {
                pending.push(path);
            } else {
                files.push(path);
            }
        }
    }
    Ok(files)
}
