//! Check ids: the stable names of a report's checks (`scene:triangle`, `stage:bloom:blur_h`),
//! with one printer ([`Display`]) and one parser ([`FromStr`]) so that no other code builds or
//! splits them as strings.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// What a check is about. The text form is `KIND` or `KIND:SUBJECT[:PART]`; JSON, JUnit and the
/// CSV summary carry the text form.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CheckId {
    /// `files`: the exercise's files are there.
    Files,
    /// `wgsl:FILE`: the file is valid WGSL.
    Wgsl(String),
    /// `entry-points:FILE`: the course's entry points are there.
    EntryPoints(String),
    /// `interface:FILE`: the shader agrees with the Rust's layouts.
    Interface(String),
    /// `bounds:FILE`: the compute shader guards its index with `arrayLength`.
    Bounds(String),
    /// `build`: the Rust builds.
    Build,
    /// `scene:SCENE`: the scene's image.
    Scene(String),
    /// `particles:SCENE`: the scene's particle buffer against the CPU reference.
    Particles(String),
    /// `output:SCENE:NAME`: a named byte output graded as a fact.
    Output {
        /// The scene that collects it.
        scene: String,
        /// The output's name, e.g. `checkerboard`.
        name: String,
    },
    /// `stage:SCENE:PASS`: one pass of a post-processing chain, graded on its own.
    Stage {
        /// The scene whose chain it is.
        scene: String,
        /// The pass, e.g. `blur_h`.
        pass: String,
    },
}

/// Every kind, as its text form starts, for the error of an unknown one.
const KINDS: [&str; 10] = [
    "files",
    "wgsl",
    "entry-points",
    "interface",
    "bounds",
    "build",
    "scene",
    "particles",
    "output",
    "stage",
];

impl CheckId {
    /// The kind, as the text form starts (`scene`, `stage`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            CheckId::Files => "files",
            CheckId::Wgsl(_) => "wgsl",
            CheckId::EntryPoints(_) => "entry-points",
            CheckId::Interface(_) => "interface",
            CheckId::Bounds(_) => "bounds",
            CheckId::Build => "build",
            CheckId::Scene(_) => "scene",
            CheckId::Particles(_) => "particles",
            CheckId::Output { .. } => "output",
            CheckId::Stage { .. } => "stage",
        }
    }

    /// The scene the check belongs to, for the checks of a scene.
    pub fn scene(&self) -> Option<&str> {
        match self {
            CheckId::Scene(s) | CheckId::Particles(s) => Some(s),
            CheckId::Output { scene, .. } | CheckId::Stage { scene, .. } => Some(scene),
            _ => None,
        }
    }

    /// The shader file the check is about, for the checks of a shader.
    pub fn shader(&self) -> Option<&str> {
        match self {
            CheckId::Wgsl(f)
            | CheckId::EntryPoints(f)
            | CheckId::Interface(f)
            | CheckId::Bounds(f) => Some(f),
            _ => None,
        }
    }

    /// The pass of a `stage:` check.
    pub fn pass(&self) -> Option<&str> {
        match self {
            CheckId::Stage { pass, .. } => Some(pass),
            _ => None,
        }
    }
}

impl fmt::Display for CheckId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = self.kind();
        match self {
            CheckId::Files | CheckId::Build => f.write_str(kind),
            CheckId::Wgsl(s)
            | CheckId::EntryPoints(s)
            | CheckId::Interface(s)
            | CheckId::Bounds(s)
            | CheckId::Scene(s)
            | CheckId::Particles(s) => write!(f, "{kind}:{s}"),
            CheckId::Output { scene, name: part } | CheckId::Stage { scene, pass: part } => {
                write!(f, "{kind}:{scene}:{part}")
            }
        }
    }
}

/// Why a text is not a check id.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseCheckIdError(String);

impl fmt::Display for ParseCheckIdError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ParseCheckIdError {}

impl FromStr for CheckId {
    type Err = ParseCheckIdError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = |why: &str| ParseCheckIdError(format!("`{text}` is not a check id: {why}"));
        let (kind, rest) = match text.split_once(':') {
            Some((kind, rest)) => (kind, Some(rest)),
            None => (text, None),
        };
        let subject = || {
            rest.filter(|r| !r.is_empty())
                .map(str::to_string)
                .ok_or_else(|| bad(&format!("`{kind}` needs a subject after `:`")))
        };
        // Scene names and files never hold `:` (the course refuses them), so the last `:` of a
        // three-part id separates the scene from the part.
        let two = || -> Result<(String, String), ParseCheckIdError> {
            let rest = subject()?;
            match rest.split_once(':') {
                Some((a, b)) if !a.is_empty() && !b.is_empty() && !b.contains(':') => {
                    Ok((a.to_string(), b.to_string()))
                }
                _ => Err(bad(&format!("`{kind}` is written `{kind}:SCENE:NAME`"))),
            }
        };
        let one = || -> Result<String, ParseCheckIdError> {
            let s = subject()?;
            if s.contains(':') {
                return Err(bad(&format!("`{kind}` has one subject")));
            }
            Ok(s)
        };
        match kind {
            "files" | "build" if rest.is_some() => Err(bad(&format!("`{kind}` has no subject"))),
            "files" => Ok(CheckId::Files),
            "build" => Ok(CheckId::Build),
            "wgsl" => one().map(CheckId::Wgsl),
            "entry-points" => one().map(CheckId::EntryPoints),
            "interface" => one().map(CheckId::Interface),
            "bounds" => one().map(CheckId::Bounds),
            "scene" => one().map(CheckId::Scene),
            "particles" => one().map(CheckId::Particles),
            "output" => two().map(|(scene, name)| CheckId::Output { scene, name }),
            "stage" => two().map(|(scene, pass)| CheckId::Stage { scene, pass }),
            _ => Err(bad(&format!("the kinds are {}", KINDS.join(", ")))),
        }
    }
}

impl Serialize for CheckId {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for CheckId {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// For tests and call sites that name a fixed check: panics on a malformed id, which is a bug
/// in the literal, never in a submission.
impl From<&str> for CheckId {
    fn from(text: &str) -> Self {
        text.parse().unwrap_or_else(|e| panic!("{e}"))
    }
}

impl PartialEq<&str> for CheckId {
    fn eq(&self, other: &&str) -> bool {
        other.parse::<CheckId>().is_ok_and(|o| &o == self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_prints_and_parses_back() {
        let ids = [
            CheckId::Files,
            CheckId::Wgsl("shader.wgsl".into()),
            CheckId::EntryPoints("bloom.wgsl".into()),
            CheckId::Interface("render.wgsl".into()),
            CheckId::Bounds("compute.wgsl".into()),
            CheckId::Build,
            CheckId::Scene("hidden-1".into()),
            CheckId::Particles("bounce".into()),
            CheckId::Output {
                scene: "quad".into(),
                name: "checkerboard".into(),
            },
            CheckId::Stage {
                scene: "bloom".into(),
                pass: "blur_h".into(),
            },
        ];
        assert_eq!(ids.len(), KINDS.len());
        for id in ids {
            let text = id.to_string();
            assert_eq!(text.parse::<CheckId>().unwrap(), id, "{text}");
            assert!(text.starts_with(id.kind()));
            let json = serde_json::to_string(&id).unwrap();
            assert_eq!(json, format!("\"{text}\""));
            assert_eq!(serde_json::from_str::<CheckId>(&json).unwrap(), id);
        }
        assert_eq!(
            "stage:bloom:blur_h".parse::<CheckId>().unwrap().pass(),
            Some("blur_h")
        );
        assert_eq!(
            CheckId::from("output:quad:checkerboard").scene(),
            Some("quad")
        );
    }

    #[test]
    fn malformed_ids_are_refused_with_what_is_wrong() {
        for (text, says) in [
            ("scene", "needs a subject"),
            ("scene:", "needs a subject"),
            ("files:x", "has no subject"),
            ("stage:bloom", "stage:SCENE:NAME"),
            ("stage:a:b:c", "stage:SCENE:NAME"),
            ("scene:a:b", "one subject"),
            ("picture:x", "the kinds are files, wgsl"),
        ] {
            let e = text.parse::<CheckId>().unwrap_err().to_string();
            assert!(e.contains(says), "{text}: {e}");
        }
    }

    /// The registry (crates/diagnosis) names checks by these kinds: a typo there would let no
    /// check carry the code.
    #[test]
    fn the_diagnosis_registry_names_real_check_kinds() {
        for code in kata_diagnosis::Diagnosis::ALL {
            for kind in code.kinds() {
                assert!(KINDS.contains(kind), "`{code}` names check kind `{kind}`");
            }
        }
    }

    /// Every fixture's expectation (tests/fixtures/EX/NAME/fixture.toml): its diagnosis is a
    /// code, and one that its check's kind may carry. Read statically, so it costs no grading;
    /// the grading itself asserts the same in `CheckResult::diagnose` (debug builds).
    #[test]
    fn each_fixture_expects_a_diagnosis_its_check_may_carry() {
        #[derive(serde::Deserialize)]
        struct Fixture {
            expect: Expect,
        }
        #[derive(serde::Deserialize)]
        struct Expect {
            check: Option<String>,
            diagnosis: Option<String>,
        }
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures");
        let mut seen = 0;
        for exercise in std::fs::read_dir(&root).unwrap() {
            let exercise = exercise.unwrap().path();
            let Ok(fixtures) = std::fs::read_dir(&exercise) else {
                continue;
            };
            for fixture in fixtures {
                let path = fixture.unwrap().path().join("fixture.toml");
                let Ok(text) = std::fs::read_to_string(&path) else {
                    continue;
                };
                let f: Fixture =
                    toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let (Some(check), Some(code)) = (f.expect.check, f.expect.diagnosis) else {
                    continue;
                };
                let check: CheckId = check
                    .parse()
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                let code: kata_diagnosis::Diagnosis = code
                    .parse()
                    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert!(
                    code.may_come_from(check.kind()),
                    "{}: check {check} cannot carry `{code}`; the registry lists it for {:?}",
                    path.display(),
                    code.kinds()
                );
                seen += 1;
            }
        }
        assert!(
            seen > 50,
            "only {seen} fixtures with a diagnosis were found"
        );
    }
}
