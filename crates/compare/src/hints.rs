//! Hints that name an exercise's code come from its course file: the comparators every image
//! scene shares (`picture`, `geometry`, `tone`, `turn`, `clues`) give hints that name no
//! exercise's code ("the vertex data", "the vertex shader"), and an exercise's
//! `[exercise.diagnosis_hints]` table replaces them, per diagnosis, with its own words
//! ("VERTICES", "vs_main"). So a new exercise of an existing kind is never told to look at
//! another exercise's code, and says its own names only where its course file does.

use crate::report::{CheckResult, Verdict};
use std::collections::BTreeMap;

/// The diagnoses an exercise's course file may give its own hint for (the course model holds the
/// list, so that it can refuse others when it loads; it is this module's to keep true).
pub use kata_course::vocabulary::HINTABLE;

/// Replaces the hints of every failed check whose diagnosis the exercise has its own hint for.
pub fn apply(checks: &mut [CheckResult], hints: &BTreeMap<String, String>) {
    for check in checks.iter_mut().filter(|c| c.verdict == Verdict::Fail) {
        if let Some(hint) = check.diagnosis.as_ref().and_then(|d| hints.get(d.as_str())) {
            check.hints = vec![hint.clone()];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use kata_report::check_id::CheckId;

    fn failed(diagnosis: &str) -> CheckResult {
        CheckResult::new(CheckId::from("scene:a"), "a scene", 1.0)
            .fail("differs")
            .diagnose(diagnosis.parse().expect("a registered code"))
            .hint("a generic hint")
    }

    #[test]
    fn an_exercise_hint_replaces_the_generic_one_for_its_diagnosis_only() {
        let hints: BTreeMap<String, String> =
            [("mirrored".to_string(), "check CORNERS".to_string())].into();
        let mut checks = vec![failed("mirrored"), failed("offset")];
        apply(&mut checks, &hints);
        assert_eq!(checks[0].hints, ["check CORNERS"]);
        assert_eq!(checks[1].hints, ["a generic hint"]);
    }

    #[test]
    fn every_hintable_code_is_a_registered_scene_diagnosis() {
        for code in HINTABLE {
            let d: crate::report::Diagnosis = code.parse().expect("registered");
            assert!(d.may_come_from("scene"), "{code}");
        }
    }

    #[test]
    fn the_shared_comparators_name_no_exercise_code() {
        // Words of the course's exercises' code: where a shared comparator said them, the
        // exercises that have them now say them in their course files. clues.rs reads the
        // student's source for a `VERTICES` array (literal text only) and names it when found.
        let code = [
            "VERTICES",
            "vs_main",
            "fs_main",
            "in.color",
            "in.position",
            "draw(0..3",
        ];
        for file in [
            "picture.rs",
            "geometry.rs",
            "tone.rs",
            "turn.rs",
            "clues.rs",
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("src")
                .join(file);
            let source = std::fs::read_to_string(&path).unwrap();
            let source = source.split("#[cfg(test)]").next().unwrap();
            for text in string_literals(source) {
                for word in code {
                    let found_in_source = file == "clues.rs" && word == "VERTICES";
                    assert!(
                        found_in_source || !text.contains(word),
                        "{file}: a text names {word}: {text}"
                    );
                }
            }
        }
    }

    /// The string literals of Rust source (comments and char literals skipped), with `\`
    /// line continuations joined: enough to read the words of every message and hint.
    fn string_literals(source: &str) -> Vec<String> {
        let chars: Vec<char> = source.chars().collect();
        let mut out = Vec::new();
        let mut i = 0;
        while i < chars.len() {
            match chars[i] {
                '/' if chars.get(i + 1) == Some(&'/') => {
                    while i < chars.len() && chars[i] != '\n' {
                        i += 1;
                    }
                }
                '\'' => {
                    // A char literal ('"', '\\'), or a lifetime: step over it either way.
                    let close = if chars.get(i + 1) == Some(&'\\') {
                        3
                    } else {
                        2
                    };
                    i += if chars.get(i + close) == Some(&'\'') {
                        close + 1
                    } else {
                        1
                    };
                    continue;
                }
                '"' => {
                    let mut text = String::new();
                    i += 1;
                    while i < chars.len() && chars[i] != '"' {
                        if chars[i] == '\\' {
                            i += 1;
                            if chars.get(i) == Some(&'\n') {
                                while chars.get(i + 1).is_some_and(|c| c.is_whitespace()) {
                                    i += 1;
                                }
                            } else if let Some(&c) = chars.get(i) {
                                text.push(c);
                            }
                        } else {
                            text.push(chars[i]);
                        }
                        i += 1;
                    }
                    out.push(text);
                }
                _ => {}
            }
            i += 1;
        }
        out
    }
}
