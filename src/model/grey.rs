//! Stage 2: grey conversion and x-gradient of both views.
//!
//! Grey is `(77 R + 150 G + 29 B) >> 8`: the BT.601 luma weights scaled to 256,
//! three constant multiplies (shift-adds) and a truncating shift; 8 bits out.
//! The gradient is the undivided central difference `g(x+1) - g(x-1)` (9-bit
//! signed, twice the usual derivative, so no bit is lost to a halving), with
//! the row's end pixels replicated.

use super::frame::{Frame, Rgb};

pub const GREY_WEIGHTS: [u32; 3] = [77, 150, 29];

#[inline]
pub fn grey(p: Rgb) -> u8 {
    ((GREY_WEIGHTS[0] * p[0] as u32
        + GREY_WEIGHTS[1] * p[1] as u32
        + GREY_WEIGHTS[2] * p[2] as u32)
        >> 8) as u8
}

pub fn grey_frame(img: &Frame<Rgb>) -> Frame<u8> {
    img.map(grey)
}

/// x-gradient of a grey frame: `g(min(x+1, w-1)) - g(max(x-1, 0))`.
pub fn gradient_x(g: &Frame<u8>) -> Frame<i16> {
    let w = g.w;
    let mut data = vec![0i16; w * g.h];
    for (out, row) in data.chunks_exact_mut(w).zip(g.data.chunks_exact(w)) {
        let at = |x: usize| row[x] as i16;
        out[0] = at(1.min(w - 1)) - at(0);
        if w > 1 {
            out[w - 1] = at(w - 1) - at(w - 2);
        }
        if w > 2 {
            for (o, t) in out[1..w - 1].iter_mut().zip(row.windows(3)) {
                *o = t[2] as i16 - t[0] as i16;
            }
        }
    }
    Frame { w, h: g.h, data }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grey_hand_worked() {
        assert_eq!(grey([0, 0, 0]), 0);
        assert_eq!(grey([255, 255, 255]), 255);
        // (77*100 + 150*50 + 29*200) >> 8 = 21000 >> 8 = 82
        assert_eq!(grey([100, 50, 200]), 82);
    }

    #[test]
    fn gradient_replicates_ends() {
        let g = Frame {
            w: 4,
            h: 1,
            data: vec![10, 20, 40, 80],
        };
        assert_eq!(gradient_x(&g).data, vec![10, 30, 60, 40]);
        // One and two columns: both ends are the frame's only pixels.
        let one = Frame::from_fn(1, 2, |_, y| 7 * y as u8);
        assert_eq!(gradient_x(&one).data, vec![0, 0]);
        let two = Frame {
            w: 2,
            h: 1,
            data: vec![5, 9],
        };
        assert_eq!(gradient_x(&two).data, vec![4, 4]);
    }
}
