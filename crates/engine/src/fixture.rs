//! Fixture submissions: a solution or stub with a fixture's files and exact edits applied, as a
//! student would have written it. One writer for the course tests and `tradeoff`, so the two
//! can never grade different submissions under one fixture's name.
//!
//! A fixture is a folder `tests/fixtures/EX/NAME/` with a `fixture.toml` (`base`, optional
//! `embed_references`, `[[edit]]` tables, `[expect]`; tests/course/support.rs documents the
//! whole file). Any other file in the folder replaces the base's copy.

use anyhow::Context;
use serde::Deserialize;
use std::path::Path;

/// One exact text replacement in a submission file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edit {
    /// The file, relative to the submission folder (`shader.wgsl`, `src/main.rs`).
    pub file: String,
    /// Text that must be present (else the fixture no longer tests anything: an error).
    pub find: String,
    /// What replaces its first occurrence.
    pub replace: String,
}

/// What a fixture's submission is made of.
#[derive(Debug, Clone, Copy)]
pub struct Recipe<'a> {
    /// `solution` (solutions/EX) or `stub` (exercises/EX).
    pub base: &'a str,
    /// Write each committed reference of the exercise into `src/SCENE.rgba` (raw RGBA8), for
    /// fixtures that cheat by copying them.
    pub embed_references: bool,
    /// The edits, applied in order after the fixture's files are copied.
    pub edits: &'a [Edit],
}

/// Writes the submission of the fixture in `fixture_dir` into `dir` (emptied first), from the
/// workspace at `root`. A solution base is copied without its `kata:solution` marker lines: a
/// student who wrote the solution would not have them, and the fixtures' edits and snapshot
/// line numbers are written against that text.
pub fn write(
    root: &Path,
    exercise: &str,
    fixture_dir: &Path,
    recipe: Recipe,
    dir: &Path,
) -> anyhow::Result<()> {
    let base = match recipe.base {
        "solution" => root.join("solutions").join(exercise),
        "stub" => root.join("exercises").join(exercise),
        other => anyhow::bail!(
            "{}: base = {other:?}; a fixture starts from \"solution\" or \"stub\"",
            fixture_dir.join("fixture.toml").display()
        ),
    };
    let _ = std::fs::remove_dir_all(dir);
    copy_tree(&base.join("src"), &dir.join("src"))?;
    for entry in std::fs::read_dir(&base)?.flatten() {
        if entry.path().extension().is_some_and(|e| e == "wgsl") {
            std::fs::copy(entry.path(), dir.join(entry.file_name()))?;
        }
    }
    if recipe.base == "solution" {
        for path in crate::cargo_build::files_under(vec![dir.to_path_buf()])? {
            if path.extension().is_some_and(|e| e == "rs" || e == "wgsl") {
                let text = std::fs::read_to_string(&path)?;
                std::fs::write(&path, crate::markers::strip(&text))?;
            }
        }
    }
    copy_tree(fixture_dir, dir)?;
    let _ = std::fs::remove_file(dir.join("fixture.toml"));
    if recipe.embed_references {
        for entry in std::fs::read_dir(root.join("reference").join(exercise))?.flatten() {
            let path = entry.path();
            let image = image::open(&path)
                .with_context(|| path.display().to_string())?
                .to_rgba8();
            let stem = path.file_stem().unwrap_or_default().to_string_lossy();
            std::fs::write(dir.join("src").join(format!("{stem}.rgba")), image.as_raw())?;
        }
    }
    for edit in recipe.edits {
        let path = dir.join(&edit.file);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        anyhow::ensure!(
            text.contains(&edit.find),
            "fixture {}: {} does not contain {:?}; update the fixture",
            fixture_dir.display(),
            edit.file,
            edit.find
        );
        std::fs::write(&path, text.replacen(&edit.find, &edit.replace, 1))?;
    }
    Ok(())
}

fn copy_tree(from: &Path, to: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(to)?;
    for entry in std::fs::read_dir(from)
        .with_context(|| format!("reading {}", from.display()))?
        .flatten()
    {
        let path = entry.path();
        if path.is_dir() {
            copy_tree(&path, &to.join(entry.file_name()))?;
        } else {
            std::fs::copy(&path, to.join(entry.file_name()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("kata-fixture-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    /// A workspace with one marked solution and a fixture editing it.
    fn course(root: &Path) -> std::path::PathBuf {
        let solution = root.join("solutions/ex9");
        std::fs::create_dir_all(solution.join("src")).unwrap();
        std::fs::write(
            solution.join("src/main.rs"),
            "fn main() {\n    // kata:solution begin\n    let x = 1;\n    // kata:solution end\n}\n",
        )
        .unwrap();
        std::fs::write(solution.join("shader.wgsl"), "// shader\n").unwrap();
        let fixture = root.join("tests/fixtures/ex9/two");
        std::fs::create_dir_all(&fixture).unwrap();
        std::fs::write(fixture.join("fixture.toml"), "").unwrap();
        fixture
    }

    #[test]
    fn a_solution_base_loses_its_markers_before_the_edits() {
        let root = scratch("markers");
        let fixture = course(&root);
        // The edit spans the lines around a marker: it only matches once the marker is gone.
        let edits = [Edit {
            file: "src/main.rs".into(),
            find: "fn main() {\n    let x = 1;\n}".into(),
            replace: "fn main() {\n    let x = 2;\n}".into(),
        }];
        let recipe = Recipe {
            base: "solution",
            embed_references: false,
            edits: &edits,
        };
        let out = root.join("out");
        write(&root, "ex9", &fixture, recipe, &out).unwrap();
        let text = std::fs::read_to_string(out.join("src/main.rs")).unwrap();
        assert_eq!(text, "fn main() {\n    let x = 2;\n}\n");
        assert!(out.join("shader.wgsl").exists());
        assert!(!out.join("fixture.toml").exists());
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn an_edit_whose_text_is_gone_is_an_error_naming_the_fixture() {
        let root = scratch("gone");
        let fixture = course(&root);
        let edits = [Edit {
            file: "src/main.rs".into(),
            find: "let y".into(),
            replace: "let z".into(),
        }];
        let recipe = Recipe {
            base: "solution",
            embed_references: false,
            edits: &edits,
        };
        let e = write(&root, "ex9", &fixture, recipe, &root.join("out")).unwrap_err();
        assert!(e.to_string().contains("does not contain \"let y\""), "{e}");
        let _ = std::fs::remove_dir_all(&root);
    }
}
