//! What grading trusts besides the references: the course's scene files (their fingerprints,
//! recorded in `reference/manifest.json` at bless time) and the test fixtures (recorded in
//! `tests/fixtures/manifest.json`). A change to either after it was recorded is refused with
//! what to do, so an edit cannot quietly move the goalposts.

use crate::course::sha256_hex;
use std::collections::BTreeMap;
use std::path::Path;

/// The fixtures' manifest, inside `tests/fixtures/`.
pub const FIXTURE_MANIFEST: &str = "manifest.json";

/// Set to record the fixtures' manifest (instructors, after reviewing a change).
pub const BLESS_FIXTURES_ENV: &str = "KATA_BLESS_FIXTURES";

/// SHA-256 of the scene file an exercise is read from (`harness/course/EX.toml`), with its
/// path as the manifest keys it; `None` for an exercise with no file of its own.
pub fn scene_file_hash(exercise: &str) -> Option<(String, String)> {
    crate::course::exercise_file(exercise)
        .map(|body| (scene_file_path(exercise), sha256_hex(body.as_bytes())))
}

/// The reference fingerprint of an exercise of the course as loaded; `None` for an
/// exercise the course does not have.
pub fn fingerprint(exercise: &str) -> Option<String> {
    let course = crate::course::Course::load().ok()?;
    let spec = course.exercise(exercise).ok()?;
    Some(spec.reference_fingerprint())
}

/// `harness/course/EX.toml`.
pub fn scene_file_path(exercise: &str) -> String {
    format!("harness/course/{exercise}.toml")
}

/// Every regular file under `dir` (except `skip`, a path relative to it) with its SHA-256,
/// keyed by its path relative to `dir` with `/` separators. A symbolic link is listed with the
/// hash of its target path, so replacing a file by a link is a change too.
pub fn tree_hashes(dir: &Path, skip: &str) -> std::io::Result<BTreeMap<String, String>> {
    let mut hashes = BTreeMap::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(folder) = pending.pop() {
        for entry in std::fs::read_dir(&folder)? {
            let entry = entry?;
            let path = entry.path();
            let kind = entry.file_type()?;
            let relative = path
                .strip_prefix(dir)
                .expect("under dir")
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            if kind.is_dir() {
                pending.push(path);
            } else if relative != skip {
                let bytes = if kind.is_symlink() {
                    let target = std::fs::read_link(&path)?;
                    format!("symlink:{}", target.display()).into_bytes()
                } else {
                    std::fs::read(&path)?
                };
                hashes.insert(relative, sha256_hex(&bytes));
            }
        }
    }
    Ok(hashes)
}

/// The differences between recorded and current hashes, one line each ("changed: x"); empty
/// when they agree.
pub fn differences(
    recorded: &BTreeMap<String, String>,
    current: &BTreeMap<String, String>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (path, hash) in current {
        match recorded.get(path) {
            None => out.push(format!("added: {path}")),
            Some(old) if old != hash => out.push(format!("changed: {path}")),
            Some(_) => {}
        }
    }
    for path in recorded.keys() {
        if !current.contains_key(path) {
            out.push(format!("removed: {path}"));
        }
    }
    out
}

/// Checks the fixtures under `fixtures_dir` against their manifest; with
/// [`BLESS_FIXTURES_ENV`] set, records them instead. The error names every difference and how
/// to record a reviewed change.
pub fn verify_fixtures(fixtures_dir: &Path) -> anyhow::Result<()> {
    let manifest = fixtures_dir.join(FIXTURE_MANIFEST);
    let current = tree_hashes(fixtures_dir, FIXTURE_MANIFEST)?;
    if std::env::var_os(BLESS_FIXTURES_ENV).is_some() {
        let mut json = serde_json::to_string_pretty(&current)?;
        json.push('\n');
        std::fs::write(&manifest, json)?;
        return Ok(());
    }
    let recorded: BTreeMap<String, String> = match std::fs::read(&manifest) {
        Ok(bytes) => serde_json::from_slice(&bytes)
            .map_err(|e| anyhow::anyhow!("{} is not a valid manifest: {e}", manifest.display()))?,
        Err(_) => BTreeMap::new(),
    };
    let diff = differences(&recorded, &current);
    if diff.is_empty() {
        return Ok(());
    }
    anyhow::bail!(
        "the test fixtures do not match tests/fixtures/{FIXTURE_MANIFEST}:\n  {}\nRestore them \
         with `git checkout -- tests/fixtures/`, or (instructors, after reviewing the change) \
         record it with `{BLESS_FIXTURES_ENV}=1 cargo test -p harness --test course \
         fixtures_match_their_manifest`",
        diff.join("\n  ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_exercise_file_has_a_hash() {
        let course = crate::course::Course::load().unwrap();
        for ex in &course.exercises {
            let (path, hash) = scene_file_hash(&ex.id).unwrap();
            assert_eq!(path, format!("harness/course/{}.toml", ex.id));
            assert_eq!(hash.len(), 64);
        }
        assert!(scene_file_hash("ex99").is_none());
    }

    #[test]
    fn differences_name_added_changed_and_removed_files() {
        let a: BTreeMap<String, String> = [("x", "1"), ("y", "2")]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let b: BTreeMap<String, String> = [("x", "1"), ("y", "3"), ("z", "4")]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        assert_eq!(differences(&a, &b), ["changed: y", "added: z"]);
        assert_eq!(differences(&b, &a), ["changed: y", "removed: z"]);
        assert!(differences(&a, &a).is_empty());
    }

    #[test]
    fn a_changed_or_linked_file_is_a_difference() {
        let dir = std::env::temp_dir().join(format!("kata-integrity-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("ex2/case")).unwrap();
        std::fs::write(dir.join("ex2/case/fixture.toml"), "base = \"solution\"\n").unwrap();
        let before = tree_hashes(&dir, FIXTURE_MANIFEST).unwrap();
        assert_eq!(before.keys().collect::<Vec<_>>(), ["ex2/case/fixture.toml"]);
        std::fs::write(dir.join("ex2/case/fixture.toml"), "base = \"stub\"\n").unwrap();
        let edited = tree_hashes(&dir, FIXTURE_MANIFEST).unwrap();
        assert_eq!(
            differences(&before, &edited),
            ["changed: ex2/case/fixture.toml"]
        );
        std::fs::remove_file(dir.join("ex2/case/fixture.toml")).unwrap();
        std::os::unix::fs::symlink("/etc/hostname", dir.join("ex2/case/fixture.toml")).unwrap();
        let linked = tree_hashes(&dir, FIXTURE_MANIFEST).unwrap();
        assert_eq!(
            differences(&edited, &linked),
            ["changed: ex2/case/fixture.toml"]
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
