//! The view multiplexer of the right-guided volume
//! ([`RightMapMode::RightGuided`](crate::config::RightMapMode::RightGuided)):
//! it lets one set of CCUs and GIFUs filter both the left-guided and the
//! right-guided cost volume, in the DWT's idle cycles.
//!
//! After the vertical DWT a half-resolution row arrives in the time of two
//! input rows, so the cost-volume chain is idle half the time. The
//! multiplexer turns each half-resolution row `k` into a *super-row* of `2W`
//! beats:
//! 1. the row itself, forward (the left-referenced pass), passed through and
//!    stored in a row buffer (block RAM);
//! 2. the same row read back in reverse (`x = W-1 .. 0`) with the two views
//!    swapped (left and right RGB, grey and gradient exchanged).
//!
//! The CVC downstream is unchanged: in pass 2 it matches the right pixel at
//! `x` against left pixels *behind* it in stream order, i.e. at `x + d`,
//! which is the right-referenced cost `C_R(x, d)`, with `cost_max` where
//! `x + d >= W`; its guidance output is then the right grey. The box sums
//! downstream are symmetric under reversal, so the filtered right volume is
//! the model's, row reversed; [`ViewDemux`](super::viewdemux::ViewDemux)
//! undoes the reversal after the WTA. Gradients are computed before the
//! multiplexer, forward, and the cost only uses `|gL - gR|`, so reversing
//! needs no sign change.
//!
//! Stream: [`GreyGradSample`] in (`W x H2`, `in_sof` on the first), the same
//! type out (`2W x H2` beats), `out_sof` on the first, `out_eol` at the end of
//! each pass (every `W` beats). `in_ready` is low during pass 2, which falls
//! in the DWT's idle row; pass 1 waits one cycle for pass 2's last read.
//! Everything moves on `en = !out_valid || out_ready`.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::dwt::MAX_DIM;
use super::grey_grad::GreyGradSample;
use super::pixel::StereoPixel;
use super::reg::Reg;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewMuxParamError {
    #[error("view multiplexer: frame width {w} outside 2..={MAX_DIM}")]
    Width { w: usize },
}

#[derive(LogicBlock)]
pub struct ViewMux {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, GreyGradSample>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, GreyGradSample>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    in_pix: Signal<Local, StereoPixel>,
    swapped_pix: Signal<Local, StereoPixel>,
    swapped: Signal<Local, GreyGradSample>,
    /// Forward column of the next input beat.
    x: Reg<Bits<12>>,
    /// In pass 2 (reading the row back).
    reverse: Reg<Bit>,
    /// Column pass 2 reads next.
    rx: Reg<Bits<12>>,
    /// A pass-2 read was issued: its word is on the RAM's output.
    r1v: Reg<Bit>,
    r1eol: Reg<Bit>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<GreyGradSample>,
    row: SimpleDualPortRam<GreyGradSample, 12>,
    last_x: Constant<Bits<12>>,
    _w: usize,
}

impl ViewMux {
    pub fn new(w: usize) -> Result<Self, ViewMuxParamError> {
        if !(2..=MAX_DIM).contains(&w) {
            return Err(ViewMuxParamError::Width { w });
        }
        Ok(ViewMux {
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
            in_pix: Default::default(),
            swapped_pix: Default::default(),
            swapped: Default::default(),
            x: Default::default(),
            reverse: Default::default(),
            rx: Default::default(),
            r1v: Default::default(),
            r1eol: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            row: SimpleDualPortRam::new(w),
            last_x: Constant::new((w as u64 - 1).into()),
            _w: w,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
}

impl Logic for ViewMux {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, x, reverse, rx, r1v, r1eol, ov, osof, oeol, od);
        self.row.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        // Pass 1 takes input only when pass 2's last word has left the RAM.
        self.in_ready.next = self.en.val() && !self.reverse.q.val() && !self.r1v.q.val();
        self.fire.next = self.in_valid.val() && self.in_ready.val();

        self.cx.next = self.x.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
        }

        // The stored word has the views exchanged.
        self.in_pix.next = self.in_data.val().pix;
        self.swapped_pix.next.lr = self.in_pix.val().rr;
        self.swapped_pix.next.lg = self.in_pix.val().rg;
        self.swapped_pix.next.lb = self.in_pix.val().rb;
        self.swapped_pix.next.rr = self.in_pix.val().lr;
        self.swapped_pix.next.rg = self.in_pix.val().lg;
        self.swapped_pix.next.rb = self.in_pix.val().lb;
        self.swapped.next.pix = self.swapped_pix.val();
        self.swapped.next.grey_l = self.in_data.val().grey_r;
        self.swapped.next.grey_r = self.in_data.val().grey_l;
        self.swapped.next.grad_l = self.in_data.val().grad_r;
        self.swapped.next.grad_r = self.in_data.val().grad_l;
        self.row.write_enable.next = self.fire.val();
        self.row.write_address.next = self.cx.val();
        self.row.write_data.next = self.swapped.val();
        self.row.read_enable.next = self.en.val();
        self.row.read_address.next = self.rx.q.val();

        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                self.reverse.d.next = true;
                self.rx.d.next = self.last_x.val();
            } else {
                self.x.d.next = self.cx.val() + 1;
            }
        }
        if self.en.val() {
            // Pass 2: one read per enabled cycle, from W-1 down to 0.
            self.r1v.d.next = self.reverse.q.val();
            self.r1eol.d.next = self.rx.q.val() == 0;
            if self.reverse.q.val() {
                if self.rx.q.val() == 0 {
                    self.reverse.d.next = false;
                } else {
                    self.rx.d.next = self.rx.q.val() - 1;
                }
            }
            // Output register: a pass-1 beat or a pass-2 word (never both).
            self.ov.d.next = self.fire.val() || self.r1v.q.val();
            self.osof.d.next = self.fire.val() && self.in_sof.val();
            self.oeol.d.next = self.r1v.q.val() && self.r1eol.q.val();
            self.od.d.next = self.row.read_data.val();
            if self.fire.val() {
                self.oeol.d.next = self.cx.val() == self.last_x.val();
                self.od.d.next = self.in_data.val();
            }
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.reverse.d.next = false;
            self.r1v.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
