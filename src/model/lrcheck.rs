//! Stage 7a: left-right consistency check and fill.
//!
//! valid(x) iff x >= dL(x) and |dL(x) - dR(x - dL(x))| <= 1. An invalid pixel
//! takes the smaller (nearer-to-background) of the nearest valid disparities
//! to its left and to its right in the same row; with only one side valid it
//! takes that one, and a row with no valid pixel is left at 0. The hardware
//! finds the right-hand neighbour with a second, reversed pass over a row
//! buffer, so the search is unbounded along the row.

use super::frame::Frame;
use rayon::prelude::*;

pub fn consistency_mask(dl: &Frame<u8>, dr: &Frame<u8>) -> Frame<bool> {
    let mut data = vec![false; dl.w * dl.h];
    for (y, out) in data.chunks_exact_mut(dl.w).enumerate() {
        mask_row(dl.row(y), dr.row(y), out);
    }
    Frame {
        w: dl.w,
        h: dl.h,
        data,
    }
}

/// One row of `consistency_mask`.
fn mask_row(l: &[u8], r: &[u8], out: &mut [bool]) {
    for (x, (o, &d)) in out.iter_mut().zip(l).enumerate() {
        let d = d as usize;
        *o = x >= d && (l[x] as i16 - r[x - d] as i16).abs() <= 1;
    }
}

pub fn fill_row(d: &[u8], valid: &[bool], out: &mut [u8]) {
    // Nearest valid disparity at or right of x (reversed pass) and at or
    // left of x; NONE where there is none. The fill is the smaller of the
    // two, which NONE never is unless both are missing (then 0).
    const NONE: u16 = u16::MAX;
    let w = d.len();
    // Selects, not branches: validity is data-dependent and mispredicts.
    let mut right = vec![NONE; w];
    let mut last = NONE;
    for x in (0..w).rev() {
        last = select(valid[x], d[x] as u16, last);
        right[x] = last;
    }
    let mut left = NONE;
    for x in 0..w {
        left = select(valid[x], d[x] as u16, left);
        let v = left.min(right[x]);
        out[x] = select(v == NONE, 0, v) as u8;
    }
}

#[inline(always)]
fn select(c: bool, a: u16, b: u16) -> u16 {
    let m = (c as u16).wrapping_neg();
    (a & m) | (b & !m)
}

pub fn lr_check_fill(dl: &Frame<u8>, dr: &Frame<u8>) -> Frame<u8> {
    let mut out = Frame::new(dl.w, dl.h, 0u8);
    out.data.par_chunks_mut(dl.w).enumerate().for_each_init(
        || vec![false; dl.w],
        |valid, (y, row)| {
            mask_row(dl.row(y), dr.row(y), valid);
            fill_row(dl.row(y), valid, row)
        },
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_worked_check_and_fill() {
        let dl = Frame {
            w: 6,
            h: 1,
            data: vec![0u8, 1, 5, 1, 3, 2],
        };
        // x=0: d0 -> dr[0]=0 ok; x=1: d1 -> dr[0]=0, diff 1 ok; x=2: 5 > x invalid;
        // x=3: d1 -> dr[2]=9 invalid; x=4: d3 -> dr[1]=3 ok; x=5: d2 -> dr[3]=0 invalid
        let dr = Frame {
            w: 6,
            h: 1,
            data: vec![0u8, 3, 9, 0, 0, 0],
        };
        let m = consistency_mask(&dl, &dr);
        assert_eq!(m.data, vec![true, true, false, false, true, false]);
        let f = lr_check_fill(&dl, &dr);
        assert_eq!(f.data, vec![0, 1, 1, 1, 3, 3]);
    }

    #[test]
    fn row_without_valid_pixels_is_zero() {
        let mut out = [9u8; 3];
        fill_row(&[4, 5, 6], &[false; 3], &mut out);
        assert_eq!(out, [0, 0, 0]);
    }
}
