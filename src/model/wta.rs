//! Stage 5: winner-take-all. The hardware is a comparator tree of
//! ceil(log2 dmax) stages; each node keeps its left (lower-d) input unless the
//! right one is strictly smaller, so ties go to the smallest disparity. The
//! running scan below gives the same winner.
//!
//! Left map: dL(x) = argmin_d q(x, d). Right map from the same left-guided
//! volume: dR(x) = argmin_d q(x + d, d) over x + d < W (the diagonal of the
//! volume, as delay lines in hardware).

/// Running best (value, disparity) per pixel.
#[derive(Clone, Debug)]
pub struct Wta {
    pub w: usize,
    pub best_q: Vec<i16>,
    pub best_d: Vec<u8>,
}

impl Wta {
    pub fn new(w: usize, h: usize) -> Self {
        Wta {
            w,
            best_q: vec![i16::MAX; w * h],
            best_d: vec![0; w * h],
        }
    }

    /// Offer slice `d` at the same position (left map or a right-guided volume).
    /// Slices must be offered in increasing d; the first slice always wins.
    pub fn offer(&mut self, d: usize, q: &[i16]) {
        self.offer_from(d, 0, q)
    }

    /// As `offer`, for a block of disparities starting at `first`.
    pub fn offer_from(&mut self, d: usize, first: usize, q: &[i16]) {
        for (k, &v) in q.iter().enumerate() {
            if d == first || v < self.best_q[k] {
                self.best_q[k] = v;
                self.best_d[k] = d as u8;
            }
        }
    }

    /// Offer row `y` of slice `d` (block starting at `first`).
    pub fn offer_row(&mut self, d: usize, first: usize, y: usize, q: &[i16]) {
        let w = self.w;
        let bq = &mut self.best_q[y * w..(y + 1) * w];
        let bd = &mut self.best_d[y * w..(y + 1) * w];
        for ((b, bdv), &v) in bq.iter_mut().zip(bd.iter_mut()).zip(q) {
            if d == first || v < *b {
                *b = v;
                *bdv = d as u8;
            }
        }
    }

    /// Offer row `y` of slice `d` on the diagonal: x takes q(x + d, d).
    pub fn offer_diagonal_row(&mut self, d: usize, first: usize, y: usize, q: &[i16]) {
        let w = self.w;
        let bq = &mut self.best_q[y * w..(y + 1) * w];
        let bd = &mut self.best_d[y * w..(y + 1) * w];
        for x in 0..w.saturating_sub(d) {
            let v = q[x + d];
            if d == first || v < bq[x] {
                bq[x] = v;
                bd[x] = d as u8;
            }
        }
    }

    /// Offer slice `d` on the diagonal: position x takes q(x + d, d).
    pub fn offer_diagonal(&mut self, d: usize, q: &[i16]) {
        self.offer_diagonal_from(d, 0, q)
    }

    /// As `offer_diagonal`, for a block of disparities starting at `first`.
    /// Positions with x + d >= W are not offered and keep i16::MAX when the
    /// block has no valid candidate, so a lower block wins there.
    pub fn offer_diagonal_from(&mut self, d: usize, first: usize, q: &[i16]) {
        let w = self.w;
        for (row_best, (row_d, row_q)) in self
            .best_q
            .chunks_mut(w)
            .zip(self.best_d.chunks_mut(w).zip(q.chunks(w)))
        {
            for x in 0..w.saturating_sub(d) {
                let v = row_q[x + d];
                if d == first || v < row_best[x] {
                    row_best[x] = v;
                    row_d[x] = d as u8;
                }
            }
        }
    }
}

impl Wta {
    /// Merge the winner of a block of higher disparities into this one (the
    /// tree's upper node: the lower block keeps ties).
    pub fn merge_higher(&mut self, hi: &Wta) {
        for k in 0..self.best_q.len() {
            if hi.best_q[k] < self.best_q[k] {
                self.best_q[k] = hi.best_q[k];
                self.best_d[k] = hi.best_d[k];
            }
        }
    }
}

/// Reference argmin over a list (lowest index on ties), for tests.
pub fn argmin(values: &[i16]) -> usize {
    let mut best = 0;
    for (i, &v) in values.iter().enumerate() {
        if v < values[best] {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_go_to_smallest_d() {
        assert_eq!(argmin(&[5, 3, 3, 4]), 1);
        let mut w = Wta::new(1, 1);
        for (d, q) in [5i16, 3, 3, 4].iter().enumerate() {
            w.offer(d, &[*q]);
        }
        assert_eq!(w.best_d[0], 1);
    }

    #[test]
    fn first_slice_always_wins_even_at_max() {
        let mut w = Wta::new(2, 1);
        w.offer(0, &[i16::MAX, i16::MAX]);
        w.offer(1, &[i16::MAX, 7]);
        assert_eq!(w.best_d, vec![0, 1]);
    }

    #[test]
    fn diagonal_hand_worked() {
        // q(x, d) for w = 3: d0 = [9, 1, 9], d1 = [9, 9, 0]
        let mut w = Wta::new(3, 1);
        w.offer_diagonal(0, &[9, 1, 9]);
        w.offer_diagonal(1, &[9, 9, 0]);
        // x=0: min(q(0,0)=9, q(1,1)=9) -> 0; x=1: min(1, q(2,1)=0) -> 1; x=2: only d0
        assert_eq!(w.best_d, vec![0, 1, 0]);
    }
}
