//! The stereo pixel on the video stream: left and right RGB of the same
//! position, 48 bits. Each view is one UG934 RGB pixel (Xilinx AXI4-Stream
//! video, 8 bits a component: G in the low byte, then B, then R), so a
//! Xilinx video source (TPG, VDMA, Video In to AXI4-Stream) connects per
//! view as it is; the left view is the low 24 bits.
//!
//! | bits    | field |   | bits    | field |
//! |---------|-------|---|---------|-------|
//! | [7:0]   | left G  | | [31:24] | right G |
//! | [15:8]  | left B  | | [39:32] | right B |
//! | [23:16] | left R  | | [47:40] | right R |

use rust_hdl::prelude::*;

use crate::model::frame::Rgb;

#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct StereoPixel {
    pub lg: Bits<8>,
    pub lb: Bits<8>,
    pub lr: Bits<8>,
    pub rg: Bits<8>,
    pub rb: Bits<8>,
    pub rr: Bits<8>,
}

/// Width of a [`StereoPixel`] on the stream.
pub const STEREO_PIXEL_BITS: usize = 48;

/// Byte `k` of a view's 24 bits holds component `UG934_RGB[k]` of an
/// `[R, G, B]` pixel: G, B, R.
pub const UG934_RGB: [usize; 3] = [1, 2, 0];

/// Packs a left/right pixel pair into the stream word.
pub fn pack(left: Rgb, right: Rgb) -> u64 {
    let view = |p: Rgb| -> u64 {
        UG934_RGB
            .iter()
            .enumerate()
            .map(|(k, &c)| (p[c] as u64) << (8 * k))
            .sum()
    };
    view(left) | view(right) << 24
}

/// Splits a stream word into (left, right).
pub fn unpack(v: u64) -> (Rgb, Rgb) {
    let view = |w: u64| -> Rgb {
        let mut p = [0u8; 3];
        for (k, &c) in UG934_RGB.iter().enumerate() {
            p[c] = (w >> (8 * k)) as u8;
        }
        p
    };
    (view(v & 0xff_ffff), view(v >> 24))
}

impl From<u64> for StereoPixel {
    fn from(v: u64) -> Self {
        let c = |k: usize| Bits::<8>::from((v >> (8 * k)) & 0xff);
        StereoPixel {
            lg: c(0),
            lb: c(1),
            lr: c(2),
            rg: c(3),
            rb: c(4),
            rr: c(5),
        }
    }
}

impl StereoPixel {
    pub fn to_u64(self) -> u64 {
        [self.lg, self.lb, self.lr, self.rg, self.rb, self.rr]
            .iter()
            .enumerate()
            .map(|(k, c)| c.to_u64() << (8 * k))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_is_ug934_round_trips_and_matches_the_struct_layout() {
        // [R, G, B]: UG934 puts G in [7:0], B in [15:8], R in [23:16].
        let (l, r) = ([1, 2, 3], [250, 251, 252]);
        let v = pack(l, r);
        assert_eq!(v, 0xfafcfb_010302);
        assert_eq!(unpack(v), (l, r));
        let p = StereoPixel::from(v);
        assert_eq!(p.to_u64(), v);
        assert_eq!((p.lr.to_u64(), p.lg.to_u64(), p.lb.to_u64()), (1, 2, 3));
        assert_eq!(
            (p.rr.to_u64(), p.rg.to_u64(), p.rb.to_u64()),
            (250, 251, 252)
        );
        // LogicStruct puts the first field at offset 0, as `pack` does.
        assert_eq!(p.get_my_offset_lg(), 0);
        assert_eq!(p.get_my_offset_lr(), 16);
        assert_eq!(p.get_my_offset_rr(), 40);
        let b: Bits<48> = p.into();
        assert_eq!(b.to_u64(), v);
    }
}
