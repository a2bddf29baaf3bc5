//! The view demultiplexer of the right-guided volume: the inverse of
//! [`ViewMux`](super::viewmux::ViewMux), after the WTA.
//!
//! In: one disparity per beat (the WTA's same-position winner, the `l` field
//! of its [`DisparityPair`]), in super-rows of `2W` beats: the left map's row
//! forward, then the right map's row in reverse. Out: one [`DisparityPair`]
//! `(dL(x), dR(x))` per beat, forward, `W x H2`, `out_sof`, `out_eol`.
//!
//! Two banks of two row buffers (left, right; block RAM): a writer fills one
//! bank with a super-row (the right row at addresses `W-1-j`) while a reader
//! emits the other bank forward, so a super-row of `2W` input beats costs
//! `2W` cycles and the `W` outputs overlap the next super-row. The writer
//! waits (`in_ready = 0`) only if its bank has not been emitted yet.
//! Everything moves on `en = !out_valid || out_ready`.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::disparity::DisparityPair;
use super::dwt::MAX_DIM;
use super::greyring::{GreyRing, GreyRingParamError, Greys};
use super::reg::Reg;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ViewDemuxParamError {
    #[error("view demultiplexer: frame width {w} outside 2..={MAX_DIM}")]
    Width { w: usize },
    #[error(transparent)]
    Ring(#[from] GreyRingParamError),
}

#[derive(LogicBlock)]
pub struct ViewDemux {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, DisparityPair>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, DisparityPair>,
    /// Side channel (edge-aware up-sampling only): the greys of each
    /// position, written in raster order from the DWT's output, and read out
    /// with the position's disparities on `out_greys`.
    pub side_valid: Signal<In, Bit>,
    pub side_sof: Signal<In, Bit>,
    pub side_data: Signal<In, Greys>,
    pub out_greys: Signal<Out, Greys>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    cright: Signal<Local, Bit>,
    wfull: Signal<Local, Bit>,
    rfull: Signal<Local, Bit>,
    rfire: Signal<Local, Bit>,
    wbase: Signal<Local, Bits<13>>,
    rbase: Signal<Local, Bits<13>>,
    // writer: column, pass (0 = left row, 1 = right row), bank
    x: Reg<Bits<12>>,
    right: Reg<Bit>,
    wb: Reg<Bit>,
    // a bank holds a whole super-row; its first word starts a frame
    full0: Reg<Bit>,
    full1: Reg<Bit>,
    sof0: Reg<Bit>,
    sof1: Reg<Bit>,
    // reader: column, bank, and the read issued last enabled cycle
    rx: Reg<Bits<12>>,
    rb: Reg<Bit>,
    r1v: Reg<Bit>,
    r1sof: Reg<Bit>,
    r1eol: Reg<Bit>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<DisparityPair>,
    og: Reg<Greys>,
    /// The grey ring, present with edge-aware up-sampling.
    side: Vec<GreyRing>,
    left_rows: SimpleDualPortRam<Bits<8>, 13>,
    right_rows: SimpleDualPortRam<Bits<8>, 13>,
    last_x: Constant<Bits<12>>,
    bank1: Constant<Bits<13>>,
    _w: usize,
}

impl ViewDemux {
    /// `side_rows`: slots of the grey ring (0 = no side channel).
    pub fn new(w: usize, side_rows: usize) -> Result<Self, ViewDemuxParamError> {
        if !(2..=MAX_DIM).contains(&w) {
            return Err(ViewDemuxParamError::Width { w });
        }
        Ok(ViewDemux {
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
            side_valid: Default::default(),
            side_sof: Default::default(),
            side_data: Default::default(),
            out_greys: Default::default(),
            en: Default::default(),
            fire: Default::default(),
            cx: Default::default(),
            cright: Default::default(),
            wfull: Default::default(),
            rfull: Default::default(),
            rfire: Default::default(),
            wbase: Default::default(),
            rbase: Default::default(),
            x: Default::default(),
            right: Default::default(),
            wb: Default::default(),
            full0: Default::default(),
            full1: Default::default(),
            sof0: Default::default(),
            sof1: Default::default(),
            rx: Default::default(),
            rb: Default::default(),
            r1v: Default::default(),
            r1sof: Default::default(),
            r1eol: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            og: Default::default(),
            side: if side_rows > 0 {
                vec![GreyRing::new(w, side_rows)?]
            } else {
                vec![]
            },
            left_rows: SimpleDualPortRam::new(2 * w),
            right_rows: SimpleDualPortRam::new(2 * w),
            last_x: Constant::new((w as u64 - 1).into()),
            bank1: Constant::new((w as u64).into()),
            _w: w,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
}

impl Logic for ViewDemux {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x, right, wb, full0, full1, sof0, sof1, rx, rb, r1v, r1sof, r1eol, ov,
            osof, oeol, od, og
        );
        self.left_rows.clock.next = self.clock.val();
        self.right_rows.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();

        // Writer.
        self.wfull.next = self.full0.q.val();
        self.wbase.next = 0.into();
        if self.wb.q.val() {
            self.wfull.next = self.full1.q.val();
            self.wbase.next = self.bank1.val();
        }
        self.in_ready.next = !self.wfull.val();
        self.fire.next = self.in_valid.val() && !self.wfull.val();
        self.cx.next = self.x.q.val();
        self.cright.next = self.right.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
            self.cright.next = false;
        }
        self.left_rows.write_enable.next = self.fire.val() && !self.cright.val();
        self.left_rows.write_address.next = self.wbase.val() + bit_cast::<13, 12>(self.cx.val());
        self.left_rows.write_data.next = self.in_data.val().l;
        self.right_rows.write_enable.next = self.fire.val() && self.cright.val();
        self.right_rows.write_address.next =
            self.wbase.val() + bit_cast::<13, 12>(self.last_x.val() - self.cx.val());
        self.right_rows.write_data.next = self.in_data.val().l;
        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                self.right.d.next = !self.cright.val();
                if self.cright.val() {
                    // The super-row is complete: hand the bank to the reader.
                    self.wb.d.next = !self.wb.q.val();
                    if self.wb.q.val() {
                        self.full1.d.next = true;
                    } else {
                        self.full0.d.next = true;
                    }
                }
            } else {
                self.x.d.next = self.cx.val() + 1;
                self.right.d.next = self.cright.val();
            }
            if !self.cright.val() && self.cx.val() == 0 {
                if self.wb.q.val() {
                    self.sof1.d.next = self.in_sof.val();
                } else {
                    self.sof0.d.next = self.in_sof.val();
                }
            }
        }

        // Reader: one read per enabled cycle from a full bank, forward.
        self.rfull.next = self.full0.q.val();
        self.rbase.next = 0.into();
        if self.rb.q.val() {
            self.rfull.next = self.full1.q.val();
            self.rbase.next = self.bank1.val();
        }
        self.rfire.next = self.en.val() && self.rfull.val();
        // The side channel reads with the reader (same enable, same step).
        for i in 0..self.side.len() {
            self.side[i].clock.next = self.clock.val();
            self.side[i].reset_n.next = self.reset_n.val();
            self.side[i].in_valid.next = self.side_valid.val();
            self.side[i].in_sof.next = self.side_sof.val();
            self.side[i].in_data.next = self.side_data.val();
            self.side[i].rd_en.next = self.en.val();
            self.side[i].rd_step.next = self.rfire.val();
        }

        self.left_rows.read_enable.next = self.en.val();
        self.right_rows.read_enable.next = self.en.val();
        self.left_rows.read_address.next = self.rbase.val() + bit_cast::<13, 12>(self.rx.q.val());
        self.right_rows.read_address.next = self.rbase.val() + bit_cast::<13, 12>(self.rx.q.val());
        if self.en.val() {
            self.r1v.d.next = self.rfull.val();
            self.r1eol.d.next = self.rx.q.val() == self.last_x.val();
            self.r1sof.d.next = (self.rx.q.val() == 0) && self.sof0.q.val();
            if self.rb.q.val() {
                self.r1sof.d.next = (self.rx.q.val() == 0) && self.sof1.q.val();
            }
        }
        if self.rfire.val() {
            if self.rx.q.val() == self.last_x.val() {
                self.rx.d.next = 0.into();
                self.rb.d.next = !self.rb.q.val();
                // The writer never completes the bank being emitted.
                if self.rb.q.val() {
                    self.full1.d.next = false;
                } else {
                    self.full0.d.next = false;
                }
            } else {
                self.rx.d.next = self.rx.q.val() + 1;
            }
        }
        if self.en.val() {
            self.ov.d.next = self.r1v.q.val();
            self.osof.d.next = self.r1sof.q.val();
            self.oeol.d.next = self.r1eol.q.val();
            self.od.d.next.l = self.left_rows.read_data.val();
            self.od.d.next.r = self.right_rows.read_data.val();
            self.og.d.next = 0.into();
            for i in 0..self.side.len() {
                self.og.d.next = self.side[i].rd_data.val();
            }
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.right.d.next = false;
            self.wb.d.next = false;
            self.full0.d.next = false;
            self.full1.d.next = false;
            self.rx.d.next = 0.into();
            self.rb.d.next = false;
            self.r1v.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
        self.out_greys.next = self.og.q.val();
    }
}
