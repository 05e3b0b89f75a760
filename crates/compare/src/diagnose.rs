//! Explaining a failing image: measurements that name the likely mistake (channels swapped,
//! mirrored, nothing drawn, static over time) so that feedback says more than a score.

use image::RgbaImage;

/// A reordering of the R, G and B channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Permutation(pub [usize; 3]);

/// The five non-identity channel orders.
pub const PERMUTATIONS: [Permutation; 5] = [
    Permutation([2, 1, 0]),
    Permutation([1, 0, 2]),
    Permutation([0, 2, 1]),
    Permutation([1, 2, 0]),
    Permutation([2, 0, 1]),
];

impl Permutation {
    /// Applies the permutation to a pixel: output channel `c` takes input channel `self.0[c]`.
    pub fn apply(self, p: [u8; 3]) -> [u8; 3] {
        [p[self.0[0]], p[self.0[1]], p[self.0[2]]]
    }

    /// In words, e.g. "the red and blue channels are swapped".
    pub fn describe(self) -> String {
        const NAMES: [&str; 3] = ["red", "green", "blue"];
        let moved: Vec<usize> = (0..3).filter(|&c| self.0[c] != c).collect();
        if moved.len() == 2 {
            format!(
                "the {} and {} channels are swapped",
                NAMES[moved[0]], NAMES[moved[1]]
            )
        } else {
            format!(
                "the channels are rotated: red shows {}, green shows {}, blue shows {}",
                NAMES[self.0[0]], NAMES[self.0[1]], NAMES[self.0[2]]
            )
        }
    }

    /// The image with its channels reordered.
    pub fn apply_image(self, image: &RgbaImage) -> RgbaImage {
        let mut out = image.clone();
        for p in out.pixels_mut() {
            let [r, g, b] = self.apply([p[0], p[1], p[2]]);
            p.0 = [r, g, b, p[3]];
        }
        out
    }
}

/// The permutation that turns `actual` into `expected` within `tolerance`, if one does and the
/// colour is not grey (where every permutation would).
pub fn channel_permutation(
    actual: [u8; 3],
    expected: [u8; 3],
    tolerance: u8,
) -> Option<Permutation> {
    PERMUTATIONS.into_iter().find(|p| {
        super::close(p.apply(actual), expected, tolerance)
            && !super::close(actual, expected, tolerance)
    })
}

/// Pixels that differ from the background by more than a few levels: "what was drawn".
pub struct Mask {
    width: u32,
    height: u32,
    bits: Vec<bool>,
}

/// Levels a pixel must differ from the background by to count as drawn.
const DRAWN_LEVELS: u8 = 8;

impl Mask {
    /// The drawn pixels of `image` against `background`.
    pub fn drawn(image: &RgbaImage, background: [u8; 3]) -> Mask {
        Mask {
            width: image.width(),
            height: image.height(),
            bits: image
                .pixels()
                .map(|p| !super::close([p[0], p[1], p[2]], background, DRAWN_LEVELS))
                .collect(),
        }
    }

    /// One entry per pixel, row-major: true where drawn.
    pub fn bits(&self) -> &[bool] {
        &self.bits
    }

    /// How many pixels were drawn.
    pub fn count(&self) -> usize {
        self.bits.iter().filter(|b| **b).count()
    }

    /// The mask mirrored left to right.
    pub fn mirrored_x(&self) -> Mask {
        self.remap(|x, y, w, _| (w - 1 - x, y))
    }

    /// The mask upside down.
    pub fn flipped_y(&self) -> Mask {
        self.remap(|x, y, _, h| (x, h - 1 - y))
    }

    fn remap(&self, f: impl Fn(u32, u32, u32, u32) -> (u32, u32)) -> Mask {
        let mut bits = vec![false; self.bits.len()];
        for y in 0..self.height {
            for x in 0..self.width {
                let (sx, sy) = f(x, y, self.width, self.height);
                bits[(y * self.width + x) as usize] = self.bits[(sy * self.width + sx) as usize];
            }
        }
        Mask {
            width: self.width,
            height: self.height,
            bits,
        }
    }

    /// Pixels drawn in either mask, grown by `radius` pixels in every direction (a square):
    /// the region whose SSIM is graded.
    pub fn union_grown(&self, other: &Mask, radius: u32) -> Vec<bool> {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "masks of one size"
        );
        let (w, h) = (self.width as i64, self.height as i64);
        let either: Vec<bool> = self
            .bits
            .iter()
            .zip(&other.bits)
            .map(|(a, b)| *a || *b)
            .collect();
        // Separable dilation, rows then columns, each a sliding count of the set pixels in the
        // window (O(1) per pixel whatever the radius: grading runs this on every scene).
        let r = radius as usize;
        let (w, h) = (w as usize, h as usize);
        let dilate = |src: &[bool], len: usize, stride: usize, lines: usize, step: usize| {
            let mut out = vec![false; src.len()];
            for line in 0..lines {
                let at = |i: usize| line * step + i * stride;
                let mut count = (0..r.min(len)).filter(|&i| src[at(i)]).count();
                for i in 0..len {
                    if i + r < len && src[at(i + r)] {
                        count += 1;
                    }
                    if i > r && src[at(i - r - 1)] {
                        count -= 1;
                    }
                    out[at(i)] = count > 0;
                }
            }
            out
        };
        let rows = dilate(&either, w, 1, h, w);
        dilate(&rows, h, w, w, 1)
    }

    /// Intersection over union with another mask of the same size (1.0 when both are empty,
    /// 0.0 for masks of different sizes).
    pub fn iou(&self, other: &Mask) -> f64 {
        if (self.width, self.height) != (other.width, other.height) {
            return 0.0;
        }
        let (mut both, mut either) = (0usize, 0usize);
        for (a, b) in self.bits.iter().zip(&other.bits) {
            both += (*a && *b) as usize;
            either += (*a || *b) as usize;
        }
        if either == 0 {
            1.0
        } else {
            both as f64 / either as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swap_of_red_and_blue_is_found_and_named() {
        let p = channel_permutation([0, 10, 200], [200, 10, 0], 2).unwrap();
        assert_eq!(p, Permutation([2, 1, 0]));
        assert_eq!(p.describe(), "the red and blue channels are swapped");
        assert_eq!(channel_permutation([50, 50, 50], [50, 50, 50], 2), None);
    }

    #[test]
    fn a_mirrored_shape_matches_the_mirrored_mask() {
        let mut img = RgbaImage::from_pixel(8, 8, image::Rgba([0, 0, 0, 255]));
        img.put_pixel(1, 2, image::Rgba([255, 0, 0, 255]));
        let mask = Mask::drawn(&img, [0, 0, 0]);
        let mut mirrored = RgbaImage::from_pixel(8, 8, image::Rgba([0, 0, 0, 255]));
        mirrored.put_pixel(6, 2, image::Rgba([255, 0, 0, 255]));
        let other = Mask::drawn(&mirrored, [0, 0, 0]);
        assert_eq!(mask.iou(&other), 0.0);
        assert_eq!(mask.mirrored_x().iou(&other), 1.0);
        assert_eq!(mask.flipped_y().count(), 1);
    }
}
