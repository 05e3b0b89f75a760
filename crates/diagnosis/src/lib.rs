//! The grader's diagnosis codes: what a failing check names as the likely mistake
//! (`checks[].diagnosis` in the JSON report), as one enum with one printer ([`Display`]), one
//! parser ([`FromStr`]) and serde as the code's text, so that no other code writes a code as a
//! string. [`Diagnosis::ALL`] is the registry: for each code its text, its meaning in one line,
//! and the check kinds that may emit it ([`Diagnosis::kinds`], by the text a check id starts
//! with: `scene`, `particles`, ...). ARCHITECTURE.md's table of every code is generated from it
//! (`harness dev diagnoses`).
//!
//! A crate of its own, on serde alone, so that every other crate of the workspace can name a
//! code without depending on the harness.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// The check kinds that run a submission's scenes: a wgpu error, a panic or a crash fails them.
const SCENE: &[&str] = &["scene"];
/// No check: the code names one wgpu error's cause, under a `gpu_validation_error` check.
const WGPU_ERROR: &[&str] = &[];

/// Declares the enum and its registry from one list, so that a code's variant, text, kinds and
/// meaning cannot drift apart.
macro_rules! diagnoses {
    ($($variant:ident = $text:literal, $kinds:expr, $meaning:literal;)*) => {
        /// A diagnosis code: the likely mistake behind a failed check.
        #[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Diagnosis {
            $(#[doc = concat!("`", $text, "`: ", $meaning)] $variant,)*
            /// A code this harness does not know, read back from a report another version of
            /// the harness wrote (see [`Diagnosis`]'s `Deserialize`). Never emitted.
            Unknown(String),
        }

        impl Diagnosis {
            /// Every code the grader emits, in the order of the registry.
            pub const ALL: &'static [Diagnosis] = &[$(Diagnosis::$variant,)*];

            /// The code's text, as reports and fixtures write it.
            pub fn as_str(&self) -> &str {
                match self {
                    $(Diagnosis::$variant => $text,)*
                    Diagnosis::Unknown(text) => text,
                }
            }

            /// What the code means, in one line.
            pub fn meaning(&self) -> &'static str {
                match self {
                    $(Diagnosis::$variant => $meaning,)*
                    Diagnosis::Unknown(_) => "a code this harness does not know (from a report another version wrote)",
                }
            }

            /// The check kinds (`scene`, `particles`, ... as a check id starts) that may emit
            /// the code; empty for a wgpu error's cause, which no check carries.
            pub fn kinds(&self) -> &'static [&'static str] {
                match self {
                    $(Diagnosis::$variant => $kinds,)*
                    Diagnosis::Unknown(_) => &[],
                }
            }

            /// The code with this text, among those the grader emits.
            fn known(text: &str) -> Option<Diagnosis> {
                match text {
                    $($text => Some(Diagnosis::$variant),)*
                    _ => None,
                }
            }
        }
    };
}

diagnoses! {
    // A scene's run: the response says so, or is missing.
    Todo = "todo", SCENE, "the submission stopped at a `todo!()` (the stub as shipped)";
    Panicked = "panicked", SCENE, "the submission panicked while rendering the scene";
    SandboxDenied = "sandbox_denied", SCENE, "the submission panicked because the sandbox refused a file or a connection";
    Crashed = "crashed", SCENE, "the program exited or died before the scene finished";
    Timeout = "timeout", SCENE, "the program ran past the time limit and was stopped";
    Limit = "limit", SCENE, "the program ran into its memory or file-size limit";
    GpuValidationError = "gpu_validation_error", SCENE, "wgpu reported validation errors during the scene";
    MalformedOutput = "malformed_output", &["scene", "stage"], "the scene's or pass's output is not the size the scene asked for";
    // Gates.
    EntryPointMissing = "entry_point_missing", &["entry-points"], "an entry point the course's Rust uses is missing from the shader";
    InterfaceMismatch = "interface_mismatch", &["interface"], "the shader's inputs and bindings disagree with the Rust's layouts";
    MissingLengthGuard = "missing_length_guard", &["bounds", "particles"], "the compute shader does not return early past the array's end";
    CompileError = "compile_error", &["build"], "rustc reported an error";
    // A picture.
    NothingRendered = "nothing_rendered", SCENE, "the target is still transparent black: nothing cleared it or drew into it";
    NothingDrawn = "nothing_drawn", SCENE, "only the background was drawn, and the source gives no more specific cause";
    WZero = "w_zero", SCENE, "nothing drawn, and the vertex shader writes 0.0 as the clip position's w";
    Culled = "culled", SCENE, "nothing drawn, and the triangle's winding against front_face and cull_mode culls it";
    Uniform = "uniform", SCENE, "the whole target is one colour that is not the background";
    ChannelsSwapped = "channels_swapped", SCENE, "a permutation of the colour channels matches the reference";
    IgnoresTime = "ignores_time", SCENE, "an animated scene equals the first scene while the references differ";
    RotatesWrongWay = "rotates_wrong_way", SCENE, "the shape turns the opposite way to the reference";
    TurnsInDegrees = "turns_in_degrees", SCENE, "the shape turns about 1/57 as fast as the reference: an angle in degrees used as radians";
    RotationSpeed = "rotation_speed", SCENE, "the shape turns at another speed than the reference's, said as a ratio";
    UpsideDown = "upside_down", SCENE, "the image flipped top to bottom matches the reference";
    Mirrored = "mirrored", SCENE, "the image mirrored left to right matches the reference";
    Rotated = "rotated", SCENE, "the image turned by a half or a quarter turn matches the reference";
    Offset = "offset", SCENE, "the image shifted back matches the reference";
    Scaled = "scaled", SCENE, "the image scaled back matches the reference";
    SrgbEncodedTwice = "srgb_encoded_twice", SCENE, "the colours are the expected ones through the sRGB curve once more: gamma applied twice";
    SrgbDecoded = "srgb_decoded", SCENE, "the colours are the expected ones through the inverse sRGB curve: linear values written to an sRGB target's input";
    TooDark = "too_dark", SCENE, "the shape is right but holds under 0.7 of the reference's light";
    TooBright = "too_bright", SCENE, "the shape is right but holds over 1/0.7 of the reference's light";
    WrongColours = "wrong_colours", SCENE, "the drawn shape matches but its colours do not";
    Differs = "differs", SCENE, "the image differs from the reference in a way no other code explains";
    // A uniform colour (ex1).
    WrongColour = "wrong_colour", SCENE, "the target is one colour, but not the expected one";
    NotUniform = "not_uniform", SCENE, "the target should be one colour but is not";
    // A textured quad (ex4).
    TextureEmpty = "texture_empty", SCENE, "the quad is transparent black: the checkerboard's bytes never reached the texture";
    TextureNotSampled = "texture_not_sampled", SCENE, "the quad is one colour: the fragment shader does not sample the texture";
    MissingTriangle = "missing_triangle", SCENE, "only one triangle of the quad is drawn";
    WrongQuadSize = "wrong_quad_size", SCENE, "the quad covers another area than the reference's";
    TextureLevels = "texture_levels", SCENE, "the texture's greys are other levels than the course's";
    WrongFilter = "wrong_filter", SCENE, "the cell edges are blurred: a Linear sampler where the course asks for Nearest";
    TextureSheared = "texture_sheared", SCENE, "the checkerboard is sheared: each of the texture's rows was read from the wrong place";
    NotRepeated = "not_repeated", SCENE, "the texture appears once and its edge texels are stretched: the sampler clamps where it should repeat";
    MirrorRepeated = "mirror_repeated", SCENE, "every other tile is the reference's tile mirrored: the sampler mirrors (MirrorRepeat) where it should repeat";
    WrongCellCount = "wrong_cell_count", SCENE, "the quad shows another number of checkerboard cells than the reference";
    VFlipped = "v_flipped", SCENE, "the texture is upside down: v runs the wrong way";
    // A signed distance field glyph (ex7).
    EdgeInverted = "edge_inverted", SCENE, "inside and outside of the glyph are swapped: the glyph is a hole in a filled square";
    HardEdge = "hard_edge", SCENE, "the glyph's edge is a hard step, without the smooth band";
    FixedBand = "fixed_band", SCENE, "the edge band is a fixed range of distances instead of one from fwidth: its width in pixels grows with the glyph";
    BandFactor = "band_factor", SCENE, "the edge band follows the pixels, as one from fwidth does, but is several times wider or narrower than the reference's";
    BandWidth = "band_width", SCENE, "the edge band is wider or narrower than the reference's, at scenes too few or too alike in size to tell how it scales";
    FwidthNotDistance = "fwidth_not_distance", SCENE, "the band's fwidth takes something other than the distance (the UV), so its width is far from the reference's";
    OutlineColoursSwapped = "outline_colours_swapped", SCENE, "the glyph's inside shows the outline colour: the mix's colours are the wrong way round";
    OutlineSwapped = "outline_swapped", SCENE, "there is no outline: the thresholds of the outline's mix are swapped";
    // Particles drawn (ex5).
    ParticlesNotDrawn = "particles_not_drawn", SCENE, "the image shows no point where the final particles are";
    StrayPixels = "stray_pixels", SCENE, "the image has points where no particle is";
    VariantIgnored = "variant_ignored", SCENE, "a bonus scene's image is the submission's own image of another variant: `frame.variant` changed nothing (not attempted)";
    WrongBackground = "wrong_background", SCENE, "the shape is right but the background differs from the reference's clear colour";
    TooFewVertices = "too_few_vertices", SCENE, "the draw call asks for fewer vertices than the shape needs";
    // A post-processing chain (ex6).
    ChainDiffers = "chain_differs", SCENE, "the chain's final image differs: the failing passes are named";
    PassDiffers = "pass_differs", &["stage"], "a pass's output differs from the reference's and from every known mistake";
    ThresholdKeepsDark = "threshold_keeps_dark", &["stage"], "the threshold pass returns the scene unchanged, dark pixels included";
    ThresholdInverted = "threshold_inverted", &["stage"], "the threshold pass keeps the dark pixels and drops the bright";
    ThresholdAverage = "threshold_average", &["stage"], "the threshold pass compares the channels' average instead of the luminance";
    ThresholdMaxChannel = "threshold_max_channel", &["stage"], "the threshold pass compares the largest channel instead of the luminance";
    ThresholdDropsEverything = "threshold_drops_everything", &["stage"], "the threshold pass returns black everywhere";
    BlurOneSided = "blur_one_sided", &["stage"], "the blur samples one side of the centre only";
    BlurWrongAxis = "blur_wrong_axis", &["stage"], "the blur runs along the other axis";
    BlurMissing = "blur_missing", &["stage"], "the blur pass returns its input unchanged";
    BlurCentreTwice = "blur_centre_twice", &["stage"], "the blur counts the centre tap twice";
    BlurOffsetsNotScaled = "blur_offsets_not_scaled", &["stage"], "the blur's offsets are in uv units, not scaled by the texel size";
    BlurWrongTexelSize = "blur_wrong_texel_size", &["stage"], "the blur steps by a texel of the other dimension";
    CompositeIgnoresIntensity = "composite_ignores_intensity", &["stage"], "the composite ignores bloom_intensity";
    CompositeMissingBloom = "composite_missing_bloom", &["stage"], "the composite leaves the bloom out";
    CompositeMissingScene = "composite_missing_scene", &["stage"], "the composite leaves the scene out";
    CompositeMultiplies = "composite_multiplies", &["stage"], "the composite multiplies scene and bloom instead of adding them";
    VignetteMissing = "vignette_missing", &["stage"], "the vignette pass returns the scene unchanged";
    VignetteInverted = "vignette_inverted", &["stage"], "the vignette darkens the centre instead of the edges";
    // Facts: a named output's bytes (ex4).
    OutputMissing = "output_missing", &["output"], "the named output did not come back";
    CheckerboardSize = "checkerboard_size", &["output"], "make_checkerboard returns the wrong number of bytes";
    CheckerboardInverted = "checkerboard_inverted", &["output"], "the checkerboard's light and dark cells are swapped";
    CheckerboardTransposed = "checkerboard_transposed", &["output"], "the checkerboard's rows and columns are swapped";
    CheckerboardCells = "checkerboard_cells", &["output"], "the checkerboard's cells are another size than asked";
    CheckerboardAlpha = "checkerboard_alpha", &["output"], "the checkerboard's alpha is not 255";
    CheckerboardLevels = "checkerboard_levels", &["output"], "the checkerboard's greys are other levels than the course's";
    CheckerboardDiffers = "checkerboard_differs", &["output"], "the checkerboard's bytes differ in a way no other code explains";
    // The particle buffer against the CPU reference (ex5).
    WrongCount = "wrong_count", &["particles"], "the particle buffer holds another number of particles";
    NotFinite = "not_finite", &["particles"], "the particle buffer holds a NaN or an infinity";
    NotMoved = "not_moved", &["particles"], "the particles did not move: delta_time is zero or the compute pass never ran";
    DtTwice = "dt_twice", &["particles"], "the particles moved twice as far as they should: delta_time applied twice";
    DtIgnored = "dt_ignored", &["particles"], "the particles moved as if delta_time were 1";
    DtScaled = "dt_scaled", &["particles"], "the particles moved another multiple of the distance they should";
    DispatchRoundedDown = "dispatch_rounded_down", &["particles"], "the last particles never move: the dispatch's workgroup count was rounded down";
    NoClamp = "no_clamp", &["particles"], "particles leave the box: the bounce does not clamp the position";
    BounceWrongSign = "bounce_wrong_sign", &["particles"], "particles that hit a wall kept their velocity's sign";
    BounceWrongAxis = "bounce_wrong_axis", &["particles"], "hitting a wall negated the other axis's velocity";
    BounceNegatesBoth = "bounce_negates_both", &["particles"], "hitting one wall negated both velocity components";
    BounceWithoutWall = "bounce_without_wall", &["particles"], "velocities were negated without a wall being hit";
    EffectMissing = "effect_missing", &["particles"], "the particles move as without one of the scene's effects";
    // One wgpu error's cause (gpu_errors/rules.rs), under a gpu_validation_error check.
    FollowOn = "follow_on", WGPU_ERROR, "a wgpu error that only reports an earlier one";
    TextureNotFilterable = "texture_not_filterable", WGPU_ERROR, "a filtering sampler is bound with a texture whose layout entry is not filterable";
    Untranslated = "untranslated", WGPU_ERROR, "a wgpu error no rule recognises (its text is shown as is)";
    EntryPointNotFound = "entry_point_not_found", WGPU_ERROR, "a pipeline names an entry point the shader does not have";
    BindingMissingFromLayout = "binding_missing_from_layout", WGPU_ERROR, "the shader uses a binding the pipeline layout lacks";
    BindingTypeMismatch = "binding_type_mismatch", WGPU_ERROR, "a binding's type in the WGSL differs from its layout entry's";
    BindingVisibility = "binding_visibility", WGPU_ERROR, "a binding's layout entry is not visible to a stage that uses it";
    ShaderInputNotProvided = "shader_input_not_provided", WGPU_ERROR, "a shader reads a location that no vertex attribute or earlier stage provides";
    VertexStrideTooSmall = "vertex_stride_too_small", WGPU_ERROR, "a vertex attribute ends past the array_stride";
    TargetFormatMismatch = "target_format_mismatch", WGPU_ERROR, "the pipeline was built for another target format than the pass draws into";
    BindGroupNotSet = "bind_group_not_set", WGPU_ERROR, "a bind group the pipeline needs was not set before the draw";
    BindGroupLayoutMismatch = "bind_group_layout_mismatch", WGPU_ERROR, "a bind group was made from a layout other than the pipeline's";
    BufferTooSmall = "buffer_too_small", WGPU_ERROR, "a bound buffer is smaller than the shader's type";
    BufferUsageMissing = "buffer_usage_missing", WGPU_ERROR, "a buffer lacks a usage its use needs";
    TextureUsageMissing = "texture_usage_missing", WGPU_ERROR, "a texture lacks a usage its use needs";
    VertexBufferNotSet = "vertex_buffer_not_set", WGPU_ERROR, "a vertex buffer slot the pipeline reads was not set before the draw";
    DrawBeyondVertexBuffer = "draw_beyond_vertex_buffer", WGPU_ERROR, "the draw asks for more vertices than the vertex buffer holds";
    DrawBeyondIndexBuffer = "draw_beyond_index_buffer", WGPU_ERROR, "draw_indexed reads more indices than the bound index buffer holds (none bound: 0)";
    BytesPerRowAlignment = "bytes_per_row_alignment", WGPU_ERROR, "a texture copy's bytes_per_row is not a multiple of 256";
    BytesPerRowTooSmall = "bytes_per_row_too_small", WGPU_ERROR, "a texture copy's bytes_per_row is smaller than one row";
    CopyOverrun = "copy_overrun", WGPU_ERROR, "a copy reads or writes past the end of a buffer or texture";
}

/// The markers around the generated table in ARCHITECTURE.md.
pub const TABLE_BEGIN: &str =
    "<!-- BEGIN every-code: generated from crates/diagnosis by `KATA_UPDATE_DOCS=1 cargo test -p kata-diagnosis`; do not edit -->";
/// See [`TABLE_BEGIN`].
pub const TABLE_END: &str = "<!-- END every-code -->";

/// The registry as a markdown table, one row per code in registry order: the code, the check
/// kinds that may carry it (`—` for a wgpu error's cause) and its meaning.
pub fn markdown_table() -> String {
    let mut out = String::from("| code | checks | meaning |\n|---|---|---|\n");
    for code in Diagnosis::ALL {
        let kinds = match code.kinds() {
            [] => "—".to_string(),
            kinds => kinds
                .iter()
                .map(|k| format!("`{k}`"))
                .collect::<Vec<_>>()
                .join(", "),
        };
        out.push_str(&format!("| `{code}` | {kinds} | {} |\n", code.meaning()));
    }
    out
}

impl Diagnosis {
    /// Whether a check of this kind (`scene`, `particles`, ... as its id starts) may carry the
    /// code.
    pub fn may_come_from(&self, kind: &str) -> bool {
        self.kinds().contains(&kind)
    }
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Why a text is not a diagnosis code.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseDiagnosisError(String);

impl fmt::Display for ParseDiagnosisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` is not a diagnosis code (the codes are listed in ARCHITECTURE.md, \"Diagnoses\")",
            self.0
        )
    }
}

impl std::error::Error for ParseDiagnosisError {}

/// Strict: only the codes the grader emits. Fixture expectations and the command line parse
/// through this, so a misspelt code is an error, never a silent mismatch.
impl FromStr for Diagnosis {
    type Err = ParseDiagnosisError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        Diagnosis::known(text).ok_or_else(|| ParseDiagnosisError(text.to_string()))
    }
}

impl Serialize for Diagnosis {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// Lenient, unlike [`FromStr`]: a stored report (a batch's results, a page's embedded JSON)
/// written by another version of the harness may hold a code since renamed or removed, and
/// must still load, keeping the code's text ([`Diagnosis::Unknown`]). Refusing it would make a
/// whole batch summary unreadable over one old code; dropping it would lose what the report
/// said.
impl<'de> Deserialize<'de> for Diagnosis {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        Ok(Diagnosis::known(&text).unwrap_or(Diagnosis::Unknown(text)))
    }
}

impl PartialEq<&str> for Diagnosis {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_code_prints_and_parses_back() {
        for code in Diagnosis::ALL {
            let text = code.to_string();
            assert_eq!(text.parse::<Diagnosis>().as_ref(), Ok(code), "{text}");
            let json = serde_json::to_string(code).unwrap();
            assert_eq!(json, format!("\"{text}\""));
            assert_eq!(&serde_json::from_str::<Diagnosis>(&json).unwrap(), code);
        }
    }

    #[test]
    fn codes_are_snake_case_unique_and_explained() {
        let mut seen = std::collections::BTreeSet::new();
        for code in Diagnosis::ALL {
            let text = code.as_str();
            assert!(seen.insert(text), "`{text}` is listed twice");
            assert!(
                !text.is_empty()
                    && text
                        .chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                    && !text.starts_with('_')
                    && !text.ends_with('_')
                    && !text.contains("__"),
                "`{text}` is not snake_case"
            );
            let meaning = code.meaning();
            assert!(
                !meaning.is_empty() && !meaning.contains('\n') && !meaning.contains('|'),
                "`{text}`: a meaning is one line, without `|` (it goes in a markdown table)"
            );
        }
    }

    /// ARCHITECTURE.md's "Diagnoses" holds the registry's table, generated (the registry is the
    /// one source: a code added here appears there, its meaning said once), and a hand-written
    /// table of how each family is found, whose codes must all be the registry's.
    #[test]
    fn architecture_md_lists_every_code_as_the_registry_does() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../ARCHITECTURE.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let (Some(begin), Some(end)) = (doc.find(TABLE_BEGIN), doc.find(TABLE_END)) else {
            panic!("ARCHITECTURE.md lacks the markers {TABLE_BEGIN} ... {TABLE_END}");
        };
        let generated = format!("{TABLE_BEGIN}\n{}{TABLE_END}", markdown_table());
        if doc[begin..end + TABLE_END.len()] != generated {
            if std::env::var_os("KATA_UPDATE_DOCS").is_some() {
                let updated = format!(
                    "{}{generated}{}",
                    &doc[..begin],
                    &doc[end + TABLE_END.len()..]
                );
                std::fs::write(path, updated).unwrap();
            } else {
                panic!(
                    "ARCHITECTURE.md's table of every code is not the registry's: run \
                     `KATA_UPDATE_DOCS=1 cargo test -p kata-diagnosis` and commit the file"
                );
            }
        }
        // The hand-written table: the first column of each row up to the generated one.
        let section = &doc[doc.find("## Diagnoses").unwrap()..begin];
        let mut named = 0;
        for row in section.lines().filter(|l| l.starts_with("| `")) {
            let first = row.split('|').nth(1).unwrap();
            // Backticked words of the first column, less the files it names (`compare/facts.rs`).
            let words = first.split('`').skip(1).step_by(2);
            for code in words.filter(|w| !w.contains(['/', '.'])) {
                assert!(
                    code.parse::<Diagnosis>().is_ok(),
                    "ARCHITECTURE.md names `{code}`, which is not a diagnosis code: {row}"
                );
                named += 1;
            }
        }
        assert!(
            named > 40,
            "the hand-written table was not found ({named} codes)"
        );
    }

    #[test]
    fn an_unknown_code_is_refused_by_the_parser_and_kept_by_serde() {
        let e = "wrong_colur".parse::<Diagnosis>().unwrap_err().to_string();
        assert!(e.contains("`wrong_colur` is not a diagnosis code"), "{e}");
        let old: Diagnosis = serde_json::from_str("\"renamed_long_ago\"").unwrap();
        assert_eq!(old, Diagnosis::Unknown("renamed_long_ago".into()));
        assert_eq!(serde_json::to_string(&old).unwrap(), "\"renamed_long_ago\"");
        assert!(old.kinds().is_empty(), "no check may emit an unknown code");
    }
}
