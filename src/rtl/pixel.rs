//! The stereo pixel on the video stream: left and right RGB of the same
//! position, 48 bits.
//!
//! | bits    | field |   | bits    | field |
//! |---------|-------|---|---------|-------|
//! | [7:0]   | left R  | | [31:24] | right R |
//! | [15:8]  | left G  | | [39:32] | right G |
//! | [23:16] | left B  | | [47:40] | right B |

use rust_hdl::prelude::*;

use crate::model::frame::Rgb;

#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct StereoPixel {
    pub lr: Bits<8>,
    pub lg: Bits<8>,
    pub lb: Bits<8>,
    pub rr: Bits<8>,
    pub rg: Bits<8>,
    pub rb: Bits<8>,
}

/// Width of a [`StereoPixel`] on the stream.
pub const STEREO_PIXEL_BITS: usize = 48;

/// Packs a left/right pixel pair into the stream word.
pub fn pack(left: Rgb, right: Rgb) -> u64 {
    let mut v = 0u64;
    for (k, c) in left.iter().chain(right.iter()).enumerate() {
        v |= (*c as u64) << (8 * k);
    }
    v
}

/// Splits a stream word into (left, right).
pub fn unpack(v: u64) -> (Rgb, Rgb) {
    let c = |k: usize| ((v >> (8 * k)) & 0xff) as u8;
    ([c(0), c(1), c(2)], [c(3), c(4), c(5)])
}

impl From<u64> for StereoPixel {
    fn from(v: u64) -> Self {
        let c = |k: usize| Bits::<8>::from((v >> (8 * k)) & 0xff);
        StereoPixel {
            lr: c(0),
            lg: c(1),
            lb: c(2),
            rr: c(3),
            rg: c(4),
            rb: c(5),
        }
    }
}

impl StereoPixel {
    pub fn to_u64(self) -> u64 {
        [self.lr, self.lg, self.lb, self.rr, self.rg, self.rb]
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
    fn packing_round_trips_and_matches_the_struct_layout() {
        let (l, r) = ([1, 2, 3], [250, 251, 252]);
        let v = pack(l, r);
        assert_eq!(v, 0xfcfbfa030201);
        assert_eq!(unpack(v), (l, r));
        let p = StereoPixel::from(v);
        assert_eq!(p.to_u64(), v);
        // LogicStruct puts the first field at offset 0, as `pack` does.
        assert_eq!(p.get_my_offset_lr(), 0);
        assert_eq!(p.get_my_offset_rb(), 40);
        let b: Bits<48> = p.into();
        assert_eq!(b.to_u64(), v);
    }
}
