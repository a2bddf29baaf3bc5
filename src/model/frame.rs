//! A plain row-major 2-D array: the data type every model stage passes on.

/// One RGB pixel, 8 bits per channel, as it arrives on the video stream.
pub type Rgb = [u8; 3];

/// A row-major frame of `w * h` samples.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame<T> {
    pub w: usize,
    pub h: usize,
    pub data: Vec<T>,
}

impl<T: Copy> Frame<T> {
    pub fn new(w: usize, h: usize, fill: T) -> Self {
        Frame {
            w,
            h,
            data: vec![fill; w * h],
        }
    }

    pub fn from_fn(w: usize, h: usize, mut f: impl FnMut(usize, usize) -> T) -> Self {
        let mut data = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                data.push(f(x, y));
            }
        }
        Frame { w, h, data }
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> T {
        self.data[y * self.w + x]
    }

    /// Sample with coordinates clamped to the frame (edge replication), the
    /// border rule every windowed stage of the hardware uses.
    #[inline]
    pub fn get_clamped(&self, x: isize, y: isize) -> T {
        let xc = x.clamp(0, self.w as isize - 1) as usize;
        let yc = y.clamp(0, self.h as isize - 1) as usize;
        self.data[yc * self.w + xc]
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize, v: T) {
        self.data[y * self.w + x] = v;
    }

    pub fn row(&self, y: usize) -> &[T] {
        &self.data[y * self.w..(y + 1) * self.w]
    }

    pub fn map<U: Copy>(&self, f: impl Fn(T) -> U) -> Frame<U> {
        Frame {
            w: self.w,
            h: self.h,
            data: self.data.iter().map(|&v| f(v)).collect(),
        }
    }
}
