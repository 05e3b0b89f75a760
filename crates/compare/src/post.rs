//! Exercise 6's passes, graded one at a time: SSIM against the reference's output of the pass,
//! and on failure the mistake that explains it.
//!
//! A pass is a pure function of its inputs, so its mistakes can be computed: for each pass the
//! CPU runs the course's formula and the common wrong ones (a blur that samples one side only,
//! a threshold on the plain average...) on the same inputs the student's pass received (the
//! reference's output of the pass before), and the one the student's output matches to within
//! rounding names the diagnosis. A failing output that matches none is described, not guessed.

use crate::report::CheckResult;
use crate::report::Diagnosis;
use crate::score::graded_ssim;
use image::RgbaImage;

/// The luminance weights of the course's threshold.
const LUMA: [f32; 3] = [0.2126, 0.7152, 0.0722];
/// The course's threshold.
const THRESHOLD: f32 = 0.8;
/// The course's 5-tap Gaussian weights (offsets 0..4 texels, mirrored).
const WEIGHTS: [f32; 5] = [0.227, 0.194, 0.122, 0.054, 0.016];

/// The vignette's fade: full brightness within `.0` of the centre (in uv), black from `.1`.
const VIGNETTE: (f32, f32) = (0.2, 0.6);

/// An output counts as a model's when at most this fraction of its pixels differ from the
/// model's by more than [`MATCH_LEVELS`] in any channel. Not a mean: the passes' mistakes
/// change only the pixels near the bright shapes, a small part of a mostly dark image.
const MATCH_FRACTION: f64 = 0.002;
/// GPU and CPU round the same sums differently, and a Linear sampler between texel centres
/// weighs with 8-bit fractions: a level or two here and there.
const MATCH_LEVELS: u8 = 3;

/// A pass's inputs: the framework's scene and the texture the pass sampled as `source`.
pub struct StageInputs<'a> {
    /// The framework's scene (`scene_texture`).
    pub scene: &'a RgbaImage,
    /// The pass's input (`source` and `bloom_texture`).
    pub input: &'a RgbaImage,
}

/// Grades one pass's output.
pub fn grade(
    check: CheckResult,
    pass: &str,
    actual: &RgbaImage,
    expected: &RgbaImage,
    inputs: &StageInputs<'_>,
    min_ssim: f64,
) -> CheckResult {
    let score = match graded_ssim(actual, expected) {
        Ok(s) => s.score(),
        Err(e) => return check.fail(format!("The pass's output could not be compared: {e}.")),
    };
    let check = check.metric("ssim", score).metric("min_ssim", min_ssim);
    if score >= min_ssim {
        return check.pass(format!(
            "Matches the reference's {}: similarity {score:.4}, needs {min_ssim} (SSIM).",
            describe(pass)
        ));
    }
    let failed = |message: String| check.clone().fail(message);
    match explain(pass, actual, inputs) {
        Some(mistake) => failed(format!(
            "Differs from the reference's {}: similarity {score:.4}, needs {min_ssim} (SSIM). {}",
            describe(pass),
            mistake.message
        ))
        .diagnose(mistake.diagnosis)
        .hint(mistake.hint),
        None => failed(format!(
            "The {} differs from the reference's (similarity {score:.4}, needs {min_ssim}; SSIM), \
             and from every common mistake the grader knows. {}",
            describe(pass),
            difference_summary(actual, expected)
        ))
        .diagnose(Diagnosis::PassDiffers),
    }
}

/// The course's name for a pass's output.
fn describe(pass: &str) -> &'static str {
    match pass {
        "threshold" => "threshold pass's output",
        "blur_h" => "horizontal blur's output",
        "blur_v" => "vertical blur's output",
        "composite" => "composite's output",
        "vignette" => "vignette's output",
        _ => "pass's output",
    }
}

/// A known mistake: what it does to the output, and how to fix it.
#[derive(Debug, Clone, PartialEq)]
pub struct Mistake {
    /// The diagnosis code.
    pub diagnosis: Diagnosis,
    /// What the student's output shows.
    pub message: String,
    /// What to change.
    pub hint: String,
}

/// The mistake the output matches, if it matches one better than the course's formula.
pub fn explain(pass: &str, actual: &RgbaImage, inputs: &StageInputs<'_>) -> Option<Mistake> {
    let actual = Planes::from_image(actual);
    let scene = Planes::from_image(inputs.scene);
    let input = Planes::from_image(inputs.input);
    let (correct, candidates) = models(pass, &scene, &input)?;
    let correct_error = actual.mean_difference(&correct);
    candidates
        .into_iter()
        .filter(|(_, output)| actual.fraction_off(output) <= MATCH_FRACTION)
        .map(|(mistake, output)| (actual.mean_difference(&output), mistake))
        .filter(|(error, _)| *error < correct_error)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, mistake)| mistake)
}

/// A colour image as f32 values in 0..1, RGBA per pixel, rows top first.
#[derive(Clone)]
struct Planes {
    width: usize,
    height: usize,
    pixels: Vec<[f32; 4]>,
}

impl Planes {
    fn from_image(image: &RgbaImage) -> Planes {
        Planes {
            width: image.width() as usize,
            height: image.height() as usize,
            pixels: image
                .pixels()
                .map(|p| p.0.map(|c| c as f32 / 255.0))
                .collect(),
        }
    }

    fn map(&self, f: impl Fn(usize, [f32; 4]) -> [f32; 4]) -> Planes {
        Planes {
            pixels: self
                .pixels
                .iter()
                .enumerate()
                .map(|(i, &p)| f(i, p))
                .collect(),
            ..self.clone()
        }
    }

    /// What a Linear, clamp-to-edge sampler returns at pixel (x, y) moved by `dx`, `dy` texels.
    fn sample(&self, x: usize, y: usize, dx: f32, dy: f32) -> [f32; 4] {
        let fx = x as f32 + dx;
        let fy = y as f32 + dy;
        let (x0, tx) = (fx.floor(), fx - fx.floor());
        let (y0, ty) = (fy.floor(), fy - fy.floor());
        let at = |xi: f32, yi: f32| {
            let xi = xi.clamp(0.0, (self.width - 1) as f32) as usize;
            let yi = yi.clamp(0.0, (self.height - 1) as f32) as usize;
            self.pixels[yi * self.width + xi]
        };
        let (a, b) = (at(x0, y0), at(x0 + 1.0, y0));
        let (c, d) = (at(x0, y0 + 1.0), at(x0 + 1.0, y0 + 1.0));
        std::array::from_fn(|k| {
            let top = a[k] + (b[k] - a[k]) * tx;
            let bottom = c[k] + (d[k] - c[k]) * tx;
            top + (bottom - top) * ty
        })
    }

    /// Per-channel differences over R, G and B, in levels (0-255), after storing `other` as
    /// an Rgba8Unorm texture would (clamped, rounded).
    fn differences<'a>(&'a self, other: &'a Planes) -> impl Iterator<Item = [u8; 3]> + 'a {
        let level = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
        self.pixels
            .iter()
            .zip(&other.pixels)
            .map(move |(a, b)| std::array::from_fn(|k| level(a[k]).abs_diff(level(b[k]))))
    }

    /// Mean absolute difference over R, G and B, in levels.
    fn mean_difference(&self, other: &Planes) -> f64 {
        let sum: f64 = self
            .differences(other)
            .map(|d| d.iter().map(|&v| v as f64).sum::<f64>())
            .sum();
        sum / (self.pixels.len() * 3).max(1) as f64
    }

    /// The fraction of pixels that differ by more than [`MATCH_LEVELS`] in some channel.
    fn fraction_off(&self, other: &Planes) -> f64 {
        let off = self
            .differences(other)
            .filter(|d| d.iter().any(|&v| v > MATCH_LEVELS))
            .count();
        off as f64 / self.pixels.len().max(1) as f64
    }
}

/// The course's formula for a pass and the common mistakes, each run on the same inputs.
fn models(pass: &str, scene: &Planes, input: &Planes) -> Option<(Planes, Vec<(Mistake, Planes)>)> {
    match pass {
        "threshold" => Some(threshold_models(scene)),
        "blur_h" => Some(blur_models(input, Axis::Horizontal)),
        "blur_v" => Some(blur_models(input, Axis::Vertical)),
        "composite" => Some(composite_models(scene, input)),
        "vignette" => Some(vignette_models(input)),
        _ => None,
    }
}

fn mistake(diagnosis: Diagnosis, message: impl Into<String>, hint: impl Into<String>) -> Mistake {
    Mistake {
        diagnosis,
        message: message.into(),
        hint: hint.into(),
    }
}

/// Perceptual luminance, as the course computes it.
fn luma(c: [f32; 4]) -> f32 {
    c[0] * LUMA[0] + c[1] * LUMA[1] + c[2] * LUMA[2]
}

fn threshold_models(scene: &Planes) -> (Planes, Vec<(Mistake, Planes)>) {
    let keep_if = |keep: fn([f32; 4]) -> bool| {
        scene.map(move |_, c| if keep(c) { c } else { [0.0, 0.0, 0.0, 1.0] })
    };
    let correct = keep_if(|c| luma(c) > THRESHOLD);
    let hint_luma = "Keep the colour only where dot(color.rgb, vec3f(0.2126, 0.7152, 0.0722)) > 0.8; return vec4f(0.0, 0.0, 0.0, 1.0) elsewhere.";
    let candidates = vec![
        (
            mistake(
                Diagnosis::ThresholdKeepsDark,
                "The threshold keeps the dark pixels: its output is the scene unchanged, so the \
                 whole scene would glow.",
                hint_luma,
            ),
            scene.clone(),
        ),
        (
            mistake(
                Diagnosis::ThresholdInverted,
                "The threshold is inverted: it keeps the dark pixels and blacks out the bright \
                 ones.",
                "Return the colour when brightness > 0.8 (not < 0.8), black otherwise.",
            ),
            keep_if(|c| luma(c) <= THRESHOLD),
        ),
        (
            mistake(
                Diagnosis::ThresholdAverage,
                "The threshold drops the yellow disc, whose perceptual luminance is 0.84 but \
                 whose plain average is 0.72: it compares (r + g + b) / 3.",
                "Weigh the channels as the eye does: brightness = dot(color.rgb, vec3f(0.2126, 0.7152, 0.0722)).",
            ),
            keep_if(|c| (c[0] + c[1] + c[2]) / 3.0 > THRESHOLD),
        ),
        (
            mistake(
                Diagnosis::ThresholdMaxChannel,
                "The threshold keeps the red disc, whose red channel is 0.9 but whose \
                 luminance is only 0.35: it compares the largest channel.",
                "Compare the perceptual luminance, dot(color.rgb, vec3f(0.2126, 0.7152, 0.0722)), with 0.8.",
            ),
            keep_if(|c| c[0].max(c[1]).max(c[2]) > THRESHOLD),
        ),
        (
            mistake(
                Diagnosis::ThresholdDropsEverything,
                "The threshold returns black everywhere, the bright discs and lines included.",
                hint_luma,
            ),
            scene.map(|_, _| [0.0, 0.0, 0.0, 1.0]),
        ),
    ];
    (correct, candidates)
}

/// The direction a blur pass spreads along.
#[derive(Clone, Copy, PartialEq)]
enum Axis {
    Horizontal,
    Vertical,
}

impl Axis {
    fn other(self) -> Axis {
        match self {
            Axis::Horizontal => Axis::Vertical,
            Axis::Vertical => Axis::Horizontal,
        }
    }
}

/// How a blur samples: which taps, how far apart (in texels), along which axis.
#[derive(Clone, Copy)]
struct Taps {
    axis: Axis,
    step: f32,
    plus: bool,
    minus: bool,
    centre_twice: bool,
}

fn blur(input: &Planes, taps: Taps) -> Planes {
    let width = input.width;
    input.map(|i, _| {
        let (x, y) = (i % width, i / width);
        let mut sum = [0.0f32; 4];
        let mut add = |offset: f32, weight: f32| {
            let (dx, dy) = match taps.axis {
                Axis::Horizontal => (offset, 0.0),
                Axis::Vertical => (0.0, offset),
            };
            let s = input.sample(x, y, dx, dy);
            for k in 0..4 {
                sum[k] += s[k] * weight;
            }
        };
        for (tap, &weight) in WEIGHTS.iter().enumerate() {
            let offset = tap as f32 * taps.step;
            if tap == 0 {
                add(
                    0.0,
                    if taps.centre_twice {
                        2.0 * weight
                    } else {
                        weight
                    },
                );
                continue;
            }
            if taps.plus {
                add(offset, weight);
            }
            if taps.minus {
                add(-offset, weight);
            }
        }
        sum
    })
}

fn blur_models(input: &Planes, axis: Axis) -> (Planes, Vec<(Mistake, Planes)>) {
    let (name, along, coordinate, size, other_size) = match axis {
        Axis::Horizontal => ("horizontal blur", "x", "x", input.width, input.height),
        Axis::Vertical => ("vertical blur", "y", "y", input.height, input.width),
    };
    let both = Taps {
        axis,
        step: 1.0,
        plus: true,
        minus: true,
        centre_twice: false,
    };
    let correct = blur(input, both);
    let (plus_side, minus_side) = match axis {
        Axis::Horizontal => ("right", "left"),
        Axis::Vertical => ("bottom", "top"),
    };
    let one_sided = |spreads: &str, missing: &str| {
        mistake(
            Diagnosis::BlurOneSided,
            format!(
                "The {name} samples only one side: each bright pixel's glow spreads to the \
                 {spreads} but not to the {missing}."
            ),
            "Add the mirrored sample too: for every tap but the centre, textureSample at in.uv + offset and at in.uv - offset, with the same weight.",
        )
    };
    let wrong_axis = mistake(
        Diagnosis::BlurWrongAxis,
        format!(
            "The {name} spreads along the other axis: its offsets move {}, not {along}.",
            if along == "x" { "y" } else { "x" }
        ),
        format!(
            "In the {name} the offset is {}.",
            if axis == Axis::Horizontal {
                "vec2f(offsets[i] * texel_size, 0.0)"
            } else {
                "vec2f(0.0, offsets[i] * texel_size)"
            }
        ),
    );
    let mut candidates = vec![
        (
            one_sided(plus_side, minus_side),
            blur(input, Taps { minus: false, ..both }),
        ),
        (
            one_sided(minus_side, plus_side),
            blur(input, Taps { plus: false, ..both }),
        ),
        (
            wrong_axis.clone(),
            blur(input, Taps { axis: axis.other(), ..both }),
        ),
        (
            // blur_vertical copied from blur_horizontal with only the texel size changed:
            // along x again, by 1 / height.
            wrong_axis,
            blur(
                input,
                Taps {
                    axis: axis.other(),
                    step: other_size as f32 / size as f32,
                    ..both
                },
            ),
        ),
        (
            mistake(
                Diagnosis::BlurMissing,
                format!("The {name} does not blur: it returns its input unchanged."),
                "Sum nine samples of source: the centre with weight 0.227, and at 1, 2, 3 and 4 texels on either side with 0.194, 0.122, 0.054 and 0.016.",
            ),
            input.clone(),
        ),
        (
            mistake(
                Diagnosis::BlurCentreTwice,
                format!(
                    "The {name} adds the centre tap twice (its weights sum to 1.23, not 1.0), \
                     so the image gets brighter."
                ),
                "Add the mirrored sample only for i > 0: the centre is sampled once.",
            ),
            blur(input, Taps { centre_twice: true, ..both }),
        ),
        (
            mistake(
                Diagnosis::BlurOffsetsNotScaled,
                format!(
                    "The {name}'s offsets are whole texture widths (uv units), so every tap but \
                     the centre samples the texture's edge."
                ),
                format!(
                    "Multiply each offset by texel_size = 1.0 / f32(textureDimensions(source).{coordinate}): one texel in uv."
                ),
            ),
            blur(input, Taps { step: size as f32, ..both }),
        ),
    ];
    if size != other_size {
        candidates.push((
            mistake(
                Diagnosis::BlurWrongTexelSize,
                format!(
                    "The {name} steps by a texel of the other dimension: 1 / {other_size} \
                     rather than 1 / {size}."
                ),
                format!(
                    "Take the {name}'s texel size from textureDimensions(source).{coordinate}."
                ),
            ),
            blur(
                input,
                Taps {
                    step: size as f32 / other_size as f32,
                    ..both
                },
            ),
        ));
    }
    (correct, candidates)
}

fn composite_models(scene: &Planes, bloom: &Planes) -> (Planes, Vec<(Mistake, Planes)>) {
    let intensity = headless::post::BLOOM_INTENSITY;
    let combine = |f: fn([f32; 4], [f32; 4], f32) -> [f32; 4]| {
        scene.map(move |i, s| f(s, bloom.pixels[i], intensity))
    };
    let correct = combine(|s, b, k| std::array::from_fn(|c| s[c] + b[c] * k));
    let hint = "return scene + bloom * bloom_intensity, with scene sampled from scene_texture and bloom from bloom_texture.";
    let candidates = vec![
        (
            mistake(
                Diagnosis::CompositeIgnoresIntensity,
                format!(
                    "The composite adds the bloom at full strength: bloom_intensity ({intensity} \
                     here) is not applied."
                ),
                "Multiply the bloom by bloom_intensity before adding it: scene + bloom * bloom_intensity.",
            ),
            combine(|s, b, _| std::array::from_fn(|c| s[c] + b[c])),
        ),
        (
            mistake(
                Diagnosis::CompositeMissingBloom,
                "The composite returns the scene without the bloom: nothing glows.",
                hint,
            ),
            scene.clone(),
        ),
        (
            mistake(
                Diagnosis::CompositeMissingScene,
                "The composite returns only the bloom: the scene under it is missing.",
                hint,
            ),
            combine(|_, b, k| std::array::from_fn(|c| b[c] * k)),
        ),
        (
            mistake(
                Diagnosis::CompositeMultiplies,
                "The composite multiplies the scene by the bloom; bloom adds light, so dark \
                 areas turn black instead of staying as they were.",
                hint,
            ),
            combine(|s, b, k| std::array::from_fn(|c| s[c] * b[c] * k)),
        ),
    ];
    (correct, candidates)
}

fn vignette_models(input: &Planes) -> (Planes, Vec<(Mistake, Planes)>) {
    let (w, h) = (input.width as f32, input.height as f32);
    let width = input.width;
    let fade = move |i: usize| {
        let u = ((i % width) as f32 + 0.5) / w - 0.5;
        let v = ((i / width) as f32 + 0.5) / h - 0.5;
        let d = (u * u + v * v).sqrt();
        let t = ((d - VIGNETTE.0) / (VIGNETTE.1 - VIGNETTE.0)).clamp(0.0, 1.0);
        1.0 - t * t * (3.0 - 2.0 * t)
    };
    let scaled = |f: &dyn Fn(usize) -> f32| {
        input.map(|i, c| {
            let k = f(i);
            [c[0] * k, c[1] * k, c[2] * k, c[3]]
        })
    };
    let correct = scaled(&fade);
    let candidates = vec![
        (
            mistake(
                Diagnosis::VignetteMissing,
                "The vignette returns the scene unchanged: the edges are not darkened.",
                "Multiply the colour by 1.0 - smoothstep(0.2, 0.6, distance(in.uv, vec2f(0.5))).",
            ),
            input.clone(),
        ),
        (
            mistake(
                Diagnosis::VignetteInverted,
                "The vignette is inverted: it darkens the centre and keeps the edges.",
                "The fade is 1.0 - smoothstep(0.2, 0.6, d): full brightness near the centre.",
            ),
            scaled(&|i| 1.0 - fade(i)),
        ),
    ];
    (correct, candidates)
}

/// Where and how much an output differs, in words, for a failure no mistake explains.
fn difference_summary(actual: &RgbaImage, expected: &RgbaImage) -> String {
    let mean = |image: &RgbaImage| {
        image
            .pixels()
            .map(|p| (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0)
            .sum::<f64>()
            / (image.width() * image.height()).max(1) as f64
    };
    let differing = actual
        .pixels()
        .zip(expected.pixels())
        .filter(|(a, e)| (0..3).any(|k| a[k].abs_diff(e[k]) > 8))
        .count();
    format!(
        "{:.1}% of its pixels differ by more than 8 levels; its mean brightness is {:.1} \
         against the reference's {:.1}. The difference image shows where.",
        100.0 * differing as f64 / (actual.width() * actual.height()).max(1) as f64,
        mean(actual),
        mean(expected)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dark image with one bright 4x4 square and one dim one.
    fn scene() -> RgbaImage {
        RgbaImage::from_fn(32, 24, |x, y| {
            if (10..14).contains(&x) && (8..12).contains(&y) {
                image::Rgba([255, 255, 255, 255])
            } else if (20..24).contains(&x) && (8..12).contains(&y) {
                image::Rgba([230, 50, 50, 255])
            } else {
                image::Rgba([5, 8, 20, 255])
            }
        })
    }

    fn to_image(p: &Planes) -> RgbaImage {
        RgbaImage::from_fn(p.width as u32, p.height as u32, |x, y| {
            let c = p.pixels[y as usize * p.width + x as usize];
            image::Rgba(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
        })
    }

    #[test]
    fn each_blur_mistake_is_named_by_its_own_model() {
        let input = scene();
        let planes = Planes::from_image(&input);
        let (correct, candidates) = blur_models(&planes, Axis::Horizontal);
        let inputs = StageInputs {
            scene: &input,
            input: &input,
        };
        assert_eq!(explain("blur_h", &to_image(&correct), &inputs), None);
        for (mistake, output) in candidates {
            let found = explain("blur_h", &to_image(&output), &inputs)
                .unwrap_or_else(|| panic!("{} not recognised", mistake.diagnosis));
            assert_eq!(found.diagnosis, mistake.diagnosis);
        }
    }

    #[test]
    fn a_one_sided_blur_says_which_side_is_missing() {
        let input = scene();
        let planes = Planes::from_image(&input);
        let right_only = blur(
            &planes,
            Taps {
                axis: Axis::Horizontal,
                step: 1.0,
                plus: true,
                minus: false,
                centre_twice: false,
            },
        );
        let inputs = StageInputs {
            scene: &input,
            input: &input,
        };
        let found = explain("blur_h", &to_image(&right_only), &inputs).unwrap();
        assert!(
            found.message.contains("to the right but not to the left"),
            "{}",
            found.message
        );
    }

    #[test]
    fn threshold_mistakes_are_told_apart() {
        let input = scene();
        let planes = Planes::from_image(&input);
        let (correct, candidates) = threshold_models(&planes);
        let inputs = StageInputs {
            scene: &input,
            input: &input,
        };
        assert_eq!(explain("threshold", &to_image(&correct), &inputs), None);
        // The test scene has no yellow: the average and the luminance agree on it, so that
        // model is indistinguishable from the correct one and must not be reported.
        for (mistake, output) in candidates {
            let found = explain("threshold", &to_image(&output), &inputs);
            if mistake.diagnosis == Diagnosis::ThresholdAverage {
                assert_eq!(found, None);
            } else {
                assert_eq!(found.map(|m| m.diagnosis), Some(mistake.diagnosis));
            }
        }
    }

    #[test]
    fn an_output_matching_no_model_gets_no_guess() {
        let input = scene();
        let noise = RgbaImage::from_fn(32, 24, |x, y| {
            image::Rgba([(x * 7 % 255) as u8, (y * 11 % 255) as u8, 128, 255])
        });
        let inputs = StageInputs {
            scene: &input,
            input: &input,
        };
        for pass in ["threshold", "blur_h", "blur_v", "composite", "vignette"] {
            assert_eq!(explain(pass, &noise, &inputs), None, "{pass}");
        }
    }
}
