//! Box sums with edge replication: the box-filter block.
//!
//! The window is (2rx+1) columns by (2ry+1) rows ([`Window`]). The hardware
//! keeps 2ry+1 rows, sums each column over them (rows outside the frame repeat
//! the first/last row), then keeps a running sum of 2rx+1 column sums along
//! the row (columns outside repeat the end columns). The result is the exact
//! integer window sum, so the model computes it the same way: column sums
//! first, then row sums, both exact.

use super::frame::Frame;
use std::fmt;
use std::ops::{Add, Sub};

/// A centred box window of (2 rx + 1) columns by (2 ry + 1) rows. A plain
/// radius converts to the square window, so `r` and `Window` are both
/// accepted wherever a window is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    /// Horizontal radius.
    pub rx: usize,
    /// Vertical radius.
    pub ry: usize,
}

impl Window {
    pub const fn new(rx: usize, ry: usize) -> Self {
        Window { rx, ry }
    }

    pub const fn square(r: usize) -> Self {
        Window { rx: r, ry: r }
    }

    /// Columns, 2 rx + 1.
    pub const fn cols(self) -> usize {
        2 * self.rx + 1
    }

    /// Rows, 2 ry + 1.
    pub const fn rows(self) -> usize {
        2 * self.ry + 1
    }

    /// N, the number of samples in the window.
    pub const fn area(self) -> usize {
        self.cols() * self.rows()
    }

    pub const fn is_square(self) -> bool {
        self.rx == self.ry
    }
}

impl From<usize> for Window {
    fn from(r: usize) -> Self {
        Window::square(r)
    }
}

impl fmt::Display for Window {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}x{} (rx {}, ry {})",
            self.cols(),
            self.rows(),
            self.rx,
            self.ry
        )
    }
}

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

/// Window sums over `win` (a radius or a [`Window`]) around every position,
/// indices clamped.
pub fn box_sum<T: BoxSample>(
    src: &[T],
    w: usize,
    h: usize,
    win: impl Into<Window>,
    out: &mut Vec<T>,
) {
    let Window { rx, ry } = win.into();
    out.clear();
    out.resize(w * h, T::default());
    // Column sums live in col[rx..rx + w]; the rx entries either side
    // replicate the end columns, so the running row sum needs no clamping.
    let mut col = vec![T::default(); w + 2 * rx];
    let clamp_row = |y: isize| y.clamp(0, h as isize - 1) as usize;
    for k in -(ry as isize)..=(ry as isize) {
        let row = &src[clamp_row(k) * w..][..w];
        for (c, &v) in col[rx..rx + w].iter_mut().zip(row) {
            *c = *c + v;
        }
    }
    for y in 0..h {
        if y > 0 {
            let add = &src[clamp_row(y as isize + ry as isize) * w..][..w];
            let sub = &src[clamp_row(y as isize - ry as isize - 1) * w..][..w];
            for ((c, &a), &s) in col[rx..rx + w].iter_mut().zip(add).zip(sub) {
                *c = *c + a - s;
            }
        }
        row_sums(&mut col, w, rx, &mut out[y * w..][..w]);
    }
}

/// The running sum of 2rx+1 column sums along one row: `col` holds the w
/// column sums at `col[rx..rx + w]`; its margins are filled here with copies
/// of the end columns (edge replication).
fn row_sums<T: BoxSample>(col: &mut [T], w: usize, rx: usize, out: &mut [T]) {
    let (first, last) = (col[rx], col[rx + w - 1]);
    col[..rx].fill(first);
    col[rx + w..].fill(last);
    let mut acc = T::default();
    for &c in &col[..2 * rx + 1] {
        acc = acc + c;
    }
    out[0] = acc;
    for (x, o) in out[..w].iter_mut().enumerate().skip(1) {
        acc = acc + col[x + 2 * rx] - col[x - 1];
        *o = acc;
    }
}

/// The same box sums, row by row as the hardware streams them: a ring of
/// 2ry+2 input rows (the line buffers), running column sums updated by one
/// entering and one leaving row, and a running row sum over the replicated
/// column sums. Output row y is ready once input row min(y + ry, h - 1) is in.
pub struct BoxRows<T> {
    w: usize,
    h: usize,
    win: Window,
    ring: Vec<T>,
    col: Vec<T>,
    pushed: usize,
    next_out: usize,
}

impl<T: BoxSample> BoxRows<T> {
    pub fn new(w: usize, h: usize, win: impl Into<Window>) -> Self {
        let win = win.into();
        BoxRows {
            w,
            h,
            win,
            ring: vec![T::default(); (2 * win.ry + 2) * w],
            col: vec![T::default(); w + 2 * win.rx],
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
        let k = self.pushed % (2 * self.win.ry + 2);
        &mut self.ring[k * self.w..(k + 1) * self.w]
    }

    pub fn commit(&mut self) {
        self.pushed += 1;
    }

    /// Is output row `next_out` computable?
    pub fn ready(&self) -> bool {
        self.next_out < self.h && (self.next_out + self.win.ry).min(self.h - 1) < self.pushed
    }

    fn ring_row(&self, y: isize) -> &[T] {
        let y = y.clamp(0, self.h as isize - 1) as usize;
        let k = y % (2 * self.win.ry + 2);
        &self.ring[k * self.w..(k + 1) * self.w]
    }

    /// Compute the next output row into `out` and return its index.
    pub fn pop(&mut self, out: &mut [T]) -> usize {
        debug_assert!(self.ready());
        let (w, Window { rx, ry }) = (self.w, self.win);
        let y = self.next_out as isize;
        let mut col = std::mem::take(&mut self.col);
        if y == 0 {
            col.fill(T::default());
            for k in -(ry as isize)..=(ry as isize) {
                for (c, &v) in col[rx..rx + w].iter_mut().zip(self.ring_row(k)) {
                    *c = *c + v;
                }
            }
        } else {
            let add = self.ring_row(y + ry as isize);
            let sub = self.ring_row(y - ry as isize - 1);
            for ((c, &a), &s) in col[rx..rx + w].iter_mut().zip(add).zip(sub) {
                *c = *c + a - s;
            }
        }
        row_sums(&mut col, w, rx, out);
        self.col = col;
        self.next_out += 1;
        y as usize
    }
}

/// Convenience wrapper on frames.
pub fn box_sum_frame<T: BoxSample>(f: &Frame<T>, win: impl Into<Window>) -> Frame<T> {
    let mut out = Vec::new();
    box_sum(&f.data, f.w, f.h, win, &mut out);
    Frame {
        w: f.w,
        h: f.h,
        data: out,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(f: &Frame<i64>, win: impl Into<Window>) -> Frame<i64> {
        let Window { rx, ry } = win.into();
        let (rx, ry) = (rx as isize, ry as isize);
        Frame::from_fn(f.w, f.h, |x, y| {
            let mut s = 0;
            for dy in -ry..=ry {
                for dx in -rx..=rx {
                    s += f.get_clamped(x as isize + dx, y as isize + dy);
                }
            }
            s
        })
    }

    fn random_frame(w: usize, h: usize, seed: &mut u64) -> Frame<i64> {
        Frame::from_fn(w, h, |_, _| {
            *seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((*seed >> 33) % 1000) as i64 - 300
        })
    }

    /// Square and non-square windows, including windows larger than the frame.
    const CASES: &[(usize, usize, Window)] = &[
        (9, 7, Window::square(1)),
        (20, 11, Window::square(3)),
        (7, 7, Window::square(3)),
        (31, 5, Window::square(2)),
        (13, 1, Window::square(2)),
        (40, 9, Window::new(7, 2)),
        (17, 12, Window::new(3, 1)),
        (11, 15, Window::new(1, 3)),
        (6, 4, Window::new(7, 2)),
        (23, 3, Window::new(0, 4)),
    ];

    #[test]
    fn window_geometry() {
        let w = Window::new(7, 2);
        assert_eq!((w.cols(), w.rows(), w.area()), (15, 5, 75));
        assert!(!w.is_square());
        assert_eq!(Window::from(3), Window::square(3));
        assert_eq!(Window::square(3).area(), 49);
        assert_eq!(w.to_string(), "15x5 (rx 7, ry 2)");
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
    fn hand_worked_wide_window() {
        // rx = 1, ry = 0 on one row [1 2 3]: (1+1+2, 1+2+3, 2+3+3).
        let f = Frame {
            w: 3,
            h: 1,
            data: vec![1i64, 2, 3],
        };
        assert_eq!(box_sum_frame(&f, Window::new(1, 0)).data, vec![4, 6, 8]);
        // rx = 0, ry = 1 on one column [1 2 3]^T: the same sums.
        let f = Frame {
            w: 1,
            h: 3,
            data: vec![1i64, 2, 3],
        };
        assert_eq!(box_sum_frame(&f, Window::new(0, 1)).data, vec![4, 6, 8]);
    }

    #[test]
    fn streaming_rows_match_the_frame_sum() {
        let mut seed = 777u64;
        for &(w, h, win) in CASES {
            let f = random_frame(w, h, &mut seed);
            let want = box_sum_frame(&f, win);
            let mut b = BoxRows::new(w, h, win);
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
            assert_eq!(got, want, "w={w} h={h} {win}");
        }
    }

    #[test]
    fn matches_naive_on_random_frames() {
        let mut seed = 12345u64;
        for &(w, h, win) in CASES {
            let f = random_frame(w, h, &mut seed);
            assert_eq!(box_sum_frame(&f, win), naive(&f, win), "w={w} h={h} {win}");
        }
    }
}
