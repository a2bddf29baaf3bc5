//! Stage 6: IDWT up-sampling of a half-height disparity map (paper eq. 9).
//!
//! Average mode: full row 2k = d'(k), full row 2k+1 = (d'(k) + d'(k+1)) >> 1
//! (adder + shift, floor), with d'(H2) = d'(H2-1) at the bottom. For odd H the
//! last full row is 2(H2-1), a copy. Edge-aware mode: row 2k+1 takes whichever
//! of d'(k), d'(k+1) has the half-resolution guidance grey closest to the
//! pixel's full-resolution grey (ties: d'(k)).

use super::frame::Frame;
use crate::config::UpsampleMode;

pub fn upsample_rows(
    half: &Frame<u8>,
    full_h: usize,
    mode: UpsampleMode,
    half_grey: &Frame<u8>,
    full_grey: &Frame<u8>,
) -> Frame<u8> {
    let (w, h2) = (half.w, half.h);
    let mut data = Vec::with_capacity(w * full_h);
    for y in 0..full_h {
        let k = y / 2;
        let a = half.row(k);
        if y % 2 == 0 {
            data.extend_from_slice(a);
            continue;
        }
        let k1 = (k + 1).min(h2 - 1);
        let b = half.row(k1);
        match mode {
            UpsampleMode::Average => data.extend(
                a.iter()
                    .zip(b)
                    .map(|(&a, &b)| ((a as u16 + b as u16) >> 1) as u8),
            ),
            UpsampleMode::EdgeAware => {
                let (ga, gb, gf) = (half_grey.row(k), half_grey.row(k1), full_grey.row(y));
                data.extend((0..w).map(|x| {
                    let gf = gf[x] as i16;
                    let ea = (ga[x] as i16 - gf).abs();
                    let eb = (gb[x] as i16 - gf).abs();
                    if eb < ea {
                        b[x]
                    } else {
                        a[x]
                    }
                }));
            }
        }
    }
    Frame { w, h: full_h, data }
}

/// Model-only 2-D DWT: nearest-neighbour widening with disparities doubled.
pub fn upsample_cols_double(half: &Frame<u8>, full_w: usize, dmax: usize) -> Frame<u8> {
    Frame::from_fn(full_w, half.h, |x, y| {
        ((half.get(x / 2, y) as usize * 2).min(dmax - 1)) as u8
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq9_hand_worked() {
        let half = Frame {
            w: 1,
            h: 3,
            data: vec![4u8, 7, 10],
        };
        let g = Frame::new(1, 6, 0u8);
        let gh = Frame::new(1, 3, 0u8);
        let up = upsample_rows(&half, 6, UpsampleMode::Average, &gh, &g);
        assert_eq!(up.data, vec![4, 5, 7, 8, 10, 10]);
        let up = upsample_rows(&half, 5, UpsampleMode::Average, &gh, &g);
        assert_eq!(up.data, vec![4, 5, 7, 8, 10]);
    }

    #[test]
    fn edge_aware_picks_closest_grey() {
        let half = Frame {
            w: 1,
            h: 2,
            data: vec![4u8, 20],
        };
        let gh = Frame {
            w: 1,
            h: 2,
            data: vec![10u8, 200],
        };
        let gf = Frame {
            w: 1,
            h: 4,
            data: vec![10u8, 190, 200, 200],
        };
        let up = upsample_rows(&half, 4, UpsampleMode::EdgeAware, &gh, &gf);
        assert_eq!(up.data, vec![4, 20, 20, 20]);
    }
}
