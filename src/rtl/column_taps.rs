//! Second box pass, vertical half, for one lane: the column sums of a and
//! bs over 2 ry + 1 rows, as the new row plus 2 ry stored rows (*taps*).
//! Datapath only; the controller and the row buffers are the filter's
//! ([`super::gif`]).
//!
//! The stored rows sit in 2 ry row buffers that take turns (the oldest is
//! overwritten by the newest), so no data moves between them; row 0 is
//! written to all of them, which is the top edge's replication. The sum is
//! a chain with a register after each add, and buffer k is read k cycles
//! after buffer 0 (staggered addresses), so each add meets its buffer's
//! data without delay registers, and its bank select folds into the add.
//! The bottom edge needs nothing here: the first pass repeats its last row
//! (see `column_sums`).
//!
//! Widths: everything is modulo 2^w (the column sum's width), which is
//! exact; the sums leave sign-extended.

use rust_hdl::prelude::*;

use super::delay::ShiftDelay;
use super::lane_ram::LANE_PORT_BITS;
use super::prefix_window::low_mask;
use super::reg::Reg;

/// Width of the column and window sums of the second pass.
pub const SUM_BITS: usize = 24;

#[derive(LogicBlock)]
pub struct ColumnTaps {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Stage 0: the new row's a and bs (sign-extended to 16 bits).
    pub a: Signal<In, Bits<16>>,
    pub bs: Signal<In, Bits<16>>,
    /// Buffer k's word at stage k (its two banks, and which one holds it).
    pub rows: Vec<Signal<In, Bits<LANE_PORT_BITS>>>,
    pub rows_hi: Vec<Signal<In, Bits<LANE_PORT_BITS>>>,
    pub rows_bank: Vec<Signal<In, Bit>>,
    /// Stage 2 ry: the new row's word, for the buffer it replaces.
    pub write: Signal<Out, Bits<LANE_PORT_BITS>>,
    /// Stage 2 ry: the column sums, sign-extended.
    pub sum_a: Signal<Out, Bits<SUM_BITS>>,
    pub sum_bs: Signal<Out, Bits<SUM_BITS>>,
    tap_a: Vec<Signal<Local, Bits<SUM_BITS>>>,
    tap_b: Vec<Signal<Local, Bits<SUM_BITS>>>,
    acc_a: Vec<Reg<Bits<SUM_BITS>>>,
    acc_b: Vec<Reg<Bits<SUM_BITS>>>,
    word: Signal<Local, Bits<LANE_PORT_BITS>>,
    raw: Signal<Local, Bits<SUM_BITS>>,
    raw32: Signal<Local, Bits<LANE_PORT_BITS>>,
    row: Signal<Local, Bits<LANE_PORT_BITS>>,
    new_a: Signal<Local, Bits<SUM_BITS>>,
    new_b: Signal<Local, Bits<SUM_BITS>>,
    fill16: Constant<Bits<SUM_BITS>>,
    late: ShiftDelay<LANE_PORT_BITS>,
    a_mask: Constant<Bits<LANE_PORT_BITS>>,
    a_bits: Constant<Bits<6>>,
    b_mask: Constant<Bits<LANE_PORT_BITS>>,
    a_sign: Constant<Bits<LANE_PORT_BITS>>,
    b_sign: Constant<Bits<LANE_PORT_BITS>>,
    a_ext: Constant<Bits<SUM_BITS>>,
    b_ext: Constant<Bits<SUM_BITS>>,
    wa_mask: Constant<Bits<SUM_BITS>>,
    wb_mask: Constant<Bits<SUM_BITS>>,
    wa_sign: Constant<Bits<SUM_BITS>>,
    wb_sign: Constant<Bits<SUM_BITS>>,
}

impl ColumnTaps {
    /// `ry`: vertical radius; a and bs stored in `a_bits` and `b_bits`.
    pub fn new(ry: usize, a_bits: usize, b_bits: usize) -> Self {
        let rows = 2 * ry + 1;
        let grow = (usize::BITS - rows.leading_zeros()) as usize;
        let (wa, wb) = (a_bits + grow, b_bits + grow);
        assert!(a_bits + b_bits <= LANE_PORT_BITS && wb <= SUM_BITS && wa <= SUM_BITS);
        ColumnTaps {
            clock: Default::default(),
            en: Default::default(),
            a: Default::default(),
            bs: Default::default(),
            rows: (0..2 * ry).map(|_| Default::default()).collect(),
            rows_hi: (0..2 * ry).map(|_| Default::default()).collect(),
            rows_bank: (0..2 * ry).map(|_| Default::default()).collect(),
            write: Default::default(),
            sum_a: Default::default(),
            sum_bs: Default::default(),
            tap_a: (0..2 * ry).map(|_| Default::default()).collect(),
            tap_b: (0..2 * ry).map(|_| Default::default()).collect(),
            acc_a: (0..2 * ry).map(|_| Default::default()).collect(),
            acc_b: (0..2 * ry).map(|_| Default::default()).collect(),
            word: Default::default(),
            raw: Default::default(),
            raw32: Default::default(),
            row: Default::default(),
            new_a: Default::default(),
            new_b: Default::default(),
            fill16: Constant::new((low_mask(SUM_BITS) & !low_mask(16)).into()),
            late: ShiftDelay::new(2 * ry),
            a_mask: Constant::new(low_mask(a_bits).into()),
            a_bits: Constant::new((a_bits as u64).into()),
            b_mask: Constant::new(low_mask(b_bits).into()),
            a_sign: Constant::new((1u64 << (a_bits - 1)).into()),
            b_sign: Constant::new((1u64 << (b_bits - 1)).into()),
            a_ext: Constant::new((low_mask(wa) & !low_mask(a_bits)).into()),
            b_ext: Constant::new((low_mask(wb) & !low_mask(b_bits)).into()),
            wa_mask: Constant::new(low_mask(wa).into()),
            wb_mask: Constant::new(low_mask(wb).into()),
            wa_sign: Constant::new((1u64 << (wa - 1)).into()),
            wb_sign: Constant::new((1u64 << (wb - 1)).into()),
        }
    }
}

impl Logic for ColumnTaps {
    #[hdl_gen]
    fn update(&mut self) {
        self.late.clock.next = self.clock.val();
        self.late.shift.next = self.en.val();
        for k in 0..self.acc_a.len() {
            self.acc_a[k].clock.next = self.clock.val();
            self.acc_b[k].clock.next = self.clock.val();
            self.acc_a[k].d.next = self.acc_a[k].q.val();
            self.acc_b[k].d.next = self.acc_b[k].q.val();
        }

        // The new row's word: bs above a, each in its stored width.
        self.word.next = (bit_cast::<LANE_PORT_BITS, 16>(self.a.val()) & self.a_mask.val())
            | ((bit_cast::<LANE_PORT_BITS, 16>(self.bs.val()) & self.b_mask.val())
                << self.a_bits.val());
        self.late.d.next = self.word.val();
        self.write.next = self.late.q.val();

        // Each stored row, sign-extended to the column sum's width (through
        // `raw`: a cast cannot take a loop-indexed argument).
        for k in 0..self.rows.len() {
            self.row.next = self.rows[k].val();
            if self.rows_bank[k].val() {
                self.row.next = self.rows_hi[k].val();
            }
            self.raw32.next = self.row.val() & self.a_mask.val();
            self.raw.next = bit_cast::<SUM_BITS, LANE_PORT_BITS>(self.raw32.val());
            self.tap_a[k].next = self.raw.val();
            if (self.row.val() & self.a_sign.val()) != 0 {
                self.tap_a[k].next = self.raw.val() | self.a_ext.val();
            }
            self.raw32.next = (self.row.val() >> self.a_bits.val()) & self.b_mask.val();
            self.raw.next = bit_cast::<SUM_BITS, LANE_PORT_BITS>(self.raw32.val());
            self.tap_b[k].next = self.raw.val();
            if ((self.row.val() >> self.a_bits.val()) & self.b_sign.val()) != 0 {
                self.tap_b[k].next = self.raw.val() | self.b_ext.val();
            }
        }

        // The new row, sign-extended from 16 bits.
        self.new_a.next = bit_cast::<SUM_BITS, 16>(self.a.val());
        if self.a.val().get_bit(15) {
            self.new_a.next = bit_cast::<SUM_BITS, 16>(self.a.val()) | self.fill16.val();
        }
        self.new_b.next = bit_cast::<SUM_BITS, 16>(self.bs.val());
        if self.bs.val().get_bit(15) {
            self.new_b.next = bit_cast::<SUM_BITS, 16>(self.bs.val()) | self.fill16.val();
        }
        if self.en.val() {
            self.acc_a[0].d.next = ((self.new_a.val() & self.wa_mask.val()) + self.tap_a[0].val())
                & self.wa_mask.val();
            self.acc_b[0].d.next = ((self.new_b.val() & self.wb_mask.val()) + self.tap_b[0].val())
                & self.wb_mask.val();
            for k in 1..self.acc_a.len() {
                self.acc_a[k].d.next =
                    (self.acc_a[k - 1].q.val() + self.tap_a[k].val()) & self.wa_mask.val();
                self.acc_b[k].d.next =
                    (self.acc_b[k - 1].q.val() + self.tap_b[k].val()) & self.wb_mask.val();
            }
        }

        // Stage 2 ry: the sums, sign-extended to SUM_BITS.
        self.sum_a.next = 0.into();
        self.sum_bs.next = 0.into();
        for k in (self.acc_a.len() - 1)..self.acc_a.len() {
            self.sum_a.next = self.acc_a[k].q.val();
            if (self.acc_a[k].q.val() & self.wa_sign.val()) != 0 {
                self.sum_a.next = self.acc_a[k].q.val() | !self.wa_mask.val();
            }
            self.sum_bs.next = self.acc_b[k].q.val();
            if (self.acc_b[k].q.val() & self.wb_sign.val()) != 0 {
                self.sum_bs.next = self.acc_b[k].q.val() | !self.wb_mask.val();
            }
        }
    }
}
