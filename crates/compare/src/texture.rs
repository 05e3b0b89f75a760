//! Diagnoses that only the textured exercises have (Exercise 4): which texture mistake explains a
//! failing image.
//!
//! Everything is measured inside the reference's quad (its bounding box against the background),
//! in the order a student's mistakes hide one another: a quad of one colour (the texture is not
//! sampled or holds nothing), half a quad, a quad of another size, greys through the sRGB transfer
//! (the texture's format), blurred or sharp edges (the sampler's filter), rows shifted
//! progressively (the upload's row length), the wrong number of cells (cell size, UVs, address
//! mode), and the picture upside down (the UVs' v).
//!
//! One ambiguity is inherent: the course's checkerboard has 8x8 cells, so flipped upside down (or
//! left to right) it is the same picture as with its colours swapped. `v_flipped` says so, and
//! the checkerboard's own check (`compare/facts.rs`) tells the two apart by the bytes.

use super::colour::{linear_to_srgb, srgb_to_linear};
use super::{close, rgb};
use image::RgbaImage;
use kata_diagnosis::Diagnosis as Code;

/// A diagnosis: its code, what it means, and what to try.
pub type Diagnosis = (Code, String, String);

/// Levels from the background for a pixel to count as part of a quad. Small on purpose: the
/// course's dark cells (80) are only 9 levels from its background ((0.1, 0.1, 0.1) linear is 89
/// on the sRGB target).
const QUAD_LEVELS: u8 = 4;

/// Levels within which a pixel counts as one of the checkerboard's two greys.
const GREY_LEVELS: u8 = 3;

/// Share of the quad's pixels between the two greys above which edges count as blurred, and
/// below which they count as sharp. Measured on lavapipe: Nearest 0%; Linear 8.3% on the course's
/// quad at 768x576 (magnified 1.5x by 1.125x), 4.9% on the enlarged bonus quad at 512x384.
const BLURRED: f64 = 0.02;
const SHARP: f64 = 0.005;

/// The texture mistake that explains `actual`, if the exercise's course file switches the
/// `texture` diagnoses on (`applies`) and one does.
pub fn diagnose(applies: bool, actual: &RgbaImage, expected: &RgbaImage) -> Option<Diagnosis> {
    if !applies || actual.dimensions() != expected.dimensions() {
        return None;
    }
    let bg = rgb3(expected, 0, 0);
    let quad = Rect::drawn(expected, bg)?;
    if quad.width() < 16 || quad.height() < 16 {
        return None;
    }
    if let Some(d) = one_colour(actual, &quad, bg) {
        return Some(d);
    }
    if let Some(d) = half_quad(actual, &quad, bg) {
        return Some(d);
    }
    if let Some(d) = other_size(actual, &quad, bg) {
        return Some(d);
    }
    let wanted = Greys::measure(expected, &quad)?;
    let got = Greys::measure(actual, &quad)?;
    if let Some(d) = transfer(&got, &wanted) {
        return Some(d);
    }
    if let Some(d) = filter(&got, &wanted) {
        return Some(d);
    }
    let a = Cells::classify(actual, &quad, &got);
    let e = Cells::classify(expected, &quad, &wanted);
    if let Some(d) = sheared(&a, &e) {
        return Some(d);
    }
    if let Some(d) = cell_count(&a, &e) {
        return Some(d);
    }
    flipped(&a, &e)
}

fn rgb3(image: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = image.get_pixel(x, y);
    [p[0], p[1], p[2]]
}

/// A rectangle of pixels, `x1` and `y1` exclusive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Rect {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

impl Rect {
    /// The bounding box of the pixels that differ from the background.
    fn drawn(image: &RgbaImage, bg: [u8; 3]) -> Option<Rect> {
        let mut r: Option<Rect> = None;
        for (x, y, p) in image.enumerate_pixels() {
            if close([p[0], p[1], p[2]], bg, QUAD_LEVELS) {
                continue;
            }
            let b = r.get_or_insert(Rect {
                x0: x,
                y0: y,
                x1: x + 1,
                y1: y + 1,
            });
            b.x0 = b.x0.min(x);
            b.y0 = b.y0.min(y);
            b.x1 = b.x1.max(x + 1);
            b.y1 = b.y1.max(y + 1);
        }
        r
    }

    fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    fn height(&self) -> u32 {
        self.y1 - self.y0
    }

    fn area(&self) -> usize {
        self.width() as usize * self.height() as usize
    }

    fn pixels(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        (self.y0..self.y1).flat_map(move |y| (self.x0..self.x1).map(move |x| (x, y)))
    }

    /// In clip space, as the course's VERTICES are written.
    fn clip(&self, width: u32, height: u32) -> String {
        let cx = |px: u32| px as f64 / width as f64 * 2.0 - 1.0;
        let cy = |py: u32| 1.0 - py as f64 / height as f64 * 2.0;
        format!(
            "x from {:.2} to {:.2} and y from {:.2} to {:.2}",
            cx(self.x0),
            cx(self.x1),
            cy(self.y1),
            cy(self.y0)
        )
    }
}

/// The quad is one colour: the texture is not sampled, or holds nothing.
fn one_colour(actual: &RgbaImage, quad: &Rect, bg: [u8; 3]) -> Option<Diagnosis> {
    let centre = *actual.get_pixel((quad.x0 + quad.x1) / 2, (quad.y0 + quad.y1) / 2);
    let c = [centre[0], centre[1], centre[2]];
    if close(c, bg, QUAD_LEVELS) {
        return None;
    }
    let same = quad
        .pixels()
        .filter(|&(x, y)| close(rgb3(actual, x, y), c, 2))
        .count();
    if (same as f64) < 0.99 * quad.area() as f64 {
        return None;
    }
    if centre.0 == [0, 0, 0, 0] {
        return Some((
            Code::TextureEmpty,
            "The quad is transparent black, rgba(0, 0, 0, 0): what a texture holds before \
             anything is written to it. The checkerboard's bytes never reached the texture."
                .to_string(),
            "After creating the texture, upload tex_data with gpu.queue.write_texture (the \
             texture, mip level 0, origin ZERO; bytes_per_row Some(4 * 256), rows_per_image \
             Some(256); the full 256x256 extent), and bind a view of that same texture."
                .to_string(),
        ));
    }
    Some((
        Code::TextureNotSampled,
        format!(
            "The quad is one colour, {}, where the reference shows the checkerboard: the \
             fragment shader does not sample the texture, or samples it at one point for every \
             pixel.",
            rgb(centre)
        ),
        "fs_main returns textureSample(t_texture, s_sampler, in.uv); vs_main passes the UV on \
         (out.uv = in.uv), and the vertex layout has uv at offset 12 as Float32x2 for \
         @location(1), with VERTICES' UVs from (0, 0) to (1, 1)."
            .to_string(),
    ))
}

/// Only one of the quad's two triangles was drawn.
fn half_quad(actual: &RgbaImage, quad: &Rect, bg: [u8; 3]) -> Option<Diagnosis> {
    // Drawn share of each half of the quad, for both diagonals: [top-left, bottom-right] of the
    // course's split (top-right to bottom-left), [top-right, bottom-left] of the other.
    let mut halves = [[(0usize, 0usize); 2]; 2];
    for (x, y) in quad.pixels() {
        let u = (x - quad.x0) as f64 + 0.5;
        let v = (y - quad.y0) as f64 + 0.5;
        let (w, h) = (quad.width() as f64, quad.height() as f64);
        let drawn = !close(rgb3(actual, x, y), bg, QUAD_LEVELS) as usize;
        let course = (u / w + v / h > 1.0) as usize;
        let other = (u / w < v / h) as usize;
        for (split, half) in [(0, course), (1, other)] {
            halves[split][half].0 += drawn;
            halves[split][half].1 += 1;
        }
    }
    let names = [["top-left", "bottom-right"], ["top-right", "bottom-left"]];
    for (split, pair) in halves.iter().enumerate() {
        let share = |(d, n): (usize, usize)| d as f64 / n.max(1) as f64;
        for (there, gone) in [(0, 1), (1, 0)] {
            if share(pair[there]) > 0.97 && share(pair[gone]) < 0.03 {
                return Some((
                    Code::MissingTriangle,
                    format!(
                        "Only half the quad reached the target: its {} triangle is there, the {} \
                         one is missing.",
                        names[split][there], names[split][gone]
                    ),
                    "A quad is two triangles: draw(0..6, 0..1) draws all six vertices. Both \
                     triangles must be counter-clockwise, as the course lists them (top-left, \
                     bottom-left, top-right; top-right, bottom-left, bottom-right), or \
                     cull_mode Back drops the other one."
                        .to_string(),
                ));
            }
        }
    }
    None
}

/// The quad is drawn at another place or size than the reference's.
fn other_size(actual: &RgbaImage, quad: &Rect, bg: [u8; 3]) -> Option<Diagnosis> {
    let drawn = Rect::drawn(actual, bg)?;
    let off = [
        drawn.x0.abs_diff(quad.x0),
        drawn.x1.abs_diff(quad.x1),
        drawn.y0.abs_diff(quad.y0),
        drawn.y1.abs_diff(quad.y1),
    ];
    if off.iter().all(|&d| d <= 2) {
        return None;
    }
    let (w, h) = actual.dimensions();
    Some((
        Code::WrongQuadSize,
        format!(
            "Your quad covers {} in clip space; the reference's covers {}.",
            drawn.clip(w, h),
            quad.clip(w, h)
        ),
        "The course's quad spans -0.5 to 0.5 in x and y (the linear-filter bonus scene enlarges \
         it to -0.9 to 0.9): check VERTICES' positions, and that vs_main passes them through as \
         vec4f(in.position, 1.0)."
            .to_string(),
    ))
}

/// The quad's two greys and how many of its pixels lie between them.
#[derive(Debug, Clone, Copy)]
struct Greys {
    dark: u8,
    light: u8,
    /// Share of the quad's pixels near neither grey.
    between: f64,
}

impl Greys {
    /// The two commonest levels of the quad (red channel), when the quad is grey.
    fn measure(image: &RgbaImage, quad: &Rect) -> Option<Greys> {
        let mut histogram = [0usize; 256];
        let mut coloured = 0usize;
        for (x, y) in quad.pixels() {
            let [r, g, b] = rgb3(image, x, y);
            if r.abs_diff(g) > 2 || g.abs_diff(b) > 2 {
                coloured += 1;
            }
            histogram[r as usize] += 1;
        }
        if coloured as f64 > 0.01 * quad.area() as f64 {
            return None;
        }
        let first = (0..256usize).max_by_key(|&v| histogram[v])?;
        let second = (0..256usize)
            .filter(|&v| v.abs_diff(first) > 8)
            .max_by_key(|&v| histogram[v])?;
        if histogram[second] == 0 {
            return None;
        }
        let (dark, light) = (first.min(second) as u8, first.max(second) as u8);
        let near = |v: usize| {
            (v as u8).abs_diff(dark) <= GREY_LEVELS || (v as u8).abs_diff(light) <= GREY_LEVELS
        };
        let between: usize = (0..256).filter(|&v| !near(v)).map(|v| histogram[v]).sum();
        Some(Greys {
            dark,
            light,
            between: between as f64 / quad.area() as f64,
        })
    }

    /// The level halfway between the greys: above it a pixel is light.
    fn middle(&self) -> u8 {
        ((self.dark as u16 + self.light as u16) / 2) as u8
    }
}

/// An 8-bit level through a transfer function of 0..1 values.
fn through(level: u8, f: fn(f64) -> f64) -> u8 {
    (f(level as f64 / 255.0) * 255.0).round().clamp(0.0, 255.0) as u8
}

/// The greys are the reference's through the sRGB transfer: the texture's format.
fn transfer(got: &Greys, wanted: &Greys) -> Option<Diagnosis> {
    let moved = got.dark.abs_diff(wanted.dark) > 6 || got.light.abs_diff(wanted.light) > 6;
    if !moved {
        return None;
    }
    let matches = |f: fn(f64) -> f64, tolerance: u8| {
        got.dark.abs_diff(through(wanted.dark, f)) <= tolerance
            && got.light.abs_diff(through(wanted.light, f)) <= tolerance
    };
    if matches(linear_to_srgb, 6) {
        return Some((
            Code::SrgbEncodedTwice,
            format!(
                "The quad's greys are {} and {} where the reference's are {} and {}: the \
                 reference's through the sRGB encoding once more ({} is stored as {}). The GPU \
                 did not decode the texture's sRGB bytes before the sRGB target encoded them: \
                 the texture is not an sRGB format.",
                got.light,
                got.dark,
                wanted.light,
                wanted.dark,
                wanted.dark,
                through(wanted.dark, linear_to_srgb)
            ),
            "Create the texture with format: wgpu::TextureFormat::Rgba8UnormSrgb, as the course \
             does, and return the sampled colour unchanged (no pow(c, 1.0 / 2.2) in fs_main)."
                .to_string(),
        ));
    }
    // A wider tolerance this way: pow(c, 2.2), the usual hand-written decoding, lands at 13
    // where the exact sRGB curve gives 20.
    if matches(srgb_to_linear, 10) {
        return Some((
            Code::SrgbDecoded,
            format!(
                "The quad's greys are {} and {} where the reference's are {} and {}: the \
                 reference's through the sRGB decoding once more ({} became {}). Sampling an \
                 Rgba8UnormSrgb texture already decodes its bytes to linear light, and the sRGB \
                 target encodes them again.",
                got.light, got.dark, wanted.light, wanted.dark, wanted.dark, got.dark
            ),
            "Return textureSample's colour unchanged: no pow(c, 2.2) or other linearising in \
             fs_main, and the checkerboard's bytes as they are (255 and 80)."
                .to_string(),
        ));
    }
    Some((
        Code::TextureLevels,
        format!(
            "The quad's greys are {} and {} where the reference's are {} and {}.",
            got.light, got.dark, wanted.light, wanted.dark
        ),
        "make_checkerboard writes 255 and 80 (the checkerboard check says whether its bytes are \
         right); the texture is Rgba8UnormSrgb and fs_main returns the sampled colour unchanged."
            .to_string(),
    ))
}

/// Blurred edges where the reference's are sharp, or the other way round: the sampler's filter.
fn filter(got: &Greys, wanted: &Greys) -> Option<Diagnosis> {
    if wanted.between < SHARP && got.between > BLURRED {
        return Some((
            Code::WrongFilter,
            format!(
                "The cell edges are blurred: {:.1}% of the quad's pixels lie between the two \
                 greys, where the reference has {:.1}%. A Linear sampler blends neighbouring \
                 texels when the texture is magnified.",
                got.between * 100.0,
                wanted.between * 100.0
            ),
            "The course's sampler uses mag_filter: wgpu::FilterMode::Nearest and min_filter: \
             wgpu::FilterMode::Nearest (\"crisp pixels for checkerboard\")."
                .to_string(),
        ));
    }
    if wanted.between > BLURRED && got.between < SHARP {
        return Some((
            Code::WrongFilter,
            format!(
                "The cell edges are sharp: {:.1}% of the quad's pixels lie between the two greys, \
                 where the reference's Linear filtering blurs {:.1}% of them.",
                got.between * 100.0,
                wanted.between * 100.0
            ),
            "This bonus scene (frame.variant == Some(\"linear-filter\")) samples with \
             mag_filter and min_filter wgpu::FilterMode::Linear."
                .to_string(),
        ));
    }
    None
}

/// The quad as light (true) and dark (false) pixels, row by row.
struct Cells {
    width: usize,
    height: usize,
    light: Vec<bool>,
}

impl Cells {
    fn classify(image: &RgbaImage, quad: &Rect, greys: &Greys) -> Cells {
        let middle = greys.middle();
        Cells {
            width: quad.width() as usize,
            height: quad.height() as usize,
            light: quad
                .pixels()
                .map(|(x, y)| image.get_pixel(x, y)[0] > middle)
                .collect(),
        }
    }

    fn at(&self, x: usize, y: usize) -> bool {
        self.light[y * self.width + x]
    }

    /// Of the edges between horizontal neighbours, the share that continue straight down into
    /// the next row: nearly all for a checkerboard, few when its rows are shifted.
    fn vertical_edges(&self) -> (usize, f64) {
        let (mut edges, mut continued) = (0usize, 0usize);
        for y in 0..self.height - 1 {
            for x in 0..self.width - 1 {
                if self.at(x, y) != self.at(x + 1, y) {
                    edges += 1;
                    continued += (self.at(x, y + 1) != self.at(x + 1, y + 1)) as usize;
                }
            }
        }
        (edges, continued as f64 / edges.max(1) as f64)
    }

    /// The shift (pixels, to the right) that best maps row `y` onto row `y + 1`, with its share
    /// of mismatched pixels.
    fn row_shift(&self, y: usize) -> (i64, f64) {
        let w = self.width as i64;
        let reach = (w / 4).max(1);
        (-reach..=reach)
            .map(|d| {
                let (mut n, mut bad) = (0usize, 0usize);
                for x in 0..w {
                    let from = x - d;
                    if (0..w).contains(&from) {
                        n += 1;
                        bad += (self.at(from as usize, y) != self.at(x as usize, y + 1)) as usize;
                    }
                }
                (d, bad as f64 / n.max(1) as f64)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.abs().cmp(&b.0.abs())))
            .unwrap_or((0, 1.0))
    }

    /// Runs of one grey along the middle row and down the middle column.
    fn runs(&self) -> (usize, usize) {
        let count = |values: Vec<bool>| 1 + values.windows(2).filter(|w| w[0] != w[1]).count();
        let row = (0..self.width)
            .map(|x| self.at(x, self.height / 2))
            .collect();
        let column = (0..self.height)
            .map(|y| self.at(self.width / 2, y))
            .collect();
        (count(row), count(column))
    }
}

/// The texture's rows are shifted progressively: the upload read them at the wrong stride.
fn sheared(a: &Cells, e: &Cells) -> Option<Diagnosis> {
    let (edges, straight) = a.vertical_edges();
    let (_, wanted) = e.vertical_edges();
    if wanted < 0.9 || straight > 0.6 || edges < a.height {
        return None;
    }
    let mut shifts: Vec<i64> = (0..a.height - 1)
        .map(|y| a.row_shift(y))
        .filter(|&(d, bad)| d != 0 && bad < 0.05)
        .map(|(d, _)| d)
        .collect();
    shifts.sort_unstable();
    let drift = shifts
        .get(shifts.len() / 2)
        .map(|d| {
            format!(
                " (each row is shifted about {} pixels to the {} of the one above)",
                d.abs(),
                if *d > 0 { "right" } else { "left" }
            )
        })
        .unwrap_or_default();
    Some((
        Code::TextureSheared,
        format!(
            "The checkerboard is sheared: its cell edges run diagonally{drift}, where the \
             reference's are vertical. Each of the texture's rows was read from the wrong place \
             in the data: the upload's bytes_per_row is not the length of the data's rows."
        ),
        "bytes_per_row is the length of one row of tex_data in bytes: 4 * the width \
         make_checkerboard was called with (4 * 256 = 1024). The data, the texture and the copy's \
         extent must all be 256 wide."
            .to_string(),
    ))
}

/// Another number of cells than the reference's: the cell size, the UVs or the address mode.
fn cell_count(a: &Cells, e: &Cells) -> Option<Diagnosis> {
    let (across, down) = a.runs();
    let (want_across, want_down) = e.runs();
    if (across, down) == (want_across, want_down) {
        return None;
    }
    // UVs from 0 to 3 with ClampToEdge: the texture once in the first third, then its edge
    // texels stretched over the rest.
    let row = a.height / 2;
    let third = a.width / 3 + 2;
    let clamped = want_across > 8
        && (third..a.width).all(|x| a.at(x, row) == a.at(third, row))
        && (0..third)
            .filter(|&x| a.at(x, row) != a.at(x + 1, row))
            .count()
            >= 3;
    if clamped {
        return Some((
            Code::NotRepeated,
            format!(
                "The texture appears once, in the first third of the quad, and its edge texels are \
                 stretched over the rest: the UVs go past 1 but the sampler clamps them \
                 (ClampToEdge, its default). The reference tiles it: {want_across} cells across."
            ),
            "In this bonus scene (frame.variant == Some(\"repeat\")) the sampler needs \
             address_mode_u and address_mode_v wgpu::AddressMode::Repeat, with the UVs from 0 \
             to 3."
                .to_string(),
        ));
    }
    if want_across > 8 {
        if let Some(mirrored) = mirror_repeated(a, e) {
            return Some(mirrored);
        }
    }
    let cause = if want_across > 8 {
        "This bonus scene (frame.variant == Some(\"repeat\")) shows the texture three times \
         across and down: UVs from 0 to 3 with the Repeat address mode."
    } else {
        "make_checkerboard(256, 256, 32) gives 8x8 cells of 32 pixels (the checkerboard check \
         says whether its bytes are right), and the course's UVs go from 0 to 1 across the quad."
    };
    Some((
        Code::WrongCellCount,
        format!(
            "The quad shows {across} cells across and {down} down where the reference shows \
             {want_across} and {want_down}."
        ),
        cause.to_string(),
    ))
}

/// The tiles of the repeating scene alternate mirrored (AddressMode::MirrorRepeat): at each
/// seam two cells of one grey meet, so the count alone said "22 cells where the reference
/// shows 24" and sent the student to the UVs (student trial). Every odd tile, across and down,
/// is compared with the reference's tile mirrored; the quad is three tiles each way, as the
/// clamp check above assumes.
fn mirror_repeated(a: &Cells, e: &Cells) -> Option<Diagnosis> {
    if (a.width, a.height) != (e.width, e.height) || a.width < 6 || a.height < 6 {
        return None;
    }
    // Tile t spans [t * size / 3, (t + 1) * size / 3): a quad 256 wide has tiles of 85.3
    // pixels, and mirroring within each tile's own span keeps the seams where the GPU has them.
    let mirror = |v: usize, size: usize| {
        let t = (0..3).rev().find(|t| t * size / 3 <= v).unwrap_or(0);
        let (start, end) = (t * size / 3, (t + 1) * size / 3);
        if t == 1 {
            start + (end - 1 - v)
        } else {
            v
        }
    };
    let (mut same, mut n) = (0usize, 0usize);
    for y in 0..a.height {
        for x in 0..a.width {
            n += 1;
            same += (a.at(x, y) == e.at(mirror(x, a.width), mirror(y, a.height))) as usize;
        }
    }
    if (same as f64) < 0.95 * n as f64 {
        return None;
    }
    Some((
        Code::MirrorRepeated,
        "Every other tile is the reference's tile mirrored: the sampler mirrors the texture \
         past the edge (AddressMode::MirrorRepeat), so two cells of one grey meet at each \
         seam, where the reference repeats it."
            .to_string(),
        "Use wgpu::AddressMode::Repeat, not MirrorRepeat, for address_mode_u and \
         address_mode_v."
            .to_string(),
    ))
}

/// The quad is the reference's upside down (with 8x8 cells: also its colours swapped).
fn flipped(a: &Cells, e: &Cells) -> Option<Diagnosis> {
    let n = a.light.len() as f64;
    let direct = a.light.iter().zip(&e.light).filter(|(x, y)| x == y).count() as f64 / n;
    let upside_down = (0..a.height)
        .flat_map(|y| (0..a.width).map(move |x| (x, y)))
        .filter(|&(x, y)| a.at(x, y) == e.at(x, e.height - 1 - y))
        .count() as f64
        / n;
    if upside_down < 0.97 || direct > 0.9 {
        return None;
    }
    Some((
        Code::VFlipped,
        "The quad shows the reference upside down: light cells where the dark ones belong. (With \
         8x8 cells a checkerboard flipped upside down, or left to right, is the same picture as \
         one with its colours swapped.) If the checkerboard check passes, the texture \
         coordinates are flipped: in wgpu UV (0, 0) is the texture's top-left and v grows \
         downward, the opposite of OpenGL."
            .to_string(),
        "The course's VERTICES: top-left uv (0, 0), top-right (1, 0), bottom-left (0, 1), \
         bottom-right (1, 1). If the checkerboard check fails as well, fix make_checkerboard \
         first: 255 where (x / cell_size + y / cell_size) is even."
            .to_string(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::Rgba;

    const BG: [u8; 4] = [89, 89, 89, 255];

    /// A 128x128 target with a 64x64 quad of 8x8 cells (8 pixels each), `light` and `dark`.
    fn board(f: impl Fn(u32, u32) -> [u8; 4]) -> RgbaImage {
        RgbaImage::from_fn(128, 128, |x, y| {
            if (32..96).contains(&x) && (32..96).contains(&y) {
                Rgba(f(x - 32, y - 32))
            } else {
                Rgba(BG)
            }
        })
    }

    fn checker(light: u8, dark: u8) -> impl Fn(u32, u32) -> [u8; 4] {
        move |u, v| {
            let g = if (u / 8 + v / 8).is_multiple_of(2) {
                light
            } else {
                dark
            };
            [g, g, g, 255]
        }
    }

    fn code(actual: &RgbaImage, expected: &RgbaImage) -> Option<Code> {
        diagnose(true, actual, expected).map(|d| d.0)
    }

    #[test]
    fn exercises_without_the_family_get_no_texture_diagnosis() {
        let expected = board(checker(255, 80));
        assert_eq!(diagnose(false, &board(|_, _| [255; 4]), &expected), None);
    }

    #[test]
    fn one_colour_half_and_size_mistakes_are_named() {
        let expected = board(checker(255, 80));
        assert_eq!(
            code(&board(|_, _| [255; 4]), &expected),
            Some(Code::TextureNotSampled)
        );
        assert_eq!(
            code(&board(|_, _| [0; 4]), &expected),
            Some(Code::TextureEmpty)
        );
        let half = board(|u, v| {
            if u + v <= 63 {
                checker(255, 80)(u, v)
            } else {
                BG
            }
        });
        assert_eq!(code(&half, &expected), Some(Code::MissingTriangle));
        let small = RgbaImage::from_fn(128, 128, |x, y| {
            if (40..88).contains(&x) && (40..88).contains(&y) {
                Rgba(checker(255, 80)(x - 40, y - 40))
            } else {
                Rgba(BG)
            }
        });
        let d = diagnose(true, &small, &expected).unwrap();
        assert_eq!(d.0, Code::WrongQuadSize);
        assert!(d.1.contains("x from -0.38 to 0.38"), "{}", d.1);
    }

    #[test]
    fn greys_through_the_srgb_transfer_are_named() {
        let expected = board(checker(255, 80));
        assert_eq!(through(80, linear_to_srgb), 152);
        assert_eq!(through(80, srgb_to_linear), 20);
        assert_eq!(
            code(&board(checker(255, 152)), &expected),
            Some(Code::SrgbEncodedTwice)
        );
        assert_eq!(
            code(&board(checker(255, 20)), &expected),
            Some(Code::SrgbDecoded)
        );
        assert_eq!(
            code(&board(checker(200, 80)), &expected),
            Some(Code::TextureLevels)
        );
    }

    #[test]
    fn blur_shear_cells_and_flips_are_named() {
        let expected = board(checker(255, 80));
        // Edges blurred: a column of mid-grey on every vertical edge.
        let blurred = board(|u, v| {
            if u.is_multiple_of(8) && u > 0 {
                [160, 160, 160, 255]
            } else {
                checker(255, 80)(u, v)
            }
        });
        assert_eq!(code(&blurred, &expected), Some(Code::WrongFilter));
        let sheared = board(|u, v| checker(255, 80)((u + 3 * v) % 64, v));
        let d = diagnose(true, &sheared, &expected).unwrap();
        assert_eq!(d.0, Code::TextureSheared);
        assert!(d.1.contains("shifted about 3 pixels"), "{}", d.1);
        let small_cells = board(|u, v| checker(255, 80)(u * 2, v * 2));
        assert_eq!(code(&small_cells, &expected), Some(Code::WrongCellCount));
        let upside_down = board(|u, v| checker(255, 80)(u, 63 - v));
        assert_eq!(code(&upside_down, &expected), Some(Code::VFlipped));
        assert_eq!(code(&expected, &expected), None);
    }
}
