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
    Frame::from_fn(dl.w, dl.h, |x, y| {
        let d = dl.get(x, y) as usize;
        x >= d && (dl.get(x, y) as i16 - dr.get(x - d, y) as i16).abs() <= 1
    })
}

pub fn fill_row(d: &[u8], valid: &[bool], out: &mut [u8]) {
    let w = d.len();
    // Reversed pass: nearest valid at or right of x.
    let mut right = vec![None; w];
    let mut last = None;
    for x in (0..w).rev() {
        if valid[x] {
            last = Some(d[x]);
        }
        right[x] = last;
    }
    let mut left = None;
    for x in 0..w {
        if valid[x] {
            left = Some(d[x]);
            out[x] = d[x];
        } else {
            out[x] = match (left, right[x]) {
                (Some(a), Some(b)) => a.min(b),
                (Some(a), None) => a,
                (None, Some(b)) => b,
                (None, None) => 0,
            };
        }
    }
}

pub fn lr_check_fill(dl: &Frame<u8>, dr: &Frame<u8>) -> Frame<u8> {
    let mask = consistency_mask(dl, dr);
    let mut out = Frame::new(dl.w, dl.h, 0u8);
    out.data
        .par_chunks_mut(dl.w)
        .enumerate()
        .for_each(|(y, row)| fill_row(dl.row(y), mask.row(y), row));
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
