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
    Frame::from_fn(g.w, g.h, |x, y| {
        let xi = x as isize;
        g.get_clamped(xi + 1, y as isize) as i16 - g.get_clamped(xi - 1, y as isize) as i16
    })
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
    }
}
