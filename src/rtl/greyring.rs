//! The grey side channel of edge-aware up-sampling: for every
//! half-resolution position `(x, k)` it keeps the four greys the up-sampler
//! compares (both views' half-resolution grey of row `k` and full-resolution
//! grey of row `2k+1`) from the DWT's output until the disparities of that
//! position leave the WTA, many rows later.
//!
//! A ring of `rows` row slots in block RAM (`rows * W` words of 32 bits),
//! written in raster order by the producer and read in raster order by the
//! consumer, who issues one read per position (`rd_step`) with its own
//! read enable (`rd_en`), so the word arrives exactly like the consumer's
//! own RAM reads. Both sides count positions continuously across frames; the
//! producer's `in_sof` only re-aligns its column.
//!
//! There is no handshake back to the producer: a producer-side ready would
//! put a combinational path through the core's glue into the grey + gradient
//! block (a loop to Verilator). Instead the core sizes `rows` above the
//! number of rows that can be in flight between the producer and the
//! consumer (the pipeline's own buffers bound it, see `rtl::core`), so a
//! slot is never overwritten before it is read.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::dwt::MAX_DIM;
use super::reg::Reg;

/// The four greys of one position: `[7:0]` left half-resolution,
/// `[15:8]` right half-resolution, `[23:16]` left full-resolution (row
/// `2k+1`), `[31:24]` right full-resolution.
pub type Greys = Bits<32>;

/// Address width of the ring (`rows * W <= 2^16`).
pub const RING_ADDRESS_BITS: usize = 16;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GreyRingParamError {
    #[error("grey ring: {rows} rows of {w} words do not fit 2^{RING_ADDRESS_BITS} (width 2..={MAX_DIM}, rows >= 2)")]
    Size { w: usize, rows: usize },
}

#[derive(LogicBlock)]
pub struct GreyRing {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Greys>,
    pub rd_en: Signal<In, Bit>,
    pub rd_step: Signal<In, Bit>,
    pub rd_data: Signal<Out, Greys>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    w_row_end: Signal<Local, Bit>,
    r_row_end: Signal<Local, Bit>,
    x: Reg<Bits<12>>,
    wbase: Reg<Bits<16>>,
    rx: Reg<Bits<12>>,
    rbase: Reg<Bits<16>>,
    ram: SimpleDualPortRam<Greys, 16>,
    last_x: Constant<Bits<12>>,
    w_const: Constant<Bits<16>>,
    last_base: Constant<Bits<16>>,
    _w: usize,
    _rows: usize,
}

impl GreyRing {
    pub fn new(w: usize, rows: usize) -> Result<Self, GreyRingParamError> {
        if !(2..=MAX_DIM).contains(&w) || !(2..=200).contains(&rows) || rows * w > 1 << 16 {
            return Err(GreyRingParamError::Size { w, rows });
        }
        Ok(GreyRing {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_sof: Default::default(),
            in_data: Default::default(),
            rd_en: Default::default(),
            rd_step: Default::default(),
            rd_data: Default::default(),
            fire: Default::default(),
            cx: Default::default(),
            w_row_end: Default::default(),
            r_row_end: Default::default(),
            x: Default::default(),
            wbase: Default::default(),
            rx: Default::default(),
            rbase: Default::default(),
            ram: SimpleDualPortRam::new(rows * w),
            last_x: Constant::new((w as u64 - 1).into()),
            w_const: Constant::new((w as u64).into()),
            last_base: Constant::new((((rows - 1) * w) as u64).into()),
            _w: w,
            _rows: rows,
        })
    }
}

impl Logic for GreyRing {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, x, wbase, rx, rbase);
        self.ram.clock.next = self.clock.val();

        self.fire.next = self.in_valid.val();
        self.cx.next = self.x.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
        }
        self.ram.write_enable.next = self.fire.val();
        self.ram.write_address.next = self.wbase.q.val() + bit_cast::<16, 12>(self.cx.val());
        self.ram.write_data.next = self.in_data.val();
        self.ram.read_enable.next = self.rd_en.val();
        self.ram.read_address.next = self.rbase.q.val() + bit_cast::<16, 12>(self.rx.q.val());

        self.w_row_end.next = self.fire.val() && (self.cx.val() == self.last_x.val());
        if self.fire.val() {
            self.x.d.next = self.cx.val() + 1;
        }
        if self.w_row_end.val() {
            self.x.d.next = 0.into();
            self.wbase.d.next = self.wbase.q.val() + self.w_const.val();
            if self.wbase.q.val() == self.last_base.val() {
                self.wbase.d.next = 0.into();
            }
        }
        self.r_row_end.next = self.rd_step.val() && (self.rx.q.val() == self.last_x.val());
        if self.rd_step.val() {
            self.rx.d.next = self.rx.q.val() + 1;
        }
        if self.r_row_end.val() {
            self.rx.d.next = 0.into();
            self.rbase.d.next = self.rbase.q.val() + self.w_const.val();
            if self.rbase.q.val() == self.last_base.val() {
                self.rbase.d.next = 0.into();
            }
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.wbase.d.next = 0.into();
            self.rx.d.next = 0.into();
            self.rbase.d.next = 0.into();
        }
        self.rd_data.next = self.ram.read_data.val();
    }
}
