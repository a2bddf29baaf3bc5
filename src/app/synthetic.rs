//! The bundled default: a synthetic stereo pair with exact ground truth,
//! generated (not third-party data), so the main job and the tests run from a
//! bare clone. A textured background plane and fronto-parallel textured
//! rectangles at larger integer disparities; occlusions are exact.

use crate::app::imageio::{save_grey, save_rgb, ImageError};
use crate::model::{Frame, Rgb};
use std::path::Path;

pub struct SyntheticPair {
    pub left: Frame<Rgb>,
    pub right: Frame<Rgb>,
    /// Left-view disparity, integer pixels.
    pub gt: Frame<u8>,
    /// Smallest dmax that covers the ground truth.
    pub dmax: usize,
}

/// splitmix64: a tiny deterministic generator (same bytes on every machine).
pub struct SplitMix(pub u64);
impl SplitMix {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
}

/// A value-noise texture: bilinear interpolation of random lattice colours at
/// two scales, so that every window has structure to match.
struct Texture {
    cell: usize,
    lat: Vec<Rgb>,
    fine: Vec<Rgb>,
    lw: usize,
}

impl Texture {
    fn new(rng: &mut SplitMix, w: usize, h: usize, cell: usize) -> Self {
        let lw = w / cell + 3;
        let lh = h / cell + 3;
        let mut col = || {
            [
                rng.below(256) as u8,
                rng.below(256) as u8,
                rng.below(256) as u8,
            ]
        };
        let lat = (0..lw * lh).map(|_| col()).collect();
        let fine = (0..w * h).map(|_| col()).collect();
        Texture {
            cell,
            lat,
            fine,
            lw,
        }
    }

    fn at(&self, x: usize, y: usize, w: usize) -> Rgb {
        let c = self.cell;
        let (cx, cy) = (x / c, y / c);
        let (fx, fy) = ((x % c) as u32, (y % c) as u32);
        let g = |i: usize, j: usize| self.lat[j * self.lw + i];
        let (a, b, cc, d) = (g(cx, cy), g(cx + 1, cy), g(cx, cy + 1), g(cx + 1, cy + 1));
        let f = self.fine[(y * w + x) % self.fine.len()];
        let mut out = [0u8; 3];
        for k in 0..3 {
            let top = a[k] as u32 * (c as u32 - fx) + b[k] as u32 * fx;
            let bot = cc[k] as u32 * (c as u32 - fx) + d[k] as u32 * fx;
            let v = (top * (c as u32 - fy) + bot * fy) / (c * c) as u32;
            out[k] = ((v * 3 + f[k] as u32) / 4) as u8;
        }
        out
    }
}

struct Layer {
    x0: usize,
    y0: usize,
    x1: usize,
    y1: usize,
    d: usize,
    tex: Texture,
}

/// Generate a `w x h` pair. Disparities: background 2 + w/64, rectangles up
/// to w/10 - 1 (at most 59), so `dmax` = w/10 covers them.
pub fn generate(w: usize, h: usize, seed: u64) -> Result<SyntheticPair, ImageError> {
    if w < 32 || h < 32 {
        return Err(ImageError::Write {
            path: "synthetic".into(),
            msg: format!("synthetic pair must be at least 32x32, got {w}x{h}"),
        });
    }
    let mut rng = SplitMix(seed);
    let tw = w + 128;
    let dmax_gt = (w / 10).clamp(8, 60);
    let bg_d = 2 + w / 64;
    let mut layers = vec![Layer {
        x0: 0,
        y0: 0,
        x1: tw,
        y1: h,
        d: bg_d,
        tex: Texture::new(&mut rng, tw, h, 16),
    }];
    for i in 0..4 {
        let rw = w / 5 + rng.below((w / 5) as u64) as usize;
        let rh = h / 5 + rng.below((h / 4) as u64) as usize;
        let x0 = rng.below((w - rw) as u64) as usize + dmax_gt;
        let y0 = rng.below((h - rh) as u64) as usize;
        let d = bg_d + 3 + (i + 1) * (dmax_gt - 1 - bg_d - 3) / 4;
        layers.push(Layer {
            x0,
            y0,
            x1: x0 + rw,
            y1: y0 + rh,
            d,
            tex: Texture::new(&mut rng, tw, h, 6 + 2 * i),
        });
    }
    // Left view at (x, y): the nearest (largest d) layer covering x.
    let top = |x: usize, y: usize| {
        layers
            .iter()
            .filter(|l| x >= l.x0 && x < l.x1 && y >= l.y0 && y < l.y1)
            .max_by_key(|l| l.d)
            .expect("background covers everything")
    };
    let left = Frame::from_fn(w, h, |x, y| top(x, y).tex.at(x, y, tw));
    let gt = Frame::from_fn(w, h, |x, y| top(x, y).d as u8);
    // Right view at x': the nearest layer whose left-view footprint covers x' + d.
    let right = Frame::from_fn(w, h, |xr, y| {
        let l = layers
            .iter()
            .filter(|l| {
                let x = xr + l.d;
                x >= l.x0 && x < l.x1 && y >= l.y0 && y < l.y1
            })
            .max_by_key(|l| l.d)
            .expect("background covers everything");
        l.tex.at(xr + l.d, y, tw)
    });
    Ok(SyntheticPair {
        left,
        right,
        gt,
        dmax: dmax_gt,
    })
}

/// The default pair that `model` uses without images: 320x240, seed 1.
pub fn default_pair() -> SyntheticPair {
    generate(320, 240, 1).expect("320x240 is a valid synthetic size")
}

impl SyntheticPair {
    pub fn write(&self, dir: &Path) -> Result<(), ImageError> {
        save_rgb(&dir.join("left.png"), &self.left)?;
        save_rgb(&dir.join("right.png"), &self.right)?;
        save_grey(&dir.join("gt.png"), &self.gt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_and_consistent() {
        let a = generate(96, 64, 7).unwrap();
        let b = generate(96, 64, 7).unwrap();
        assert_eq!(a.left, b.left);
        assert_eq!(a.right, b.right);
        // Non-occluded pixels: right(x - d) == left(x) exactly.
        let mut matched = 0;
        for y in 0..64 {
            for x in 0..96 {
                let d = a.gt.get(x, y) as usize;
                if x >= d && a.right.get(x - d, y) == a.left.get(x, y) {
                    matched += 1;
                }
            }
        }
        assert!(matched > 96 * 64 * 8 / 10, "matched {matched}");
        assert!(a.gt.data.iter().all(|&d| (d as usize) < a.dmax));
    }
}
