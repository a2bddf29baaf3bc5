//! Box sums of radius r with edge replication: the box-filter block.
//!
//! The hardware keeps 2r+1 rows, sums each column over them (rows outside the
//! frame repeat the first/last row), then keeps a running sum of 2r+1 column
//! sums along the row (columns outside repeat the end columns). The result is
//! the exact integer window sum, so the model computes it the same way:
//! column sums first, then row sums, both exact.

use super::frame::Frame;
use std::ops::{Add, Sub};

pub trait BoxSample: Copy + Default + Add<Output = Self> + Sub<Output = Self> {}
impl BoxSample for i32 {}
impl BoxSample for i64 {}
impl BoxSample for f64 {}

/// Window sum over `(2r+1)^2` samples around every position, indices clamped.
pub fn box_sum<T: BoxSample>(src: &[T], w: usize, h: usize, r: usize, out: &mut Vec<T>) {
    out.clear();
    out.resize(w * h, T::default());
    let mut col = vec![T::default(); w];
    let clamp_row = |y: isize| y.clamp(0, h as isize - 1) as usize;
    // Column sums for row 0.
    for k in -(r as isize)..=(r as isize) {
        let row = &src[clamp_row(k) * w..][..w];
        for (c, &v) in col.iter_mut().zip(row) {
            *c = *c + v;
        }
    }
    for y in 0..h {
        if y > 0 {
            let add = &src[clamp_row(y as isize + r as isize) * w..][..w];
            let sub = &src[clamp_row(y as isize - r as isize - 1) * w..][..w];
            for ((c, &a), &s) in col.iter_mut().zip(add).zip(sub) {
                *c = *c + a - s;
            }
        }
        let orow = &mut out[y * w..][..w];
        let ci = |x: isize| col[x.clamp(0, w as isize - 1) as usize];
        let mut acc = T::default();
        for k in -(r as isize)..=(r as isize) {
            acc = acc + ci(k);
        }
        orow[0] = acc;
        for x in 1..w {
            let xi = x as isize;
            acc = acc + ci(xi + r as isize) - ci(xi - r as isize - 1);
            orow[x] = acc;
        }
    }
}

/// Convenience wrapper on frames.
pub fn box_sum_frame<T: BoxSample>(f: &Frame<T>, r: usize) -> Frame<T> {
    let mut out = Vec::new();
    box_sum(&f.data, f.w, f.h, r, &mut out);
    Frame {
        w: f.w,
        h: f.h,
        data: out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(f: &Frame<i64>, r: usize) -> Frame<i64> {
        let r = r as isize;
        Frame::from_fn(f.w, f.h, |x, y| {
            let mut s = 0;
            for dy in -r..=r {
                for dx in -r..=r {
                    s += f.get_clamped(x as isize + dx, y as isize + dy);
                }
            }
            s
        })
    }

    #[test]
    fn hand_worked_3x3() {
        // 3x2 frame, r = 1: corner (0,0) sums rows {0,0,1} x cols {0,0,1}.
        let f = Frame {
            w: 3,
            h: 2,
            data: vec![1i64, 2, 3, 4, 5, 6],
        };
        let b = box_sum_frame(&f, 1);
        // rows 0,0,1 / cols 0,0,1: 2*(1+1+2) + (4+4+5) = 8 + 13 = 21
        assert_eq!(b.get(0, 0), 21);
        assert_eq!(b, naive(&f, 1));
    }

    #[test]
    fn matches_naive_on_random_frames() {
        let mut seed = 12345u64;
        for &(w, h, r) in &[(9usize, 7usize, 1usize), (20, 11, 3), (7, 7, 3), (31, 5, 2)] {
            let f = Frame::from_fn(w, h, |_, _| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 33) % 1000) as i64 - 300
            });
            assert_eq!(box_sum_frame(&f, r), naive(&f, r), "w={w} h={h} r={r}");
        }
    }
}
