//! Word types of the disparity half of the core.
//!
//! [`DisparityPair`]: the left and right disparity of the same position, as
//! the up-sampler and the LR check take them (16 bits: left in `[7:0]`, right
//! in `[15:8]`). [`Col3`]: a sorted column of three disparities (the median's
//! network state).

use rust_hdl::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct DisparityPair {
    pub l: Bits<8>,
    pub r: Bits<8>,
}

/// Width of a [`DisparityPair`] on the stream.
pub const DISPARITY_PAIR_BITS: usize = 16;

/// Packs (left, right) into the stream word.
pub fn pack_pair(l: u8, r: u8) -> u64 {
    l as u64 | (r as u64) << 8
}

/// Splits a stream word into (left, right).
pub fn unpack_pair(v: u64) -> (u8, u8) {
    ((v & 0xff) as u8, ((v >> 8) & 0xff) as u8)
}

/// Three disparities sorted: lo <= mi <= hi.
#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct Col3 {
    pub lo: Bits<8>,
    pub mi: Bits<8>,
    pub hi: Bits<8>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_packing_matches_the_struct_layout() {
        let v = pack_pair(7, 250);
        assert_eq!(v, 0xfa07);
        assert_eq!(unpack_pair(v), (7, 250));
        let p = DisparityPair {
            l: 7.into(),
            r: 250.into(),
        };
        assert_eq!(p.get_my_offset_l(), 0);
        assert_eq!(p.get_my_offset_r(), 8);
        let b: Bits<16> = p.into();
        assert_eq!(b.to_u64(), v);
    }
}
