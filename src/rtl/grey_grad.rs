//! Stage 2: grey conversion and x-gradient of both views, as hardware.
//!
//! Matches [`crate::model::grey::grey`] and [`crate::model::grey::gradient_x`]
//! bit for bit: `grey = (77 R + 150 G + 29 B) >> 8` (shift-adds, no
//! multiplier) and `grad(x) = g(min(x+1, W-1)) - g(max(x-1, 0))`, signed
//! 9 bits, per view.
//!
//! Stream: one [`StereoPixel`] per beat in raster order (the `W x H2` frame
//! after the DWT), `in_sof` on the first pixel of a frame (it also resets the
//! x counter), valid/ready on both sides. Output: one [`GreyGradSample`] per
//! input pixel, in the same order, `out_sof` on the first of a frame (the
//! input's `in_sof`, passed along), `out_eol` on the last of each row.
//!
//! Lag: 1 sample (the output at x needs g(x+1)). The last output of a row
//! uses the replicated end instead: it leaves together with the next row's
//! first sample (which produces no output of its own), or by itself as soon
//! as the pipeline would otherwise idle, so a row never waits for the next
//! one and a frame's tail needs no extra cycles; `in_ready` is never dropped
//! for it. A frame cut mid-row by `in_sof` loses the output of its last
//! sample (whose x+1 never came).
//!
//! Pipeline (all stages move together on `en = !out_valid || out_ready`):
//! - stage 1: the pixel and the weighted channels (`77 R` etc., shift-adds);
//! - stage 2: the greys;
//! - window + output register: the sample at x-1 and the grey at x-2 are
//!   held, and the output for x-1 is formed when x is in stage 2.
//!
//! Latency: an input beat's own output (its gradient needs x+1) is in the
//! output register 3 enabled cycles after x+1 was accepted.

use rust_hdl::prelude::*;

use super::dwt::MAX_DIM;
use super::pixel::StereoPixel;
use super::reg::Reg;

/// One output sample: both views' RGB, grey and x-gradient. 82 bits.
///
/// | bits    | field |
/// |---------|-------|
/// | [47:0]  | `pix`: the [`StereoPixel`] |
/// | [55:48] | `grey_l` |
/// | [63:56] | `grey_r` |
/// | [72:64] | `grad_l`: two's complement, -255..=255 |
/// | [81:73] | `grad_r` |
#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct GreyGradSample {
    pub pix: StereoPixel,
    pub grey_l: Bits<8>,
    pub grey_r: Bits<8>,
    pub grad_l: Bits<9>,
    pub grad_r: Bits<9>,
}

/// Width of a [`GreyGradSample`] on the stream.
pub const GREY_GRAD_BITS: usize = 82;

impl GreyGradSample {
    /// The stream word as two 64-bit values (bits 0..64, 64..82), the way
    /// the Verilator harness carries it.
    pub fn to_words(self) -> [u64; 2] {
        let b: Bits<82> = self.into();
        [b.get_bits::<64>(0).to_u64(), b.get_bits::<18>(64).to_u64()]
    }

    /// The stream word of the model's values (gradients as signed numbers).
    pub fn pack(pix: u64, grey: [u8; 2], grad: [i16; 2]) -> [u64; 2] {
        let g9 = |v: i16| (v as u64) & 0x1ff;
        let lo = pix | (grey[0] as u64) << 48 | (grey[1] as u64) << 56;
        let hi = g9(grad[0]) | g9(grad[1]) << 9;
        [lo, hi]
    }

    /// Splits the stream word into (pixel word, greys, gradients).
    pub fn unpack(w: [u64; 2]) -> (u64, [u8; 2], [i16; 2]) {
        let s9 = |v: u64| (((v & 0x1ff) << 7) as u16 as i16) >> 7;
        (
            w[0] & 0xffff_ffff_ffff,
            [(w[0] >> 48) as u8, (w[0] >> 56) as u8],
            [s9(w[1]), s9(w[1] >> 9)],
        )
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GreyGradParamError {
    #[error("frame width {w} outside 1..={MAX_DIM}")]
    Width { w: usize },
}

#[derive(LogicBlock)]
pub struct GreyGrad {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, StereoPixel>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, GreyGradSample>,
    // pipeline control
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    // channels widened for the shift-adds
    c_lr: Signal<Local, Bits<16>>,
    c_lg: Signal<Local, Bits<16>>,
    c_lb: Signal<Local, Bits<16>>,
    c_rr: Signal<Local, Bits<16>>,
    c_rg: Signal<Local, Bits<16>>,
    c_rb: Signal<Local, Bits<16>>,
    // greys of stage 1's weighted channels (16-bit sums, no overflow:
    // 256 * 255 at most)
    sum_l: Signal<Local, Bits<16>>,
    sum_r: Signal<Local, Bits<16>>,
    // output stage: normal output (x-1 while x is in stage 2) or the row's
    // last output (replicated end)
    normal: Signal<Local, Bit>,
    flush: Signal<Local, Bit>,
    next_l: Signal<Local, Bits<8>>,
    next_r: Signal<Local, Bits<8>>,
    x: Reg<Bits<12>>,
    // stage 1
    v1: Reg<Bit>,
    sof1: Reg<Bit>,
    first1: Reg<Bit>,
    last1: Reg<Bit>,
    p1: Reg<StereoPixel>,
    w_lr: Reg<Bits<16>>,
    w_lg: Reg<Bits<16>>,
    w_lb: Reg<Bits<16>>,
    w_rr: Reg<Bits<16>>,
    w_rg: Reg<Bits<16>>,
    w_rb: Reg<Bits<16>>,
    // stage 2
    v2: Reg<Bit>,
    sof2: Reg<Bit>,
    first2: Reg<Bit>,
    last2: Reg<Bit>,
    p2: Reg<StereoPixel>,
    g2l: Reg<Bits<8>>,
    g2r: Reg<Bits<8>>,
    // window: the sample before stage 2's (pixel, greys, sof) and the grey
    // before that; `pend`: the held sample is its row's last, not yet output
    pa: Reg<StereoPixel>,
    gal: Reg<Bits<8>>,
    gar: Reg<Bits<8>>,
    sofa: Reg<Bit>,
    pend: Reg<Bit>,
    gbl: Reg<Bits<8>>,
    gbr: Reg<Bits<8>>,
    // output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<GreyGradSample>,
    last_x: Constant<Bits<12>>,
    _w: usize,
}

impl GreyGrad {
    /// A grey + gradient stage for rows of `w` pixels. (It needs no frame
    /// height: nothing in it reaches across rows.)
    pub fn new(w: usize) -> Result<Self, GreyGradParamError> {
        if !(1..=MAX_DIM).contains(&w) {
            return Err(GreyGradParamError::Width { w });
        }
        Ok(GreyGrad {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_data: Default::default(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_eol: Default::default(),
            out_data: Default::default(),
            en: Default::default(),
            fire: Default::default(),
            cx: Default::default(),
            c_lr: Default::default(),
            c_lg: Default::default(),
            c_lb: Default::default(),
            c_rr: Default::default(),
            c_rg: Default::default(),
            c_rb: Default::default(),
            sum_l: Default::default(),
            sum_r: Default::default(),
            normal: Default::default(),
            flush: Default::default(),
            next_l: Default::default(),
            next_r: Default::default(),
            x: Default::default(),
            v1: Default::default(),
            sof1: Default::default(),
            first1: Default::default(),
            last1: Default::default(),
            p1: Default::default(),
            w_lr: Default::default(),
            w_lg: Default::default(),
            w_lb: Default::default(),
            w_rr: Default::default(),
            w_rg: Default::default(),
            w_rb: Default::default(),
            v2: Default::default(),
            sof2: Default::default(),
            first2: Default::default(),
            last2: Default::default(),
            p2: Default::default(),
            g2l: Default::default(),
            g2r: Default::default(),
            pa: Default::default(),
            gal: Default::default(),
            gar: Default::default(),
            sofa: Default::default(),
            pend: Default::default(),
            gbl: Default::default(),
            gbr: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            last_x: Constant::new((w as u64 - 1).into()),
            _w: w,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
}

impl Logic for GreyGrad {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x, v1, sof1, first1, last1, p1, w_lr, w_lg, w_lb, w_rr, w_rg, w_rb, v2,
            sof2, first2, last2, p2, g2l, g2r, pa, gal, gar, sofa, pend, gbl, gbr, ov, osof, oeol,
            od
        );

        // The whole pipeline moves when the output register is free or read.
        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.in_ready.next = self.en.val();
        self.fire.next = self.in_valid.val() && self.en.val();

        // Position of the offered pixel; a frame start resynchronises it.
        self.cx.next = self.x.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
        }
        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
            } else {
                self.x.d.next = self.cx.val() + 1;
            }
        }

        // Weighted channels: 77 = 64+8+4+1, 150 = 128+16+4+2, 29 = 16+8+4+1.
        self.c_lr.next = bit_cast::<16, 8>(self.in_data.val().lr);
        self.c_lg.next = bit_cast::<16, 8>(self.in_data.val().lg);
        self.c_lb.next = bit_cast::<16, 8>(self.in_data.val().lb);
        self.c_rr.next = bit_cast::<16, 8>(self.in_data.val().rr);
        self.c_rg.next = bit_cast::<16, 8>(self.in_data.val().rg);
        self.c_rb.next = bit_cast::<16, 8>(self.in_data.val().rb);

        // Stage 2 greys from stage 1's weighted channels.
        self.sum_l.next = self.w_lr.q.val() + self.w_lg.q.val() + self.w_lb.q.val();
        self.sum_r.next = self.w_rr.q.val() + self.w_rg.q.val() + self.w_rb.q.val();

        // Output stage. Stage 2 at x >= 1 gives the output for x-1; a held
        // row-end sample goes out when stage 2 has nothing for the slot (the
        // next row's first sample, or no sample).
        self.normal.next = self.v2.q.val() && !self.first2.q.val();
        self.flush.next = self.pend.q.val() && !self.normal.val();
        self.next_l.next = self.gal.q.val();
        self.next_r.next = self.gar.q.val();
        if self.normal.val() {
            self.next_l.next = self.g2l.q.val();
            self.next_r.next = self.g2r.q.val();
        }

        if self.en.val() {
            // stage 1
            self.v1.d.next = self.fire.val();
            self.sof1.d.next = self.in_sof.val();
            self.first1.d.next = self.cx.val() == 0;
            self.last1.d.next = self.cx.val() == self.last_x.val();
            self.p1.d.next = self.in_data.val();
            self.w_lr.d.next = (self.c_lr.val() << 6)
                + (self.c_lr.val() << 3)
                + (self.c_lr.val() << 2)
                + self.c_lr.val();
            self.w_lg.d.next = (self.c_lg.val() << 7)
                + (self.c_lg.val() << 4)
                + (self.c_lg.val() << 2)
                + (self.c_lg.val() << 1);
            self.w_lb.d.next = (self.c_lb.val() << 4)
                + (self.c_lb.val() << 3)
                + (self.c_lb.val() << 2)
                + self.c_lb.val();
            self.w_rr.d.next = (self.c_rr.val() << 6)
                + (self.c_rr.val() << 3)
                + (self.c_rr.val() << 2)
                + self.c_rr.val();
            self.w_rg.d.next = (self.c_rg.val() << 7)
                + (self.c_rg.val() << 4)
                + (self.c_rg.val() << 2)
                + (self.c_rg.val() << 1);
            self.w_rb.d.next = (self.c_rb.val() << 4)
                + (self.c_rb.val() << 3)
                + (self.c_rb.val() << 2)
                + self.c_rb.val();
            // stage 2
            self.v2.d.next = self.v1.q.val();
            self.sof2.d.next = self.sof1.q.val();
            self.first2.d.next = self.first1.q.val();
            self.last2.d.next = self.last1.q.val();
            self.p2.d.next = self.p1.q.val();
            self.g2l.d.next = self.sum_l.val().get_bits::<8>(8);
            self.g2r.d.next = self.sum_r.val().get_bits::<8>(8);
            // window: stage 2's sample becomes the held one; the grey before
            // it is the held grey, or its own at a row start (replication)
            if self.v2.q.val() {
                self.pa.d.next = self.p2.q.val();
                self.gal.d.next = self.g2l.q.val();
                self.gar.d.next = self.g2r.q.val();
                self.sofa.d.next = self.sof2.q.val();
                self.pend.d.next = self.last2.q.val();
                if self.first2.q.val() {
                    self.gbl.d.next = self.g2l.q.val();
                    self.gbr.d.next = self.g2r.q.val();
                } else {
                    self.gbl.d.next = self.gal.q.val();
                    self.gbr.d.next = self.gar.q.val();
                }
            } else if self.flush.val() {
                self.pend.d.next = false;
            }
            // output register: the held sample with g(x+1) - g(x-1)
            self.ov.d.next = self.normal.val() || self.flush.val();
            self.osof.d.next = self.sofa.q.val();
            self.oeol.d.next = self.flush.val();
            self.od.d.next.pix = self.pa.q.val();
            self.od.d.next.grey_l = self.gal.q.val();
            self.od.d.next.grey_r = self.gar.q.val();
            self.od.d.next.grad_l =
                bit_cast::<9, 8>(self.next_l.val()) - bit_cast::<9, 8>(self.gbl.q.val());
            self.od.d.next.grad_r =
                bit_cast::<9, 8>(self.next_r.val()) - bit_cast::<9, 8>(self.gbr.q.val());
        }

        // Synchronous active-low reset of the control state.
        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.v1.d.next = false;
            self.v2.d.next = false;
            self.pend.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
