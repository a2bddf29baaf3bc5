//! The core's AXI4-Stream video input: frame synchronisation against the
//! configured W x H, exactly as `model::framing::frame_beats` specifies.
//!
//! Positions come from counters, not from `tlast`. A misplaced `tlast` only
//! counts a framing error. A `tuser` in the middle of a frame parks its beat in
//! a holding register, completes the cut frame with zero pixels, and then
//! starts the new frame with the parked beat. Beats outside a frame (before the
//! first `tuser`, or after a complete frame) are dropped. `tready` depends only
//! on internal state and the output handshake, never on `tuser` or `tdata`.

use rust_hdl::prelude::*;

use super::pixel::StereoPixel;
use super::reg::Reg;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FrameParamError {
    #[error("frame {w}x{h} outside 1..=4096 in each dimension")]
    Size { w: usize, h: usize },
}

#[derive(LogicBlock)]
pub struct FrameSync {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub s_tvalid: Signal<In, Bit>,
    pub s_tready: Signal<Out, Bit>,
    pub s_tdata: Signal<In, StereoPixel>,
    pub s_tuser: Signal<In, Bit>,
    pub s_tlast: Signal<In, Bit>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_data: Signal<Out, StereoPixel>,
    /// Number of misplaced `tlast`s seen (wraps).
    pub tlast_errors: Signal<Out, Bits<16>>,
    en: Signal<Local, Bit>,
    beat: Signal<Local, Bit>,
    emit: Signal<Local, Bit>,
    emit_sof: Signal<Local, Bit>,
    emit_data: Signal<Local, StereoPixel>,
    at_start: Signal<Local, Bit>,
    at_end: Signal<Local, Bit>,
    exp_last: Signal<Local, Bit>,
    active: Reg<Bit>,
    pad: Reg<Bit>,
    held_valid: Reg<Bit>,
    held: Reg<StereoPixel>,
    x: Reg<Bits<12>>,
    y: Reg<Bits<12>>,
    errors: Reg<Bits<16>>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    od: Reg<StereoPixel>,
    last_x: Constant<Bits<12>>,
    last_y: Constant<Bits<12>>,
    zero: Constant<StereoPixel>,
}

impl FrameSync {
    pub fn new(w: usize, h: usize) -> Result<Self, FrameParamError> {
        if !(1..=4096).contains(&w) || !(1..=4096).contains(&h) {
            return Err(FrameParamError::Size { w, h });
        }
        Ok(FrameSync {
            clock: Default::default(),
            reset_n: Default::default(),
            s_tvalid: Default::default(),
            s_tready: Default::default(),
            s_tdata: Default::default(),
            s_tuser: Default::default(),
            s_tlast: Default::default(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_data: Default::default(),
            tlast_errors: Default::default(),
            en: Default::default(),
            beat: Default::default(),
            emit: Default::default(),
            emit_sof: Default::default(),
            emit_data: Default::default(),
            at_start: Default::default(),
            at_end: Default::default(),
            exp_last: Default::default(),
            active: Default::default(),
            pad: Default::default(),
            held_valid: Default::default(),
            held: Default::default(),
            x: Default::default(),
            y: Default::default(),
            errors: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            od: Default::default(),
            last_x: Constant::new((w as u64 - 1).into()),
            last_y: Constant::new((h as u64 - 1).into()),
            zero: Constant::new(StereoPixel::default()),
        })
    }
}

impl Logic for FrameSync {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, active, pad, held_valid, held, x, y, errors, ov, osof, od);

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        // While padding a cut frame or releasing the parked beat, take no input.
        self.s_tready.next = self.en.val() && !self.pad.q.val() && !self.held_valid.q.val();
        self.beat.next =
            self.s_tvalid.val() && self.en.val() && !self.pad.q.val() && !self.held_valid.q.val();
        self.at_start.next = (self.x.q.val() == 0) && (self.y.q.val() == 0);
        self.at_end.next =
            (self.x.q.val() == self.last_x.val()) && (self.y.q.val() == self.last_y.val());

        // What goes out this cycle (one pixel per enabled cycle at most).
        self.exp_last.next = false;
        self.emit.next = false;
        self.emit_sof.next = false;
        self.emit_data.next = self.s_tdata.val();
        if self.pad.q.val() {
            self.emit.next = self.en.val();
            self.emit_data.next = self.zero.val();
        } else if self.held_valid.q.val() {
            self.emit.next = self.en.val();
            self.emit_sof.next = true;
            self.emit_data.next = self.held.q.val();
        } else if self.beat.val() {
            if self.s_tuser.val() {
                if self.active.q.val() && !self.at_start.val() {
                    // A cut frame: park the beat, pad the frame first.
                    self.held.d.next = self.s_tdata.val();
                    self.held_valid.d.next = true;
                    self.pad.d.next = true;
                } else {
                    self.emit.next = true;
                    self.emit_sof.next = true;
                }
            } else if self.active.q.val() {
                self.emit.next = true;
            }
            if self.s_tuser.val() || self.active.q.val() {
                // tlast must mark the last column of the row the beat lands on
                // (column 0 for a frame's first beat, parked or not).
                self.exp_last.next = self.x.q.val() == self.last_x.val();
                if self.s_tuser.val() {
                    self.exp_last.next = self.last_x.val() == 0;
                }
                if self.s_tlast.val() != self.exp_last.val() {
                    self.errors.d.next = self.errors.q.val() + 1;
                }
            }
        }
        if self.emit.val() && self.emit_sof.val() {
            // The parked (or fresh) first pixel of a frame: counters start at 0.
            self.active.d.next = true;
            self.held_valid.d.next = false;
        }

        // Position counters advance on every emitted pixel.
        if self.emit.val() {
            if self.emit_sof.val() {
                self.x.d.next = 1.into();
                self.y.d.next = 0.into();
                if self.last_x.val() == 0 {
                    self.x.d.next = 0.into();
                    self.y.d.next = 1.into();
                    if self.last_y.val() == 0 {
                        self.y.d.next = 0.into();
                        self.active.d.next = false;
                    }
                }
            } else if self.at_end.val() {
                self.x.d.next = 0.into();
                self.y.d.next = 0.into();
                self.active.d.next = false;
                self.pad.d.next = false;
            } else if self.x.q.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                self.y.d.next = self.y.q.val() + 1;
            } else {
                self.x.d.next = self.x.q.val() + 1;
            }
        }

        if self.en.val() {
            self.ov.d.next = self.emit.val();
            self.osof.d.next = self.emit_sof.val();
            self.od.d.next = self.emit_data.val();
        }

        if !self.reset_n.val() {
            self.active.d.next = false;
            self.pad.d.next = false;
            self.held_valid.d.next = false;
            self.x.d.next = 0.into();
            self.y.d.next = 0.into();
            self.errors.d.next = 0.into();
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_data.next = self.od.q.val();
        self.tlast_errors.next = self.errors.q.val();
    }
}
