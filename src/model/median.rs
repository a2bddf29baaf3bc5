//! Stage 7b: k x k median (k = 3 in the paper's core), edges replicated.
//! The hardware's 3x3 is a sorting network over two line buffers; any correct
//! sorting network gives the exact median, so the model sorts.

use super::frame::Frame;
use rayon::prelude::*;

pub fn median(d: &Frame<u8>, k: usize) -> Frame<u8> {
    if k == 3 {
        return median3(d);
    }
    median_generic(d, k)
}

fn median_generic(d: &Frame<u8>, k: usize) -> Frame<u8> {
    if k <= 1 {
        return d.clone();
    }
    let r = (k / 2) as isize;
    let mut out = Frame::new(d.w, d.h, 0u8);
    out.data
        .par_chunks_mut(d.w)
        .enumerate()
        .for_each(|(y, row)| {
            let mut win = Vec::with_capacity(k * k);
            for (x, o) in row.iter_mut().enumerate() {
                win.clear();
                for dy in -r..=r {
                    for dx in -r..=r {
                        win.push(d.get_clamped(x as isize + dx, y as isize + dy));
                    }
                }
                *o = *win.select_nth_unstable(k * k / 2).1;
            }
        });
    out
}

#[inline]
fn sort3(a: u8, b: u8, c: u8) -> (u8, u8, u8) {
    let (lo, hi) = (a.min(b), a.max(b));
    let (mid, hi) = (hi.min(c), hi.max(c));
    let (lo, mid) = (lo.min(mid), lo.max(mid));
    (lo, mid, hi)
}

#[inline]
fn med3(a: u8, b: u8, c: u8) -> u8 {
    a.max(b).min(a.min(b).max(c))
}

/// 3x3 median as the hardware's network computes it: sort each column of
/// three, then median = med3(max of the lows, med3 of the middles, min of the
/// highs). Exact (the classic 19-comparator median-of-9).
fn median3(d: &Frame<u8>) -> Frame<u8> {
    let (w, h) = (d.w, d.h);
    let mut out = Frame::new(w, h, 0u8);
    out.data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let up = d.row(y.saturating_sub(1));
        let mid = d.row(y);
        let dn = d.row((y + 1).min(h - 1));
        // Each column sorted, as three planes (lows, middles, highs) with the
        // end columns replicated one place out.
        let mut planes = [vec![0u8; w + 2], vec![0u8; w + 2], vec![0u8; w + 2]];
        for x in 0..w {
            let (lo, mi, hi) = sort3(up[x], mid[x], dn[x]);
            planes[0][x + 1] = lo;
            planes[1][x + 1] = mi;
            planes[2][x + 1] = hi;
        }
        for p in &mut planes {
            p[0] = p[1];
            p[w + 1] = p[w];
        }
        let [lo, mi, hi] = &planes;
        for (x, o) in row.iter_mut().enumerate() {
            let (l, m, h) = (&lo[x..x + 3], &mi[x..x + 3], &hi[x..x + 3]);
            *o = med3(
                l[0].max(l[1]).max(l[2]),
                med3(m[0], m[1], m[2]),
                h[0].min(h[1]).min(h[2]),
            );
        }
    });
    out
}

/// Reference k x k median by selection (k = 3 is also checked against it).
pub fn median_by_selection(d: &Frame<u8>, k: usize) -> Frame<u8> {
    median_generic(d, k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn removes_a_spike_and_keeps_an_edge() {
        let mut f = Frame::new(5, 5, 10u8);
        f.set(2, 2, 200);
        assert_eq!(median(&f, 3).get(2, 2), 10);
        let step = Frame::from_fn(6, 4, |x, _| if x < 3 { 5 } else { 50 });
        assert_eq!(median(&step, 3), step);
    }

    #[test]
    fn network_matches_selection_on_random_frames() {
        let mut seed = 99u64;
        let f = Frame::from_fn(37, 23, |_, _| {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
            (seed >> 58) as u8 * 4
        });
        assert_eq!(median(&f, 3), median_by_selection(&f, 3));
    }

    #[test]
    fn corner_uses_replicated_edges() {
        // corner window of [[1,2],[3,4]] with replication: 1,1,2,1,1,2,3,3,4 -> median 2
        let f = Frame {
            w: 2,
            h: 2,
            data: vec![1u8, 2, 3, 4],
        };
        assert_eq!(median(&f, 3).get(0, 0), 2);
    }
}
