//! Exercise 7's measures and diagnoses: the glyph's coverage read back from the image, the
//! anti-aliasing band's width in pixels, and the mistakes of section 17 (the edge inverted, a
//! hard `step` edge, a band that does not follow the scale, the outline's thresholds swapped).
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
/// (`applies`), if one does.
pub fn diagnose(
    applies: bool,
    variant: Option<&str>,
    actual: &RgbaImage,
    expected: &RgbaImage,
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
            band(&bands)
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

/// A band without partly covered pixels, or one that does not follow the glyph's size.
fn band(bands: &EdgeBands) -> Option<Diagnosis> {
    let EdgeBands {
        actual,
        expected,
        glyph_px,
    } = *bands;
    if actual < HARD_EDGE_PX && expected >= 5.0 * HARD_EDGE_PX {
        return Some((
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
        ));
    }
    if bands.holds() {
        return None;
    }
    let how = if actual > expected {
        "a fixed band of distances grows with the glyph on screen, so large text looks blurred"
    } else {
        "a band narrower than a pixel leaves the edge aliased, as with no band at all"
    };
    Some((
        Code::FixedBand,
        format!(
            "Your edge is {actual:.1} px wide at {glyph_px:.0} px across, the reference's \
             {expected:.1} px: {how}. The band must be measured in pixels, not in distance."
        ),
        "Scale the band with fwidth: aa_width = fwidth(distance) * 0.75 and \
         smoothstep(0.5 - aa_width, 0.5 + aa_width, distance), instead of the fixed (0.45, 0.55), \
         so it stays about 1.5 px wide from 24 to 1800 px."
            .to_string(),
    ))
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

    fn code(actual: &RgbaImage, expected: &RgbaImage) -> Option<Code> {
        diagnose(true, Some("effect=fill scale=0.75"), actual, expected).map(|d| d.0)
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
    fn each_mistake_gets_its_code() {
        let reference = disc(1.5, false);
        assert_eq!(code(&disc(0.0, false), &reference), Some(Code::HardEdge));
        assert_eq!(code(&disc(6.0, false), &reference), Some(Code::FixedBand));
        assert_eq!(code(&disc(0.5, false), &reference), Some(Code::FixedBand));
        assert_eq!(code(&disc(1.5, true), &reference), Some(Code::EdgeInverted));
        assert_eq!(code(&disc(1.2, false), &reference), None);
        let background = RgbaImage::from_pixel(64, 64, Rgba([26, 26, 38, 255]));
        assert_eq!(code(&background, &reference), Some(Code::NothingDrawn));
    }

    #[test]
    fn the_message_names_the_width_and_the_size() {
        let (_, why, hint) = diagnose(
            true,
            Some("scale=7.03125"),
            &disc(14.0, false),
            &disc(1.5, false),
        )
        .unwrap();
        assert!(why.contains("px wide at 450 px across"), "{why}");
        assert!(why.contains("grows with the glyph"), "{why}");
        assert!(hint.contains("fwidth"), "{hint}");
    }

    #[test]
    fn exercises_without_the_family_and_the_outline_have_no_band() {
        let (a, e) = (disc(6.0, false), disc(1.5, false));
        assert!(measure(false, None, &a, &e).is_none());
        assert!(measure(true, Some("effect=outline"), &a, &e).is_none());
        assert!(diagnose(false, None, &a, &e).is_none());
    }
}
