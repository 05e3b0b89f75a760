//! Exercise 7's measures and diagnoses: the glyph's coverage read back from the image, the
//! anti-aliasing band's width in pixels, and the mistakes of section 17 (the edge inverted, a
//! hard `step` edge, a band that does not follow the scale, a band that does but with the wrong
//! width, the outline's thresholds swapped).
//!
//! The target is Rgba8Unorm, so a pixel the glyph covers by `a` stores
//! `background + a * (fill - background)`: coverage is that line solved for `a`. The band is
//! measured as the partly covered pixels per pixel of edge length, which is its width across
//! the edge whatever the edge's direction. SSIM alone cannot grade it: on the huge scene the
//! glyph is mostly flat colour, and an edge of the wrong width changes a thin line of it.

use super::texture::Diagnosis;
use headless::sdf::{Effect, Placement, FILL, OUTLINE};
use image::RgbaImage;
use kata_diagnosis::Diagnosis as Code;

/// Coverage below which a pixel counts as outside and above `1 - PARTIAL` as inside: a few
/// levels of the 216 between background and fill, above the blend's rounding.
const PARTIAL: f64 = 0.04;

/// Edge pixels below which the band is not measured (too little edge to average over).
const MIN_EDGE_PX: f64 = 8.0;

/// The band's width over the reference's, outside which the edge does not hold its quality.
/// The solution's band is 1.5 times the distance's change per pixel across the edge's
/// diagonal extent (fwidth sums |dx| and |dy|), so a correct band computed from the gradient's
/// length is up to 1.41 times narrower; a fixed band is 0.3 to 15 times the reference's
/// across the course's scenes (measured: see ARCHITECTURE.md, "Exercise 7").
const BAND_RATIO: (f64, f64) = (0.55, 1.6);

/// A band this narrow (in pixels) has no partly covered pixels at all: a `step`.
const HARD_EDGE_PX: f64 = 0.1;

/// The anti-aliasing band of the fill, in the student's image and in the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeBands {
    /// Pixels across the edge in the student's image.
    pub actual: f64,
    /// Pixels across the edge in the reference.
    pub expected: f64,
    /// The glyph's quad side in pixels, for the feedback.
    pub glyph_px: f64,
}

impl EdgeBands {
    /// The student's band is within [`BAND_RATIO`] of the reference's.
    pub fn holds(&self) -> bool {
        let ratio = self.actual / self.expected;
        ratio >= BAND_RATIO.0 && ratio <= BAND_RATIO.1
    }
}

/// Slope of the band's ratio to the reference's against the glyph's size (both logarithmic)
/// above which the band grows with the glyph. A fixed range of distances is as many pixels as
/// the glyph is large (slope 1: measured 0.94 over the course's scenes, 0.17 to 10 times the
/// reference's from 24 to 1800 px); a band from fwidth keeps its width in pixels (slope 0:
/// measured 0.03 with `fwidth(distance) * 2.0`, 0.1 with `fwidth(in.uv.x) * 0.75`).
const GROWS_SLOPE: f64 = 0.5;

/// Glyph sizes (largest over smallest) that the fill scenes must span for the slope to mean
/// anything.
const MIN_SIZE_SPAN: f64 = 2.0;

/// How the student's band behaves across every fill scene of a submission, which one scene
/// cannot tell: a fixed band of distances and a band from fwidth with the wrong factor can be
/// equally wide at one size, and differ in how the width changes with the size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling {
    /// No scene has a partly covered pixel: a `step`.
    Hard,
    /// The band's width in pixels grows with the glyph: a fixed range of distances.
    Grows {
        /// The band over the reference's at the smallest and at the largest glyph measured.
        smallest: (f64, f64),
        largest: (f64, f64),
    },
    /// The band's width in pixels is about the same at every size, as fwidth's is.
    Steady {
        /// The band's width over the reference's (geometric mean over the scenes measured).
        factor: f64,
        /// The narrowest and widest band measured, in pixels.
        px: (f64, f64),
        /// The smallest and largest glyph measured, in pixels across.
        glyph: (f64, f64),
    },
}

/// How the band behaves across the fill scenes' bands (`measure` of each); `None` where the
/// scenes cannot tell (too few with a band, or all of about one size).
pub fn scaling(bands: &[EdgeBands]) -> Option<Scaling> {
    if bands.is_empty() {
        return None;
    }
    if bands.iter().all(|b| b.actual < HARD_EDGE_PX) {
        return Some(Scaling::Hard);
    }
    // Scenes whose band is too narrow to cover a pixel partly say nothing of its slope.
    let shown: Vec<&EdgeBands> = bands.iter().filter(|b| b.actual >= HARD_EDGE_PX).collect();
    let by_size = |a: &&&EdgeBands, b: &&&EdgeBands| a.glyph_px.total_cmp(&b.glyph_px);
    let smallest = *shown.iter().min_by(by_size)?;
    let largest = *shown.iter().max_by(by_size)?;
    if largest.glyph_px < MIN_SIZE_SPAN * smallest.glyph_px {
        return None;
    }
    // Least squares of ln(ratio) on ln(size).
    let points: Vec<(f64, f64)> = shown
        .iter()
        .map(|b| (b.glyph_px.ln(), (b.actual / b.expected).ln()))
        .collect();
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let ratio = |b: &EdgeBands| (b.actual / b.expected, b.glyph_px);
    if slope > GROWS_SLOPE {
        return Some(Scaling::Grows {
            smallest: ratio(smallest),
            largest: ratio(largest),
        });
    }
    let px = shown.iter().map(|b| b.actual);
    Some(Scaling::Steady {
        factor: my.exp(),
        px: (
            px.clone().fold(f64::INFINITY, f64::min),
            px.fold(0.0, f64::max),
        ),
        glyph: (smallest.glyph_px, largest.glyph_px),
    })
}

/// How a scene shows the glyph, from its variant, where the exercise's course file switches
/// the `sdf` diagnoses on (`applies`).
fn placement(applies: bool, variant: Option<&str>) -> Option<Placement> {
    applies.then(|| Placement::parse(variant).ok())?
}

/// The bands of a fill scene of an exercise with the `sdf` diagnoses (`applies`); `None` for
/// other scenes and exercises, or where either image has too little edge to measure.
pub fn measure(
    applies: bool,
    variant: Option<&str>,
    actual: &RgbaImage,
    expected: &RgbaImage,
) -> Option<EdgeBands> {
    let placement = placement(applies, variant)?;
    if placement.effect != Effect::Fill || actual.dimensions() != expected.dimensions() {
        return None;
    }
    let cover = Coverage::new(expected);
    Some(EdgeBands {
        actual: band_px(&cover.map(actual))?,
        expected: band_px(&cover.map(expected))?,
        glyph_px: placement.size_px(expected.height()) as f64,
    })
}

/// The mistake that explains a failing scene of an exercise with the `sdf` diagnoses
/// (`applies`), if one does; `scaling` is how the band behaves across every fill scene
/// ([`scaling`]), where that is known.
pub fn diagnose(
    applies: bool,
    variant: Option<&str>,
    actual: &RgbaImage,
    expected: &RgbaImage,
    scaling: Option<Scaling>,
) -> Option<Diagnosis> {
    let placement = placement(applies, variant)?;
    if actual.dimensions() != expected.dimensions() {
        return None;
    }
    let cover = Coverage::new(expected);
    let a = cover.map(actual);
    if a.iter().all(|&c| c < PARTIAL) {
        let entry = placement.effect.entry_point();
        return Some((
            Code::NothingDrawn,
            format!(
                "Only the background was drawn: {entry} returns alpha 0 (or less) everywhere, so \
                 no part of the glyph covers a pixel."
            ),
            format!(
                "Replace the stub's constant in {entry}: sample the distance with \
                 textureSample(sdf_texture, samp, in.uv).r and turn it into alpha with \
                 smoothstep around 0.5, the edge (above 0.5 is inside)."
            ),
        ));
    }
    match placement.effect {
        Effect::Fill => {
            let e = cover.map(expected);
            if let Some(d) = inverted(&a, &e) {
                return Some(d);
            }
            let bands = EdgeBands {
                actual: band_px(&a)?,
                expected: band_px(&e)?,
                glyph_px: placement.size_px(expected.height()) as f64,
            };
            band(&bands, scaling)
        }
        Effect::Outline => outline(actual, expected),
    }
}

/// Inside and outside swapped: the student's opaque pixels are the reference's transparent
/// ones, and the other way round.
fn inverted(a: &[f64], e: &[f64]) -> Option<Diagnosis> {
    let inside_e = e.iter().filter(|&&c| c > 1.0 - PARTIAL).count();
    let inside_a = a.iter().filter(|&&c| c > 1.0 - PARTIAL).count();
    let lost = a
        .iter()
        .zip(e)
        .filter(|&(&a, &e)| e > 1.0 - PARTIAL && a < PARTIAL)
        .count();
    let gained = a
        .iter()
        .zip(e)
        .filter(|&(&a, &e)| a > 1.0 - PARTIAL && e < PARTIAL)
        .count();
    let share = |n: usize, of: usize| n as f64 / of.max(1) as f64;
    (inside_a > 0 && share(lost, inside_e) > 0.8 && share(gained, inside_a) > 0.8).then(|| {
        (
            Code::EdgeInverted,
            "Inside and outside are swapped: the glyph is a hole in a filled square. The texture \
             stores 0.5 on the edge and more than 0.5 inside (the course's texture convention, \
             not the negative-inside distances of its circle example)."
                .to_string(),
            "Alpha must grow with the distance: smoothstep(0.5 - aa_width, 0.5 + aa_width, \
             distance), with the lower edge first; not 1.0 - smoothstep(...) or the edges the \
             other way round."
                .to_string(),
        )
    })
}

/// A band without partly covered pixels, one that does not follow the glyph's size, or one
/// that does with the wrong width: which, from how the band behaves across the scenes
/// (`scaling`), since one scene cannot tell a fixed band from a band from fwidth with the
/// wrong factor.
fn band(bands: &EdgeBands, scaling: Option<Scaling>) -> Option<Diagnosis> {
    let EdgeBands {
        actual,
        expected,
        glyph_px,
    } = *bands;
    let yours = format!(
        "Your edge is {actual:.1} px wide at {glyph_px:.0} px across, the reference's \
         {expected:.1} px."
    );
    let hard = actual < HARD_EDGE_PX && expected >= 5.0 * HARD_EDGE_PX;
    match scaling {
        // A band from fwidth a fraction of the reference's leaves no pixel partly covered on
        // a large glyph too (measured: `fwidth(in.uv.x) * 0.75` on the large and huge
        // scenes), where other sizes show it: that is no `step`.
        Some(Scaling::Steady { factor, px, glyph })
            if (hard && factor < 1.0) || (!hard && !bands.holds()) =>
        {
            let times = if factor >= 1.0 {
                format!("{factor:.1} times")
            } else {
                format!("only {:.0}% of", factor * 100.0)
            };
            let steady = format!(
                "measured in pixels, as it should be (its width stays between {:.1} and {:.1} px \
                 from {:.0} to {:.0} px across), but {times} the reference's width",
                px.0, px.1, glyph.0, glyph.1
            );
            let why = if hard {
                format!(
                    "No pixel along the edge is partly covered at {glyph_px:.0} px across (the \
                     reference's band is {expected:.1} px wide), yet the edge is no `step`: \
                     your band is {steady}, too narrow here to cover a pixel partly."
                )
            } else if factor > 1.0 {
                format!("{yours} Your band is {steady}, so the edge looks blurred.")
            } else {
                format!("{yours} Your band is {steady}, so the edge is almost hard and aliases.")
            };
            let hint = if factor > 1.0 {
                format!(
                    "Keep aa_width from fwidth(distance), and make it {factor:.1} times smaller: \
                     divide the factor that multiplies fwidth by {factor:.1}."
                )
            } else {
                format!(
                    "Make aa_width about {:.0} times larger: check that fwidth takes the distance \
                     (not the UV or another coordinate) and the factor that multiplies it.",
                    1.0 / factor
                )
            };
            Some((Code::BandFactor, why, hint))
        }
        _ if hard => Some((
            Code::HardEdge,
            format!(
                "The edge is hard: no pixel along it is partly covered (the reference's band is \
                 {expected:.1} px wide at {glyph_px:.0} px across), so it shows stair steps. \
                 That is a `step` or a comparison with 0.5, not an anti-aliased edge."
            ),
            "Blend across a band around the edge: smoothstep(0.5 - aa_width, 0.5 + aa_width, \
             distance) with aa_width = fwidth(distance) * 0.75, which keeps it about 1.5 px \
             wide at any size."
                .to_string(),
        )),
        _ if bands.holds() => None,
        Some(Scaling::Grows { smallest, largest }) => {
            let how = if actual > expected {
                "so large text looks blurred"
            } else {
                "so small text aliases, as with no band at all"
            };
            Some((
                Code::FixedBand,
                format!(
                    "{yours} Its width in pixels grows with the glyph: {:.1} times the \
                     reference's at {:.0} px across, {:.1} times at {:.0} px, {how}. A fixed \
                     range of distances does that: the band must be measured in pixels, not in \
                     distance.",
                    smallest.0, smallest.1, largest.0, largest.1
                ),
                "Scale the band with fwidth: aa_width = fwidth(distance) * 0.75 and \
                 smoothstep(0.5 - aa_width, 0.5 + aa_width, distance), instead of a fixed range \
                 of distances, so it stays about 1.5 px wide from 24 to 1800 px."
                    .to_string(),
            ))
        }
        // One scene, or scenes of about one size: how the band scales is not known, so
        // the feedback says what was measured and what a right band does, no cause.
        _ => Some((
            Code::BandWidth,
            format!(
                "{yours} The band must stay about {expected:.1} px wide at any size, which \
                 a band from fwidth(distance) does."
            ),
            "Make the band from fwidth: smoothstep(0.5 - aa_width, 0.5 + aa_width, distance) \
             with aa_width = fwidth(distance) times a factor, chosen so that the edge is about \
             as wide as the reference's."
                .to_string(),
        )),
    }
}

/// The outline scene: an outline missing because the thresholds are swapped, or its colours
/// the wrong way round.
fn outline(actual: &RgbaImage, expected: &RgbaImage) -> Option<Diagnosis> {
    let bg = rgb(expected.get_pixel(0, 0));
    let fill = bytes(FILL);
    let ring = bytes(OUTLINE);
    let class = |p: [u8; 3]| -> Option<u8> {
        [bg, fill, ring]
            .iter()
            .position(|c| super::close(p, *c, 12))
            .map(|i| i as u8)
    };
    let (mut e_fill, mut e_ring, mut a_fill, mut a_ring, mut ring_for_fill) = (0, 0, 0, 0, 0);
    for (pa, pe) in actual.pixels().zip(expected.pixels()) {
        let (ca, ce) = (class(rgb(pa)), class(rgb(pe)));
        e_fill += (ce == Some(1)) as usize;
        e_ring += (ce == Some(2)) as usize;
        a_fill += (ca == Some(1)) as usize;
        a_ring += (ca == Some(2)) as usize;
        ring_for_fill += (ca == Some(2) && ce == Some(1)) as usize;
    }
    if e_ring == 0 || e_fill == 0 {
        return None;
    }
    if ring_for_fill as f64 > 0.5 * e_fill as f64 {
        return Some((
            Code::OutlineColoursSwapped,
            "The glyph's inside shows the outline colour: the colours of the mix are the wrong \
             way round."
                .to_string(),
            "mix(style.outline_color.rgb, style.fill_color.rgb, fill_alpha) goes from the \
             outline's colour (fill_alpha 0) to the fill's (fill_alpha 1)."
                .to_string(),
        ));
    }
    if (a_ring as f64) < 0.2 * e_ring as f64 && a_fill as f64 >= 0.5 * e_fill as f64 {
        return Some((
            Code::OutlineSwapped,
            format!(
                "There is no outline: {a_ring} pixels show its colour where the reference has \
                 {e_ring}, and the glyph is only as large as its fill. The thresholds look \
                 swapped: alpha comes from the fill's band and the colour from the outline's."
            ),
            "outline_alpha = smoothstep(0.35, 0.40, distance) is the alpha (the outline's outer \
             edge, further out); fill_alpha = smoothstep(0.45, 0.55, distance) chooses the \
             colour inside it."
                .to_string(),
        ));
    }
    None
}

/// Reads coverage of the fill from an image: the blend's line from the background (the
/// reference's top-left pixel, always outside the glyph) to the fill colour, solved per pixel.
struct Coverage {
    background: [f64; 3],
    span: f64,
}

impl Coverage {
    fn new(expected: &RgbaImage) -> Coverage {
        let bg = rgb(expected.get_pixel(0, 0)).map(f64::from);
        let fill = bytes(FILL).map(f64::from);
        let span = (0..3).map(|c| fill[c] - bg[c]).sum::<f64>();
        Coverage {
            background: bg,
            span,
        }
    }

    /// Coverage per pixel, row by row; colours off the line project onto it.
    fn map(&self, image: &RgbaImage) -> CoverMap {
        CoverMap {
            values: image
                .pixels()
                .map(|p| {
                    (0..3)
                        .map(|c| p[c] as f64 - self.background[c])
                        .sum::<f64>()
                        / self.span
                })
                .collect(),
            width: image.width() as usize,
        }
    }
}

/// The band's width in pixels: the partly covered pixels per pixel of edge length. The length
/// is counted as the crossings of the half-coverage level between horizontal and vertical
/// neighbours, times pi/4 (a line of length L crosses L * (|cos| + |sin|) pixel boundaries,
/// 4/pi * L on average over directions). `None` with too little edge to measure.
fn band_px_of(cover: &[f64], width: usize) -> Option<f64> {
    let height = cover.len() / width.max(1);
    let partial = cover
        .iter()
        .filter(|&&c| c > PARTIAL && c < 1.0 - PARTIAL)
        .count() as f64;
    let mut crossings = 0usize;
    for y in 0..height {
        for x in 0..width {
            let here = cover[y * width + x] >= 0.5;
            if x + 1 < width && (cover[y * width + x + 1] >= 0.5) != here {
                crossings += 1;
            }
            if y + 1 < height && (cover[(y + 1) * width + x] >= 0.5) != here {
                crossings += 1;
            }
        }
    }
    let length = crossings as f64 * std::f64::consts::FRAC_PI_4;
    (length >= MIN_EDGE_PX).then(|| partial / length)
}

fn band_px(cover: &CoverMap) -> Option<f64> {
    band_px_of(&cover.values, cover.width)
}

/// Coverage per pixel with the image's width.
struct CoverMap {
    values: Vec<f64>,
    width: usize,
}

impl std::ops::Deref for CoverMap {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values
    }
}

fn rgb(p: &image::Rgba<u8>) -> [u8; 3] {
    [p[0], p[1], p[2]]
}

/// A colour of the framework as the Rgba8Unorm target stores it.
fn bytes(colour: [f32; 4]) -> [u8; 3] {
    [0, 1, 2].map(|c| (colour[c] * 255.0).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    /// A 64x64 image of a disc of radius 20 px with a linear coverage ramp `ramp` px wide,
    /// blended as the Rgba8Unorm target blends; `inverted` swaps inside and outside.
    fn disc(ramp: f64, inverted: bool) -> RgbaImage {
        let bg = [26.0, 26.0, 38.0];
        let fill = bytes(FILL).map(f64::from);
        RgbaImage::from_fn(64, 64, |x, y| {
            let d = 20.0 - (x as f64 + 0.5 - 32.0).hypot(y as f64 + 0.5 - 32.0);
            let mut a = if ramp == 0.0 {
                (d >= 0.0) as u8 as f64
            } else {
                (d / ramp + 0.5).clamp(0.0, 1.0)
            };
            if inverted {
                a = 1.0 - a;
            }
            let c = |i: usize| (bg[i] + a * (fill[i] - bg[i])).round() as u8;
            Rgba([c(0), c(1), c(2), 255])
        })
    }

    fn code(actual: &RgbaImage, expected: &RgbaImage, scaling: Option<Scaling>) -> Option<Code> {
        diagnose(
            true,
            Some("effect=fill scale=0.75"),
            actual,
            expected,
            scaling,
        )
        .map(|d| d.0)
    }

    /// Bands as the course's scenes measured them: `(glyph px, band px, reference px)`.
    fn bands(measured: &[(f64, f64, f64)]) -> Vec<EdgeBands> {
        measured
            .iter()
            .map(|&(glyph_px, actual, expected)| EdgeBands {
                actual,
                expected,
                glyph_px,
            })
            .collect()
    }

    /// The solution's bands on tiny, small, large, huge and rotated.
    const REFERENCE: [(f64, f64); 5] = [
        (24.0, 1.23),
        (96.0, 1.41),
        (384.0, 1.42),
        (1800.0, 1.60),
        (192.0, 1.44),
    ];

    /// The reference's scenes with the student's band at each.
    fn with(student: [f64; 5]) -> Vec<EdgeBands> {
        let rows: Vec<(f64, f64, f64)> = REFERENCE
            .iter()
            .zip(student)
            .map(|(&(g, e), a)| (g, a, e))
            .collect();
        bands(&rows)
    }

    #[test]
    fn the_band_is_measured_in_pixels_across_the_edge() {
        for ramp in [1.5, 3.0, 6.0] {
            let b = measure(true, None, &disc(ramp, false), &disc(1.5, false)).unwrap();
            // The partly covered share of a linear ramp is 1 - 2 * PARTIAL of it.
            let want = ramp * (1.0 - 2.0 * PARTIAL);
            assert!((b.actual - want).abs() < 0.1 * want, "{ramp}: {b:?}");
        }
        let hard = measure(true, None, &disc(0.0, false), &disc(1.5, false)).unwrap();
        assert_eq!(hard.actual, 0.0);
    }

    #[test]
    fn a_fixed_band_grows_and_a_wrong_factor_is_steady() {
        // Measured: smoothstep(0.45, 0.55, distance), fwidth(distance) * 2.0 and
        // fwidth(in.uv.x) * 0.75 (no pixel partly covered on large and huge).
        let fixed = scaling(&with([0.21, 1.03, 3.96, 15.99, 1.86])).unwrap();
        assert!(matches!(fixed, Scaling::Grows { .. }), "{fixed:?}");
        let wide = scaling(&with([2.49, 3.82, 3.89, 4.14, 3.87])).unwrap();
        let Scaling::Steady { factor, px, glyph } = wide else {
            panic!("{wide:?}")
        };
        assert!((factor - 2.54).abs() < 0.01, "{factor}");
        assert_eq!((px, glyph), ((2.49, 4.14), (24.0, 1800.0)));
        let uv = scaling(&with([0.106, 0.172, 0.0, 0.0, 0.158])).unwrap();
        let Scaling::Steady { factor, glyph, .. } = uv else {
            panic!("{uv:?}")
        };
        assert!((factor - 0.105).abs() < 0.01, "{factor}");
        assert_eq!(glyph, (24.0, 192.0));
        assert_eq!(scaling(&with([0.0; 5])), Some(Scaling::Hard));
        // One size, or sizes too alike, cannot tell.
        assert_eq!(scaling(&bands(&[(96.0, 3.8, 1.4)])), None);
        assert_eq!(
            scaling(&bands(&[(96.0, 3.8, 1.4), (150.0, 3.8, 1.4)])),
            None
        );
    }

    #[test]
    fn each_mistake_gets_its_code() {
        let reference = disc(1.5, false);
        let grows = scaling(&with([0.21, 1.03, 3.96, 15.99, 1.86]));
        let narrow = scaling(&with([0.106, 0.172, 0.0, 0.0, 0.158]));
        let wide = scaling(&with([2.49, 3.82, 3.89, 4.14, 3.87]));
        assert_eq!(
            code(&disc(0.0, false), &reference, None),
            Some(Code::HardEdge)
        );
        let hard = scaling(&with([0.0; 5]));
        assert_eq!(
            code(&disc(0.0, false), &reference, hard),
            Some(Code::HardEdge)
        );
        // No pixel partly covered, where other sizes show a narrow band from the pixels.
        assert_eq!(
            code(&disc(0.0, false), &reference, narrow),
            Some(Code::BandFactor)
        );
        assert_eq!(
            code(&disc(6.0, false), &reference, grows),
            Some(Code::FixedBand)
        );
        assert_eq!(
            code(&disc(0.5, false), &reference, grows),
            Some(Code::FixedBand)
        );
        assert_eq!(
            code(&disc(6.0, false), &reference, wide),
            Some(Code::BandFactor)
        );
        assert_eq!(
            code(&disc(0.5, false), &reference, narrow),
            Some(Code::BandFactor)
        );
        assert_eq!(
            code(&disc(6.0, false), &reference, None),
            Some(Code::BandWidth)
        );
        assert_eq!(
            code(&disc(1.5, true), &reference, wide),
            Some(Code::EdgeInverted)
        );
        assert_eq!(code(&disc(1.2, false), &reference, wide), None);
        let background = RgbaImage::from_pixel(64, 64, Rgba([26, 26, 38, 255]));
        assert_eq!(
            code(&background, &reference, None),
            Some(Code::NothingDrawn)
        );
    }

    #[test]
    fn the_message_names_the_width_the_size_and_how_it_scales() {
        let diagnosis = |scaling| {
            diagnose(
                true,
                Some("scale=7.03125"),
                &disc(14.0, false),
                &disc(1.5, false),
                scaling,
            )
            .unwrap()
        };
        let (_, why, hint) = diagnosis(scaling(&with([0.21, 1.03, 3.96, 15.99, 1.86])));
        assert!(why.contains("px wide at 450 px across"), "{why}");
        assert!(why.contains("grows with the glyph"), "{why}");
        assert!(
            why.contains("0.2 times the reference's at 24 px across"),
            "{why}"
        );
        assert!(hint.contains("fwidth"), "{hint}");
        // A fixed smoothstep's thresholds are named only from the source (`sdf_clues`).
        assert!(!hint.contains("0.45"), "{hint}");
        let (_, why, hint) = diagnosis(scaling(&with([2.49, 3.82, 3.89, 4.14, 3.87])));
        assert!(why.contains("measured in pixels"), "{why}");
        assert!(why.contains("2.5 times the reference's width"), "{why}");
        assert!(!why.contains("grows"), "{why}");
        assert!(
            hint.contains("divide the factor that multiplies fwidth by 2.5"),
            "{hint}"
        );
        assert!(!hint.contains("0.45"), "{hint}");
    }

    #[test]
    fn exercises_without_the_family_and_the_outline_have_no_band() {
        let (a, e) = (disc(6.0, false), disc(1.5, false));
        assert!(measure(false, None, &a, &e).is_none());
        assert!(measure(true, Some("effect=outline"), &a, &e).is_none());
        assert!(diagnose(false, None, &a, &e, None).is_none());
    }
}
