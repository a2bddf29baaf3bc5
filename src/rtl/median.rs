//! Stage 7b: the 3x3 median of the disparity map, as hardware.
//!
//! Matches [`crate::model::median::median`] with `k = 3` bit for bit: rows
//! and columns are clamped (edge replication), and the network is the
//! model's: sort each column of three, then
//! `med3(max of the lows, med3 of the middles, min of the highs)`.
//!
//! Stream: one disparity (u8) per beat in raster order over `W x H`, `in_sof`
//! on the first pixel of a frame (it resynchronises the position), valid/ready
//! on both sides. Output: `W x H` disparities, `out_sof` on the first of a
//! frame, `out_eol` on the last of each row.
//!
//! Schedule. The block walks *steps* `(x, y)`: rows `y = 0..H` take one input
//! beat per step; the virtual row `y = H` (the bottom row replicated) and the
//! single step `(0, H+1)` need none (the tail: `in_ready = 0` then). Step
//! `(x, y)` with `1 <= y <= H` forms the sorted column `x` of output row
//! `y - 1`, and emits output `(x - 1, y - 1)`, or at `x = 0` the last pixel
//! `(W - 1, y - 2)` of the row before: the horizontal window lag of one
//! sample runs on across row ends, so rows cost no extra cycle. The lag is
//! one row and one sample; a frame costs `W*H + W + 1` steps.
//!
//! Line buffers: two block RAMs, row `y` is written into RAM `y % 2` at `x`
//! while both are read at `x`: RAM `(y+1) % 2` gives row `y - 1`, RAM `y % 2`
//! gives row `y - 2` (read-first: the old word of the address being written,
//! which [`SimpleDualPortRam`] guarantees).
//!
//! Pipeline, all moving on `en = !out_valid || out_ready`: step (RAM read,
//! write) -> stage 0 (the RAM's own register) -> stage 1 (RAM data from its
//! output register, row flags) -> stage 1b (the column's first
//! compare-exchange) -> stage 2 (sorted column) -> stage 3 (max of lows, med3
//! of middles, min of highs) -> output register (med3). Every stage has at
//! most two compare-exchanges (6 LUT levels). Latency: 6 enabled cycles
//! after the step that emits the sample, so output `(0, 0)` leaves `W + 7`
//! cycles after the frame's first beat ([`Median3::LATENCY`]).
//! Control registers have a synchronous active-low reset; data registers none.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::disparity::Col3;
use super::reg::Reg;

/// Largest supported frame width or height.
pub const MAX_DIM: usize = 4096;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MedianParamError {
    #[error("median: frame size {w}x{h} outside 1..={MAX_DIM} in each dimension")]
    Size { w: usize, h: usize },
}

#[derive(LogicBlock)]
pub struct Median3 {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Bits<8>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, Bits<8>>,
    // step control
    en: Signal<Local, Bit>,
    virt: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    step: Signal<Local, Bit>,
    cx: Signal<Local, Bits<13>>,
    cy: Signal<Local, Bits<13>>,
    bank: Signal<Local, Bit>,
    x: Reg<Bits<13>>,
    y: Reg<Bits<13>>,
    /// `y >= H` (the tail rows), kept beside `y` so that no path starts with
    /// a row comparison.
    vrow: Reg<Bit>,
    // stage 0: the step's flags and input, while the RAM reads
    v0: Reg<Bit>,
    e0: Reg<Bit>,
    first0: Reg<Bit>,
    top0: Reg<Bit>,
    bot0: Reg<Bit>,
    bank0: Reg<Bit>,
    sof0: Reg<Bit>,
    eol0: Reg<Bit>,
    d0: Reg<Bits<8>>,
    // stage 1: the RAM words arrive from its output register
    v1: Reg<Bit>,
    e1: Reg<Bit>,
    first1: Reg<Bit>,
    top1: Reg<Bit>,
    bot1: Reg<Bit>,
    bank1: Reg<Bit>,
    sof1: Reg<Bit>,
    eol1: Reg<Bit>,
    d1: Reg<Bits<8>>,
    // column sort, first compare-exchange (stage 1 -> 1b)
    up: Signal<Local, Bits<8>>,
    mid: Signal<Local, Bits<8>>,
    dn: Signal<Local, Bits<8>>,
    lo1: Signal<Local, Bits<8>>,
    hi1: Signal<Local, Bits<8>>,
    // stage 1b: the sorted pair and the third sample
    v1b: Reg<Bit>,
    e1b: Reg<Bit>,
    first1b: Reg<Bit>,
    sof1b: Reg<Bit>,
    eol1b: Reg<Bit>,
    lo1b: Reg<Bits<8>>,
    hi1b: Reg<Bits<8>>,
    dn1b: Reg<Bits<8>>,
    // column sort, the other two compare-exchanges (stage 1b -> 2)
    m2: Signal<Local, Bits<8>>,
    col: Signal<Local, Col3>,
    // stage 2: the sorted column
    v2: Reg<Bit>,
    e2: Reg<Bit>,
    first2: Reg<Bit>,
    sof2: Reg<Bit>,
    eol2: Reg<Bit>,
    c2: Reg<Col3>,
    // the window: columns x-2 (p1) and x-1 (p0) of the current output row
    p0: Reg<Col3>,
    p1: Reg<Col3>,
    wc: Signal<Local, Col3>,
    lo_ab: Signal<Local, Bits<8>>,
    hi_ab: Signal<Local, Bits<8>>,
    mi_min: Signal<Local, Bits<8>>,
    mi_max: Signal<Local, Bits<8>>,
    mi_t: Signal<Local, Bits<8>>,
    // stage 3
    v3: Reg<Bit>,
    sof3: Reg<Bit>,
    eol3: Reg<Bit>,
    maxlo3: Reg<Bits<8>>,
    medmi3: Reg<Bits<8>>,
    minhi3: Reg<Bits<8>>,
    f_min: Signal<Local, Bits<8>>,
    f_max: Signal<Local, Bits<8>>,
    f_t: Signal<Local, Bits<8>>,
    /// With one compare level a stage (`_one_level` 1, else these are
    /// empty): each med3, max3 and min3 from its three compares side by
    /// side, then a select; `x_lt_ab` is a < b of the operands (a, b, c).
    lo_lt_ab: Vec<Signal<Local, Bit>>,
    lo_lt_ac: Vec<Signal<Local, Bit>>,
    lo_lt_bc: Vec<Signal<Local, Bit>>,
    hi_lt_ba: Vec<Signal<Local, Bit>>,
    hi_lt_ca: Vec<Signal<Local, Bit>>,
    hi_lt_cb: Vec<Signal<Local, Bit>>,
    mi_lt_ab: Vec<Signal<Local, Bit>>,
    mi_lt_ac: Vec<Signal<Local, Bit>>,
    mi_lt_bc: Vec<Signal<Local, Bit>>,
    f_lt_ab: Vec<Signal<Local, Bit>>,
    f_lt_ac: Vec<Signal<Local, Bit>>,
    f_lt_bc: Vec<Signal<Local, Bit>>,
    _one_level: usize,
    // output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<Bits<8>>,
    line0: SimpleDualPortRam<Bits<8>, 13>,
    line1: SimpleDualPortRam<Bits<8>, 13>,
    last_x: Constant<Bits<13>>,
    rows: Constant<Bits<13>>,
    rows_plus_1: Constant<Bits<13>>,
    last_row: Constant<Bits<13>>,
    one: Constant<Bits<13>>,
    two: Constant<Bits<13>>,
    sof_x: Constant<Bits<13>>,
    sof_y: Constant<Bits<13>>,
    _w: usize,
    _h: usize,
}

impl Median3 {
    /// A 3x3 median for frames of `w x h` disparities.
    pub fn new(w: usize, h: usize) -> Result<Self, MedianParamError> {
        if !(1..=MAX_DIM).contains(&w) || !(1..=MAX_DIM).contains(&h) {
            return Err(MedianParamError::Size { w, h });
        }
        let c = |v: usize| Constant::new((v as u64).into());
        Ok(Median3 {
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
            virt: Default::default(),
            fire: Default::default(),
            step: Default::default(),
            cx: Default::default(),
            cy: Default::default(),
            bank: Default::default(),
            x: Default::default(),
            y: Default::default(),
            vrow: Default::default(),
            v0: Default::default(),
            e0: Default::default(),
            first0: Default::default(),
            top0: Default::default(),
            bot0: Default::default(),
            bank0: Default::default(),
            sof0: Default::default(),
            eol0: Default::default(),
            d0: Default::default(),
            v1: Default::default(),
            e1: Default::default(),
            first1: Default::default(),
            top1: Default::default(),
            bot1: Default::default(),
            bank1: Default::default(),
            sof1: Default::default(),
            eol1: Default::default(),
            d1: Default::default(),
            up: Default::default(),
            mid: Default::default(),
            dn: Default::default(),
            lo1: Default::default(),
            hi1: Default::default(),
            v1b: Default::default(),
            e1b: Default::default(),
            first1b: Default::default(),
            sof1b: Default::default(),
            eol1b: Default::default(),
            lo1b: Default::default(),
            hi1b: Default::default(),
            dn1b: Default::default(),
            m2: Default::default(),
            col: Default::default(),
            v2: Default::default(),
            e2: Default::default(),
            first2: Default::default(),
            sof2: Default::default(),
            eol2: Default::default(),
            c2: Default::default(),
            p0: Default::default(),
            p1: Default::default(),
            wc: Default::default(),
            lo_ab: Default::default(),
            hi_ab: Default::default(),
            mi_min: Default::default(),
            mi_max: Default::default(),
            mi_t: Default::default(),
            v3: Default::default(),
            sof3: Default::default(),
            eol3: Default::default(),
            maxlo3: Default::default(),
            medmi3: Default::default(),
            minhi3: Default::default(),
            f_min: Default::default(),
            f_max: Default::default(),
            f_t: Default::default(),
            lo_lt_ab: vec![],
            lo_lt_ac: vec![],
            lo_lt_bc: vec![],
            hi_lt_ba: vec![],
            hi_lt_ca: vec![],
            hi_lt_cb: vec![],
            mi_lt_ab: vec![],
            mi_lt_ac: vec![],
            mi_lt_bc: vec![],
            f_lt_ab: vec![],
            f_lt_ac: vec![],
            f_lt_bc: vec![],
            _one_level: 0,
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            // a RAM needs two words; a 1-pixel-wide frame uses one
            line0: SimpleDualPortRam::registered(w.max(2)),
            line1: SimpleDualPortRam::registered(w.max(2)),
            last_x: c(w - 1),
            rows: c(h),
            rows_plus_1: c(h + 1),
            last_row: c(h - 1),
            one: c(1),
            two: c(2),
            // output (0, 0) leaves at step (1, 1), or (0, 2) when W = 1
            sof_x: c(usize::from(w > 1)),
            sof_y: c(if w > 1 { 1 } else { 2 }),
            _w: w,
            _h: h,
        })
    }

    /// The same median with one compare level in each stage: stage 3's
    /// max3, min3 and med3 and the output's med3 each take their three
    /// compares side by side and select by them, instead of two or three
    /// compare-exchanges in a row. The same values (a median, maximum or
    /// minimum does not depend on how ties are broken) and latency. For an
    /// ECP5, where the chained compares were the median's routed paths.
    pub fn one_compare_level(mut self) -> Self {
        let one = || vec![Default::default()];
        self.lo_lt_ab = one();
        self.lo_lt_ac = one();
        self.lo_lt_bc = one();
        self.hi_lt_ba = one();
        self.hi_lt_ca = one();
        self.hi_lt_cb = one();
        self.mi_lt_ab = one();
        self.mi_lt_ac = one();
        self.mi_lt_bc = one();
        self.f_lt_ab = one();
        self.f_lt_ac = one();
        self.f_lt_bc = one();
        self._one_level = 1;
        self
    }

    /// Enabled cycles from the step that emits a sample to its output.
    pub const LATENCY: usize = 6;

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn height(&self) -> usize {
        self._h
    }
    /// Output samples per frame.
    pub fn outputs_per_frame(&self) -> usize {
        self._w * self._h
    }
    /// Enabled cycles a frame occupies the input side: `W*H` beats plus the
    /// `W + 1` tail steps.
    pub fn steps_per_frame(&self) -> usize {
        self._w * (self._h + 1) + 1
    }
}

impl Logic for Median3 {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x, y, vrow, v0, e0, first0, top0, bot0, bank0, sof0, eol0, d0, v1b, e1b,
            first1b, sof1b, eol1b, lo1b, hi1b, dn1b, v1, e1, first1, top1, bot1, bank1, sof1, eol1,
            d1, v2, e2, first2, sof2, eol2, c2, p0, p1, v3, sof3, eol3, maxlo3, medmi3, minhi3, ov,
            osof, oeol, od
        );
        self.line0.clock.next = self.clock.val();
        self.line1.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        // Rows H and H+1 are the tail: they advance without input.
        self.virt.next = self.vrow.q.val();
        self.in_ready.next = self.en.val() && !self.virt.val();
        self.fire.next = self.en.val() && self.in_valid.val() && !self.virt.val();
        self.step.next = self.fire.val() || (self.en.val() && self.virt.val());

        self.cx.next = self.x.q.val();
        self.cy.next = self.y.q.val();
        if self.in_sof.val() && !self.virt.val() {
            self.cx.next = 0.into();
            self.cy.next = 0.into();
        }
        self.bank.next = self.cy.val().get_bit(0);

        // Line buffers: row y into RAM y % 2; both read at x every enabled
        // cycle (the read enable keeps the words aligned with stage 1).
        self.line0.write_enable.next = self.fire.val() && !self.bank.val();
        self.line1.write_enable.next = self.fire.val() && self.bank.val();
        self.line0.write_address.next = self.cx.val();
        self.line1.write_address.next = self.cx.val();
        self.line0.write_data.next = self.in_data.val();
        self.line1.write_data.next = self.in_data.val();
        self.line0.read_enable.next = self.en.val();
        self.line1.read_enable.next = self.en.val();
        self.line0.read_address.next = self.cx.val();
        self.line1.read_address.next = self.cx.val();

        if self.step.val() {
            if self.cy.val() == self.rows_plus_1.val() {
                self.x.d.next = 0.into();
                self.y.d.next = 0.into();
                self.vrow.d.next = false;
            } else if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                self.y.d.next = self.cy.val() + self.one.val();
                self.vrow.d.next = self.virt.val() || (self.cy.val() == self.last_row.val());
            } else {
                self.x.d.next = self.cx.val() + self.one.val();
                self.y.d.next = self.cy.val();
            }
        }

        // Column sort of stage 1: up = row y-2 (row 0 at the top), mid = row
        // y-1, dn = row y (the input; row H-1 again in the virtual row).
        if self.bank1.q.val() {
            self.mid.next = self.line0.read_data.val();
            self.up.next = self.line1.read_data.val();
        } else {
            self.mid.next = self.line1.read_data.val();
            self.up.next = self.line0.read_data.val();
        }
        if self.top1.q.val() {
            self.up.next = self.mid.val();
        }
        self.dn.next = self.d1.q.val();
        if self.bot1.q.val() {
            self.dn.next = self.mid.val();
        }
        if self.up.val() < self.mid.val() {
            self.lo1.next = self.up.val();
            self.hi1.next = self.mid.val();
        } else {
            self.lo1.next = self.mid.val();
            self.hi1.next = self.up.val();
        }
        if self.hi1b.q.val() < self.dn1b.q.val() {
            self.m2.next = self.hi1b.q.val();
            self.col.next.hi = self.dn1b.q.val();
        } else {
            self.m2.next = self.dn1b.q.val();
            self.col.next.hi = self.hi1b.q.val();
        }
        if self.lo1b.q.val() < self.m2.val() {
            self.col.next.lo = self.lo1b.q.val();
            self.col.next.mi = self.m2.val();
        } else {
            self.col.next.lo = self.m2.val();
            self.col.next.mi = self.lo1b.q.val();
        }

        // Window of stage 2: columns (p1, p0, c2), or (p1, p0, p0) for the
        // last pixel of a row (emitted at the next row's x = 0).
        self.wc.next = self.c2.q.val();
        if self.first2.q.val() {
            self.wc.next = self.p0.q.val();
        }
        // max of the lows
        self.lo_ab.next = self.p1.q.val().lo;
        if self.p1.q.val().lo < self.p0.q.val().lo {
            self.lo_ab.next = self.p0.q.val().lo;
        }
        // min of the highs
        self.hi_ab.next = self.p1.q.val().hi;
        if self.p0.q.val().hi < self.p1.q.val().hi {
            self.hi_ab.next = self.p0.q.val().hi;
        }
        // med3 of the middles: max(min(a, b), min(max(a, b), c))
        if self.p1.q.val().mi < self.p0.q.val().mi {
            self.mi_min.next = self.p1.q.val().mi;
            self.mi_max.next = self.p0.q.val().mi;
        } else {
            self.mi_min.next = self.p0.q.val().mi;
            self.mi_max.next = self.p1.q.val().mi;
        }
        self.mi_t.next = self.mi_max.val();
        if self.wc.val().mi < self.mi_max.val() {
            self.mi_t.next = self.wc.val().mi;
        }

        // Final med3 of stage 3.
        if self.maxlo3.q.val() < self.medmi3.q.val() {
            self.f_min.next = self.maxlo3.q.val();
            self.f_max.next = self.medmi3.q.val();
        } else {
            self.f_min.next = self.medmi3.q.val();
            self.f_max.next = self.maxlo3.q.val();
        }
        self.f_t.next = self.f_max.val();
        if self.minhi3.q.val() < self.f_max.val() {
            self.f_t.next = self.minhi3.q.val();
        }
        // One compare level (ECP5) overrides the chains above: the three
        // compares of each of stage 3's max3 (p1, p0, wc lows), min3
        // (highs) and med3 (middles), and of the output's med3 (max of
        // lows, med3 of middles, min of highs), side by side.
        for k in 0..self._one_level {
            self.lo_lt_ab[k].next = self.p1.q.val().lo < self.p0.q.val().lo;
            self.lo_lt_ac[k].next = self.p1.q.val().lo < self.wc.val().lo;
            self.lo_lt_bc[k].next = self.p0.q.val().lo < self.wc.val().lo;
            self.hi_lt_ba[k].next = self.p0.q.val().hi < self.p1.q.val().hi;
            self.hi_lt_ca[k].next = self.wc.val().hi < self.p1.q.val().hi;
            self.hi_lt_cb[k].next = self.wc.val().hi < self.p0.q.val().hi;
            self.mi_lt_ab[k].next = self.p1.q.val().mi < self.p0.q.val().mi;
            self.mi_lt_ac[k].next = self.p1.q.val().mi < self.wc.val().mi;
            self.mi_lt_bc[k].next = self.p0.q.val().mi < self.wc.val().mi;
            self.f_lt_ab[k].next = self.maxlo3.q.val() < self.medmi3.q.val();
            self.f_lt_ac[k].next = self.maxlo3.q.val() < self.minhi3.q.val();
            self.f_lt_bc[k].next = self.medmi3.q.val() < self.minhi3.q.val();
            // The same locals, each from one compare: max and min of a, b.
            self.lo_ab.next = self.p1.q.val().lo;
            if self.lo_lt_ab[k].val() {
                self.lo_ab.next = self.p0.q.val().lo;
            }
            self.hi_ab.next = self.p1.q.val().hi;
            if self.hi_lt_ba[k].val() {
                self.hi_ab.next = self.p0.q.val().hi;
            }
            self.mi_min.next = self.p0.q.val().mi;
            self.mi_max.next = self.p1.q.val().mi;
            if self.mi_lt_ab[k].val() {
                self.mi_min.next = self.p1.q.val().mi;
                self.mi_max.next = self.p0.q.val().mi;
            }
            self.f_min.next = self.medmi3.q.val();
            self.f_max.next = self.maxlo3.q.val();
            if self.f_lt_ab[k].val() {
                self.f_min.next = self.maxlo3.q.val();
                self.f_max.next = self.medmi3.q.val();
            }
            // med3 = max(a, b) if both are below c, else c if one is, else
            // min(a, b): here the last two.
            self.mi_t.next = self.mi_min.val();
            if self.mi_lt_ac[k].val() || self.mi_lt_bc[k].val() {
                self.mi_t.next = self.wc.val().mi;
            }
            self.f_t.next = self.f_min.val();
            if self.f_lt_ac[k].val() || self.f_lt_bc[k].val() {
                self.f_t.next = self.minhi3.q.val();
            }
        }

        if self.en.val() {
            // stage 0
            self.v0.d.next = self.step.val()
                && (self.cy.val() != 0)
                && (self.cy.val() != self.rows_plus_1.val());
            self.e0.d.next = self.step.val()
                && (((self.cx.val() != 0)
                    && (self.cy.val() != 0)
                    && (self.cy.val() != self.rows_plus_1.val()))
                    || ((self.cx.val() == 0) && (self.cy.val() >= self.two.val())));
            self.first0.d.next = self.cx.val() == 0;
            self.top0.d.next = self.cy.val() == self.one.val();
            self.bot0.d.next = self.cy.val() == self.rows.val();
            self.bank0.d.next = self.bank.val();
            self.sof0.d.next =
                (self.cx.val() == self.sof_x.val()) && (self.cy.val() == self.sof_y.val());
            self.eol0.d.next = self.cx.val() == 0;
            self.d0.d.next = self.in_data.val();
            // stage 1
            self.v1.d.next = self.v0.q.val();
            self.e1.d.next = self.e0.q.val();
            self.first1.d.next = self.first0.q.val();
            self.top1.d.next = self.top0.q.val();
            self.bot1.d.next = self.bot0.q.val();
            self.bank1.d.next = self.bank0.q.val();
            self.sof1.d.next = self.sof0.q.val();
            self.eol1.d.next = self.eol0.q.val();
            self.d1.d.next = self.d0.q.val();
            // stage 1b
            self.v1b.d.next = self.v1.q.val();
            self.e1b.d.next = self.e1.q.val();
            self.first1b.d.next = self.first1.q.val();
            self.sof1b.d.next = self.sof1.q.val();
            self.eol1b.d.next = self.eol1.q.val();
            self.lo1b.d.next = self.lo1.val();
            self.hi1b.d.next = self.hi1.val();
            self.dn1b.d.next = self.dn.val();
            // stage 2
            self.v2.d.next = self.v1b.q.val();
            self.e2.d.next = self.e1b.q.val();
            self.first2.d.next = self.first1b.q.val();
            self.sof2.d.next = self.sof1b.q.val();
            self.eol2.d.next = self.eol1b.q.val();
            self.c2.d.next = self.col.val();
            // window shift: a row starts with column 0 replicated to its left
            if self.v2.q.val() {
                self.p0.d.next = self.c2.q.val();
                if self.first2.q.val() {
                    self.p1.d.next = self.c2.q.val();
                } else {
                    self.p1.d.next = self.p0.q.val();
                }
            }
            // stage 3
            self.v3.d.next = self.e2.q.val();
            self.sof3.d.next = self.sof2.q.val();
            self.eol3.d.next = self.eol2.q.val();
            self.maxlo3.d.next = self.lo_ab.val();
            if self.lo_ab.val() < self.wc.val().lo {
                self.maxlo3.d.next = self.wc.val().lo;
            }
            self.minhi3.d.next = self.hi_ab.val();
            if self.wc.val().hi < self.hi_ab.val() {
                self.minhi3.d.next = self.wc.val().hi;
            }
            self.medmi3.d.next = self.mi_min.val();
            if self.mi_min.val() < self.mi_t.val() {
                self.medmi3.d.next = self.mi_t.val();
            }
            // max3: c if a < c and b < c, else max(a, b). min3: c if c < a
            // and c < b, else min(a, b). med3: max(a, b) if both are below
            // c, else mi_t.
            for k in 0..self._one_level {
                self.maxlo3.d.next = self.lo_ab.val();
                if self.lo_lt_ac[k].val() && self.lo_lt_bc[k].val() {
                    self.maxlo3.d.next = self.wc.val().lo;
                }
                self.minhi3.d.next = self.hi_ab.val();
                if self.hi_lt_ca[k].val() && self.hi_lt_cb[k].val() {
                    self.minhi3.d.next = self.wc.val().hi;
                }
                self.medmi3.d.next = self.mi_t.val();
                if self.mi_lt_ac[k].val() && self.mi_lt_bc[k].val() {
                    self.medmi3.d.next = self.mi_max.val();
                }
            }
            // output register
            self.ov.d.next = self.v3.q.val();
            self.osof.d.next = self.sof3.q.val();
            self.oeol.d.next = self.eol3.q.val();
            self.od.d.next = self.f_min.val();
            if self.f_min.val() < self.f_t.val() {
                self.od.d.next = self.f_t.val();
            }
            for k in 0..self._one_level {
                self.od.d.next = self.f_t.val();
                if self.f_lt_ac[k].val() && self.f_lt_bc[k].val() {
                    self.od.d.next = self.f_max.val();
                }
            }
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.y.d.next = 0.into();
            self.vrow.d.next = false;
            self.v0.d.next = false;
            self.e0.d.next = false;
            self.v1.d.next = false;
            self.e1.d.next = false;
            self.v1b.d.next = false;
            self.e1b.d.next = false;
            self.v2.d.next = false;
            self.e2.d.next = false;
            self.v3.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
