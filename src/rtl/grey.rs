//! A grey converter as a combinational block: `(77 R + 150 G + 29 B) >> 8`
//! with shift-adds, bit-exact with [`crate::model::grey::grey`]. Used for the
//! edge-aware up-sampler's greys (the grey + gradient block has its own,
//! pipelined).

use rust_hdl::prelude::*;

use super::pixel::StereoPixel;

#[derive(LogicBlock, Default)]
pub struct Grey {
    pub r: Signal<In, Bits<8>>,
    pub g: Signal<In, Bits<8>>,
    pub b: Signal<In, Bits<8>>,
    pub grey: Signal<Out, Bits<8>>,
    cr: Signal<Local, Bits<16>>,
    cg: Signal<Local, Bits<16>>,
    cb: Signal<Local, Bits<16>>,
    sum: Signal<Local, Bits<16>>,
}

impl Logic for Grey {
    #[hdl_gen]
    fn update(&mut self) {
        self.cr.next = bit_cast::<16, 8>(self.r.val());
        self.cg.next = bit_cast::<16, 8>(self.g.val());
        self.cb.next = bit_cast::<16, 8>(self.b.val());
        // 77 = 64 + 8 + 4 + 1, 150 = 128 + 16 + 4 + 2, 29 = 16 + 8 + 4 + 1
        self.sum.next = (self.cr.val() << 6)
            + (self.cr.val() << 3)
            + (self.cr.val() << 2)
            + self.cr.val()
            + (self.cg.val() << 7)
            + (self.cg.val() << 4)
            + (self.cg.val() << 2)
            + (self.cg.val() << 1)
            + (self.cb.val() << 4)
            + (self.cb.val() << 3)
            + (self.cb.val() << 2)
            + self.cb.val();
        self.grey.next = self.sum.val().get_bits::<8>(8);
    }
}

/// The four greys of edge-aware up-sampling for one half-resolution
/// position, packed as [`Greys`](super::greyring::Greys): the DWT's output
/// pixel (both views) and the odd input row's pixel (both views).
#[derive(LogicBlock, Default)]
pub struct SideGreys {
    pub half: Signal<In, StereoPixel>,
    pub full: Signal<In, StereoPixel>,
    pub greys: Signal<Out, Bits<32>>,
    half_l: Grey,
    half_r: Grey,
    full_l: Grey,
    full_r: Grey,
}

impl Logic for SideGreys {
    #[hdl_gen]
    fn update(&mut self) {
        self.half_l.r.next = self.half.val().lr;
        self.half_l.g.next = self.half.val().lg;
        self.half_l.b.next = self.half.val().lb;
        self.half_r.r.next = self.half.val().rr;
        self.half_r.g.next = self.half.val().rg;
        self.half_r.b.next = self.half.val().rb;
        self.full_l.r.next = self.full.val().lr;
        self.full_l.g.next = self.full.val().lg;
        self.full_l.b.next = self.full.val().lb;
        self.full_r.r.next = self.full.val().rr;
        self.full_r.g.next = self.full.val().rg;
        self.full_r.b.next = self.full.val().rb;
        self.greys.next = bit_cast::<32, 8>(self.half_l.grey.val())
            | (bit_cast::<32, 8>(self.half_r.grey.val()) << 8)
            | (bit_cast::<32, 8>(self.full_l.grey.val()) << 16)
            | (bit_cast::<32, 8>(self.full_r.grey.val()) << 24);
    }
}
