//! Box sums of radius r with edge replication: the box-filter block.
//!
//! The hardware keeps 2r+1 rows, sums each column over them (rows outside the
//! frame repeat the first/last row), then keeps a running sum of 2r+1 column
//! sums along the row (columns outside repeat the end columns). The result is
//! the exact integer window sum, so the model computes it the same way:
//! column sums first, then row sums, both exact.

use super::frame::Frame;
use std::ops::{Add, Sub};

pub trait BoxSample: Copy + Default + Add<Output = Self> + Sub<Output = Self> {
    /// Narrowing from the i64 arithmetic; callers guarantee the range.
    fn from_i64(v: i64) -> Self;
    fn to_i64(self) -> i64;
}
impl BoxSample for i32 {
    #[inline]
    fn from_i64(v: i64) -> Self {
        debug_assert!(i32::try_from(v).is_ok());
        v as i32
    }
    #[inline]
    fn to_i64(self) -> i64 {
        self as i64
    }
}
impl BoxSample for i64 {
    #[inline]
    fn from_i64(v: i64) -> Self {
        v
    }
    #[inline]
    fn to_i64(self) -> i64 {
        self
    }
}
impl BoxSample for f64 {
    #[inline]
    fn from_i64(v: i64) -> Self {
        v as f64
    }
    #[inline]
    fn to_i64(self) -> i64 {
        self as i64
    }
}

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

/// The same box sums, row by row as the hardware streams them: a ring of
/// 2r+2 input rows (the line buffers), running column sums updated by one
/// entering and one leaving row, and a running row sum over the replicated
/// column sums. Output row y is ready once input row min(y + r, h - 1) is in.
pub struct BoxRows<T> {
    w: usize,
    h: usize,
    r: usize,
    ring: Vec<T>,
    col: Vec<T>,
    pushed: usize,
    next_out: usize,
}

impl<T: BoxSample> BoxRows<T> {
    pub fn new(w: usize, h: usize, r: usize) -> Self {
        BoxRows {
            w,
            h,
            r,
            ring: vec![T::default(); (2 * r + 2) * w],
            col: vec![T::default(); w + 2 * r],
            pushed: 0,
            next_out: 0,
        }
    }

    /// Start a new frame (the ring contents are overwritten as rows arrive).
    pub fn reset(&mut self) {
        self.pushed = 0;
        self.next_out = 0;
    }

    /// The ring slot the next input row goes into (fill it, then `commit`).
    pub fn slot(&mut self) -> &mut [T] {
        let k = self.pushed % (2 * self.r + 2);
        &mut self.ring[k * self.w..(k + 1) * self.w]
    }

    pub fn commit(&mut self) {
        self.pushed += 1;
    }

    /// Is output row `next_out` computable?
    pub fn ready(&self) -> bool {
        self.next_out < self.h && (self.next_out + self.r).min(self.h - 1) < self.pushed
    }

    fn ring_row(&self, y: isize) -> &[T] {
        let y = y.clamp(0, self.h as isize - 1) as usize;
        let k = y % (2 * self.r + 2);
        &self.ring[k * self.w..(k + 1) * self.w]
    }

    /// Compute the next output row into `out` and return its index.
    pub fn pop(&mut self, out: &mut [T]) -> usize {
        debug_assert!(self.ready());
        let (w, r) = (self.w, self.r);
        let y = self.next_out as isize;
        let mut col = std::mem::take(&mut self.col);
        if y == 0 {
            col.fill(T::default());
            for k in -(r as isize)..=(r as isize) {
                for (c, &v) in col[r..r + w].iter_mut().zip(self.ring_row(k)) {
                    *c = *c + v;
                }
            }
        } else {
            let add = self.ring_row(y + r as isize);
            let sub = self.ring_row(y - r as isize - 1);
            for ((c, &a), &s) in col[r..r + w].iter_mut().zip(add).zip(sub) {
                *c = *c + a - s;
            }
        }
        let (first, last) = (col[r], col[r + w - 1]);
        col[..r].fill(first);
        col[r + w..].fill(last);
        let mut acc = T::default();
        for &c in &col[..2 * r + 1] {
            acc = acc + c;
        }
        out[0] = acc;
        for (x, o) in out[..w].iter_mut().enumerate().skip(1) {
            acc = acc + col[x + 2 * r] - col[x - 1];
            *o = acc;
        }
        self.col = col;
        self.next_out += 1;
        y as usize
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
    fn streaming_rows_match_the_frame_sum() {
        let mut seed = 777u64;
        for &(w, h, r) in &[(9usize, 7usize, 1usize), (20, 11, 3), (7, 3, 3), (13, 1, 2)] {
            let f = Frame::from_fn(w, h, |_, _| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 33) % 1000) as i64 - 300
            });
            let want = box_sum_frame(&f, r);
            let mut b = BoxRows::new(w, h, r);
            let mut got = Frame::new(w, h, 0i64);
            let mut row = vec![0i64; w];
            for y in 0..h {
                b.slot().copy_from_slice(f.row(y));
                b.commit();
                while b.ready() {
                    let oy = b.pop(&mut row);
                    got.data[oy * w..(oy + 1) * w].copy_from_slice(&row);
                }
            }
            assert_eq!(got, want, "w={w} h={h} r={r}");
        }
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
