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
    // Column sums live in col[r..r + w]; the r entries either side replicate
    // the end columns, so the running row sum below needs no clamping.
    let mut col = vec![T::default(); w + 2 * r];
    let clamp_row = |y: isize| y.clamp(0, h as isize - 1) as usize;
    for k in -(r as isize)..=(r as isize) {
        let row = &src[clamp_row(k) * w..][..w];
        for (c, &v) in col[r..r + w].iter_mut().zip(row) {
            *c = *c + v;
        }
    }
    for y in 0..h {
        if y > 0 {
            let add = &src[clamp_row(y as isize + r as isize) * w..][..w];
            let sub = &src[clamp_row(y as isize - r as isize - 1) * w..][..w];
            for ((c, &a), &s) in col[r..r + w].iter_mut().zip(add).zip(sub) {
                *c = *c + a - s;
            }
        }
        let (first, last) = (col[r], col[r + w - 1]);
        col[..r].fill(first);
        col[r + w..].fill(last);
        let orow = &mut out[y * w..][..w];
        let mut acc = T::default();
        for &c in &col[..2 * r + 1] {
            acc = acc + c;
        }
        orow[0] = acc;
        for (x, o) in orow.iter_mut().enumerate().skip(1) {
            acc = acc + col[x + 2 * r] - col[x - 1];
            *o = acc;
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
