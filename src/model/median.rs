//! Stage 7b: k x k median (k = 3 in the paper's core), edges replicated.
//! The hardware's 3x3 is a sorting network over two line buffers; any correct
//! sorting network gives the exact median, so the model sorts.

use super::frame::Frame;

pub fn median(d: &Frame<u8>, k: usize) -> Frame<u8> {
    if k <= 1 {
        return d.clone();
    }
    let r = (k / 2) as isize;
    let mut win = Vec::with_capacity(k * k);
    Frame::from_fn(d.w, d.h, |x, y| {
        win.clear();
        for dy in -r..=r {
            for dx in -r..=r {
                win.push(d.get_clamped(x as isize + dx, y as isize + dy));
            }
        }
        win.sort_unstable();
        win[win.len() / 2]
    })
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
