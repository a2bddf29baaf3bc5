//! How the core turns an AXI4-Stream video input into frames: the
//! specification of the core top's frame synchroniser (`rtl::framesync`).
//!
//! - Positions come from counters against the configured W x H, not from
//!   `tlast` (a misplaced `tlast` is counted as a framing error, nothing more).
//! - A beat with `tuser` starts a frame. If the previous frame was cut short,
//!   it is first completed with zero pixels, so it still gives a full frame.
//! - Beats after a frame's W x H-th and before the next `tuser` are dropped,
//!   and so are beats before the first `tuser`.

/// One input beat: the data word, `tuser` (start of frame), `tlast` (end of line).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Beat {
    pub data: u64,
    pub sof: bool,
    pub eol: bool,
}

/// The frames the core processes, and the number of misplaced `tlast`s.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Framed {
    /// Complete frames of W x H words, in order. A frame still incomplete at
    /// the end of the input is in `pending`.
    pub frames: Vec<Vec<u64>>,
    pub pending: Vec<u64>,
    pub tlast_errors: u64,
}

pub fn frame_beats(beats: &[Beat], w: usize, h: usize) -> Framed {
    let n = w * h;
    let mut out = Framed::default();
    // The frame being filled; None before the first tuser and after a frame
    // is complete (until the next tuser).
    let mut cur: Option<Vec<u64>> = None;
    for b in beats {
        if b.sof {
            if let Some(mut f) = cur.take() {
                f.resize(n, 0);
                out.frames.push(f);
            }
            cur = Some(Vec::with_capacity(n));
        }
        let Some(f) = cur.as_mut() else { continue };
        let x = f.len() % w;
        if b.eol != (x == w - 1) {
            out.tlast_errors += 1;
        }
        f.push(b.data);
        if f.len() == n {
            out.frames.extend(cur.take());
        }
    }
    out.pending = cur.unwrap_or_default();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn beat(data: u64, sof: bool, eol: bool) -> Beat {
        Beat { data, sof, eol }
    }

    #[test]
    fn clean_frames() {
        let b: Vec<Beat> = (0..8).map(|k| beat(k, k % 4 == 0, k % 2 == 1)).collect();
        let f = frame_beats(&b, 2, 2);
        assert_eq!(f.frames, vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]]);
        assert_eq!(f.tlast_errors, 0);
        assert!(f.pending.is_empty());
    }

    #[test]
    fn short_long_and_unsynchronised() {
        let b = vec![
            beat(9, false, false), // before the first tuser: dropped
            beat(1, true, false),
            beat(2, false, true),
            beat(3, false, false), // frame cut here: padded with one zero
            beat(5, true, false),
            beat(6, false, false), // misplaced tlast missing
            beat(7, false, false),
            beat(8, false, true),
            beat(10, false, false), // extra beat: dropped
            beat(11, true, false),
        ];
        let f = frame_beats(&b, 2, 2);
        assert_eq!(f.frames, vec![vec![1, 2, 3, 0], vec![5, 6, 7, 8]]);
        assert_eq!(f.pending, vec![11]);
        assert_eq!(f.tlast_errors, 1);
    }
}
