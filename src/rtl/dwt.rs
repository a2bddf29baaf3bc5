//! Stage 1: the vertical Haar DWT (approximation band), as hardware.
//!
//! Matches [`crate::model::dwt::dwt_vertical`] bit for bit: input rows 2k and
//! 2k+1 are averaged per channel, rounding down, for both views; a frame of
//! odd height passes its last row through unchanged (it pairs with itself).
//!
//! Stream: one [`StereoPixel`] per beat in raster order, `in_sof` on the first
//! pixel of a frame (it also resynchronises the position counters),
//! valid/ready on both sides. Output: `W x ceil(H/2)` pixels, `out_sof` on
//! the first of a frame, `out_eol` on the last of each row.
//!
//! Pipeline (all stages move together on `en = !out_valid || out_ready`, so
//! `in_ready` follows `out_ready` combinationally):
//! - accept: even rows are written to the line buffer at column x; every
//!   enabled cycle reads column x (the read enable holds the read data while
//!   stalled, keeping it aligned with stage 1);
//! - stage 0: the odd-row pixel (or the pass-through pixel) and its flags,
//!   while the even pixel is in the RAM's own register;
//! - stage 1: the same, with the even pixel from the RAM's output register
//!   (see [`SimpleDualPortRam::registered`]);
//! - stage 2 (output register): `(even + odd) >> 1` per channel.
//!
//! Control registers (position, valid bits) have a synchronous active-low
//! reset; data registers need none. Latency: 3 enabled cycles.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::pixel::StereoPixel;
use super::reg::Reg;

/// Largest supported frame width or height (12-bit position counters).
pub const MAX_DIM: usize = 4096;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DwtParamError {
    #[error("frame size {w}x{h} outside 1..={MAX_DIM} in each dimension")]
    Size { w: usize, h: usize },
}

#[derive(LogicBlock)]
pub struct VerticalDwt {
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
    pub out_data: Signal<Out, StereoPixel>,
    /// The odd-row (full-resolution) pixel of the pair, for edge-aware
    /// up-sampling; the row itself for the last row of an odd-height frame.
    pub out_odd: Signal<Out, StereoPixel>,
    // pipeline control
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    cy: Signal<Local, Bits<12>>,
    odd_row: Signal<Local, Bit>,
    single: Signal<Local, Bit>,
    // per-channel sums of the even and odd pixel (9 bits: no overflow)
    s_lr: Signal<Local, Bits<9>>,
    s_lg: Signal<Local, Bits<9>>,
    s_lb: Signal<Local, Bits<9>>,
    s_rr: Signal<Local, Bits<9>>,
    s_rg: Signal<Local, Bits<9>>,
    s_rb: Signal<Local, Bits<9>>,
    x: Reg<Bits<12>>,
    y: Reg<Bits<12>>,
    // stage 0: while the even pixel is in the RAM's own register
    v0: Reg<Bit>,
    pass0: Reg<Bit>,
    sof0: Reg<Bit>,
    eol0: Reg<Bit>,
    p0: Reg<StereoPixel>,
    // stage 1: the even pixel from the RAM's output register
    v1: Reg<Bit>,
    pass1: Reg<Bit>,
    sof1: Reg<Bit>,
    eol1: Reg<Bit>,
    p1: Reg<StereoPixel>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<StereoPixel>,
    oodd: Reg<StereoPixel>,
    line: SimpleDualPortRam<StereoPixel, 12>,
    last_x: Constant<Bits<12>>,
    last_y: Constant<Bits<12>>,
    first_out_y: Constant<Bits<12>>,
    odd_h: Constant<Bit>,
    _w: usize,
    _h: usize,
}

impl VerticalDwt {
    /// A DWT stage for frames of `w x h` pixels.
    pub fn new(w: usize, h: usize) -> Result<Self, DwtParamError> {
        if !(1..=MAX_DIM).contains(&w) || !(1..=MAX_DIM).contains(&h) {
            return Err(DwtParamError::Size { w, h });
        }
        Ok(VerticalDwt {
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
            out_odd: Default::default(),
            en: Default::default(),
            fire: Default::default(),
            cx: Default::default(),
            cy: Default::default(),
            odd_row: Default::default(),
            single: Default::default(),
            s_lr: Default::default(),
            s_lg: Default::default(),
            s_lb: Default::default(),
            s_rr: Default::default(),
            s_rg: Default::default(),
            s_rb: Default::default(),
            x: Default::default(),
            y: Default::default(),
            v0: Default::default(),
            pass0: Default::default(),
            sof0: Default::default(),
            eol0: Default::default(),
            p0: Default::default(),
            v1: Default::default(),
            pass1: Default::default(),
            sof1: Default::default(),
            eol1: Default::default(),
            p1: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            oodd: Default::default(),
            // a RAM needs two words; a 1-pixel-wide frame uses one
            line: SimpleDualPortRam::registered(w.max(2)),
            last_x: Constant::new((w as u64 - 1).into()),
            last_y: Constant::new((h as u64 - 1).into()),
            first_out_y: Constant::new(u64::from(h > 1).into()),
            odd_h: Constant::new(h % 2 == 1),
            _w: w,
            _h: h,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn height(&self) -> usize {
        self._h
    }
    /// Output samples per frame.
    pub fn outputs_per_frame(&self) -> usize {
        self._w * self._h.div_ceil(2)
    }

    /// Enabled cycles from an odd-row pixel's acceptance to its output.
    pub const LATENCY: usize = 3;
}

impl Logic for VerticalDwt {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x, y, v0, pass0, sof0, eol0, p0, v1, pass1, sof1, eol1, p1, ov, osof,
            oeol, od, oodd
        );
        self.line.clock.next = self.clock.val();

        // The whole pipeline moves when the output register is free or read.
        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.in_ready.next = self.en.val();
        self.fire.next = self.in_valid.val() && self.en.val();

        // Position of the offered pixel; a frame start resynchronises it.
        self.cx.next = self.x.q.val();
        self.cy.next = self.y.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
            self.cy.next = 0.into();
        }
        self.odd_row.next = self.cy.val().get_bit(0);
        // Last row of an odd-height frame: paired with itself.
        self.single.next = self.odd_h.val() && (self.cy.val() == self.last_y.val());

        // Line buffer: even rows are stored; column x is read every enabled
        // cycle, so on an odd row the even pixel arrives with stage 1.
        self.line.write_enable.next = self.fire.val() && !self.odd_row.val() && !self.single.val();
        self.line.write_address.next = self.cx.val();
        self.line.write_data.next = self.in_data.val();
        self.line.read_enable.next = self.en.val();
        self.line.read_address.next = self.cx.val();

        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                if self.cy.val() == self.last_y.val() {
                    self.y.d.next = 0.into();
                } else {
                    self.y.d.next = self.cy.val() + 1;
                }
            } else {
                self.x.d.next = self.cx.val() + 1;
                self.y.d.next = self.cy.val();
            }
        }

        // Stage 2 arithmetic: (even + odd) >> 1 per channel, 9-bit sums.
        self.s_lr.next =
            bit_cast::<9, 8>(self.line.read_data.val().lr) + bit_cast::<9, 8>(self.p1.q.val().lr);
        self.s_lg.next =
            bit_cast::<9, 8>(self.line.read_data.val().lg) + bit_cast::<9, 8>(self.p1.q.val().lg);
        self.s_lb.next =
            bit_cast::<9, 8>(self.line.read_data.val().lb) + bit_cast::<9, 8>(self.p1.q.val().lb);
        self.s_rr.next =
            bit_cast::<9, 8>(self.line.read_data.val().rr) + bit_cast::<9, 8>(self.p1.q.val().rr);
        self.s_rg.next =
            bit_cast::<9, 8>(self.line.read_data.val().rg) + bit_cast::<9, 8>(self.p1.q.val().rg);
        self.s_rb.next =
            bit_cast::<9, 8>(self.line.read_data.val().rb) + bit_cast::<9, 8>(self.p1.q.val().rb);

        if self.en.val() {
            // stage 0
            self.v0.d.next = self.fire.val() && (self.odd_row.val() || self.single.val());
            self.pass0.d.next = self.single.val();
            self.sof0.d.next = (self.cx.val() == 0) && (self.cy.val() == self.first_out_y.val());
            self.eol0.d.next = self.cx.val() == self.last_x.val();
            self.p0.d.next = self.in_data.val();
            // stage 1
            self.v1.d.next = self.v0.q.val();
            self.pass1.d.next = self.pass0.q.val();
            self.sof1.d.next = self.sof0.q.val();
            self.eol1.d.next = self.eol0.q.val();
            self.p1.d.next = self.p0.q.val();
            // stage 2: the output register
            self.ov.d.next = self.v1.q.val();
            self.osof.d.next = self.sof1.q.val();
            self.oeol.d.next = self.eol1.q.val();
            self.oodd.d.next = self.p1.q.val();
            if self.pass1.q.val() {
                self.od.d.next = self.p1.q.val();
            } else {
                self.od.d.next.lr = self.s_lr.val().get_bits::<8>(1);
                self.od.d.next.lg = self.s_lg.val().get_bits::<8>(1);
                self.od.d.next.lb = self.s_lb.val().get_bits::<8>(1);
                self.od.d.next.rr = self.s_rr.val().get_bits::<8>(1);
                self.od.d.next.rg = self.s_rg.val().get_bits::<8>(1);
                self.od.d.next.rb = self.s_rb.val().get_bits::<8>(1);
            }
        }

        // Synchronous active-low reset of the control state.
        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.y.d.next = 0.into();
            self.v0.d.next = false;
            self.v1.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
        self.out_odd.next = self.oodd.q.val();
    }
}
