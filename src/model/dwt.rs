//! Stage 1: vertical Haar DWT, approximation band only (paper eq. 1-2).
//!
//! Hardware: one line buffer holds the even input row; on the odd row each
//! channel of both views is `(even + odd) >> 1` (one adder and a shift, so the
//! rounding is floor). A frame of odd height pairs its last row with itself,
//! which gives that row unchanged: Middlebury's 383- and 375-row frames are
//! processed without cropping.

use super::frame::{Frame, Rgb};

/// Number of approximation rows for an input of `h` rows.
pub fn half_rows(h: usize) -> usize {
    h.div_ceil(2)
}

/// Average of two pixels, per channel, rounded down (the hardware's adder + shift).
#[inline]
pub fn haar_pair(even: Rgb, odd: Rgb) -> Rgb {
    [
        ((even[0] as u16 + odd[0] as u16) >> 1) as u8,
        ((even[1] as u16 + odd[1] as u16) >> 1) as u8,
        ((even[2] as u16 + odd[2] as u16) >> 1) as u8,
    ]
}

/// Vertical Haar approximation of a whole frame: `w x ceil(h/2)`.
pub fn dwt_vertical(img: &Frame<Rgb>) -> Frame<Rgb> {
    let (w, h2) = (img.w, half_rows(img.h));
    let mut data = Vec::with_capacity(w * h2);
    for k in 0..h2 {
        let even = img.row(2 * k);
        let odd = img.row((2 * k + 1).min(img.h - 1));
        data.extend(even.iter().zip(odd).map(|(&e, &o)| haar_pair(e, o)));
    }
    Frame { w, h: h2, data }
}

/// Horizontal Haar approximation (model-only option for the 2-D DWT):
/// `ceil(w/2) x h`, same rounding and the same odd-size rule.
pub fn dwt_horizontal(img: &Frame<Rgb>) -> Frame<Rgb> {
    let w2 = img.w.div_ceil(2);
    Frame::from_fn(w2, img.h, |k, y| {
        let a = img.get(2 * k, y);
        let b = if 2 * k + 1 < img.w {
            img.get(2 * k + 1, y)
        } else {
            a
        };
        haar_pair(a, b)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_worked_pairs() {
        assert_eq!(haar_pair([0, 255, 3], [1, 255, 4]), [0, 255, 3]);
        assert_eq!(haar_pair([10, 0, 200], [13, 1, 201]), [11, 0, 200]);
    }

    #[test]
    fn odd_height_keeps_last_row() {
        let img = Frame::from_fn(2, 3, |x, y| [(x + 10 * y) as u8, 0, 255]);
        let d = dwt_vertical(&img);
        assert_eq!((d.w, d.h), (2, 2));
        assert_eq!(d.get(0, 0), [5, 0, 255]);
        assert_eq!(d.get(1, 0), [6, 0, 255]);
        assert_eq!(d.get(1, 1), [21, 0, 255]);
    }
}
