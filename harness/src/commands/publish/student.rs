//! `publish student OUT`: the student edition as a folder, ready to push as the template
//! repository of a GitHub Classroom assignment.

use super::rules::Edition;
use anyhow::{bail, Context};
use std::path::Path;

/// Writes the student edition of the workspace at `root` into `out` (which must not exist or
/// be empty) and returns the number of files written.
pub fn write(root: &Path, out: &Path) -> anyhow::Result<usize> {
    let files = super::files(root, Edition::Student)?;
    if out.exists()
        && std::fs::read_dir(out)
            .with_context(|| format!("{} is not a folder", out.display()))?
            .next()
            .is_some()
    {
        bail!(
            "{} is not empty: publish writes a fresh edition into a new or empty folder",
            out.display()
        );
    }
    let root_canonical = root.canonicalize()?;
    std::fs::create_dir_all(out)?;
    if out.canonicalize()?.starts_with(&root_canonical)
        && !out
            .canonicalize()?
            .starts_with(root_canonical.join("target"))
    {
        bail!(
            "{} is inside the workspace: write the edition elsewhere (or under target/)",
            out.display()
        );
    }
    write_files(&files, out)?;
    Ok(files.len())
}

/// Writes `files` under `out`, keeping modes and modification times.
pub fn write_files(files: &[super::EditionFile], out: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    for file in files {
        let path = out.join(&file.path);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(&path, &file.bytes)
            .with_context(|| format!("writing {}", path.display()))?;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(file.mode))?;
        if let Some(modified) = file.modified {
            std::fs::File::options()
                .write(true)
                .open(&path)?
                .set_modified(modified)?;
        }
    }
    Ok(())
}
