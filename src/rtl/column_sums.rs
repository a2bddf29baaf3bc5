//! First box pass, vertical half, for one lane: running column sums of p
//! and I*p over 2 ry + 1 rows, in two DSP48E1s and no adders. Datapath only;
//! the controller and the row buffers are the filter's ([`super::gif`]).
//!
//! Both sums travel packed in one integer, `Sp * 2^kv + SIp` (`kv` bits hold
//! any column's SIp, so the fields never mix), and one multiply makes both
//! products of a row: `p * (2^kv + I) = p * 2^kv + I p`. Per beat:
//!
//! - `P1 = S + p_new * Kn` (C input: the column's packed sum from the row
//!   buffer, 0 on row 0; `Kn = 2^kv + I_new`, or `(2 ry + 1)(2^kv + I_0)` on
//!   row 0, where every row above the frame is row 0);
//! - `P2 = P1 + p_old * Ko` (cascade; `Ko = -(2^kv + I_old)` for the row
//!   leaving the window, row 0 while it is clamped, and 0 on row 0);
//! - P2 is written back and is the column sum of the window's centre row.
//!
//! `Kn` and `Ko` are shared by all lanes (they depend on the guidance only).
//! Below the frame the entering row is the last real one, which the p
//! history's second port reads back (`virt`). When the lane is time-shared
//! by two disparities (`t = 2`), beat 0 of a sample takes `cost_lo`, beat 1
//! `cost_hi`.
//!
//! Stages (enabled cycles): 0 the beat's cost (written to the p history);
//! 2 the entering p, the p history's values (from its output register);
//! 3 the column sum read and the leaving p; 6 P2.

use rust_hdl::prelude::*;

use super::dsp::{AddMode, MulAdd, Multipliers};
use super::lane_ram::LANE_PORT_BITS;
use super::prefix_window::low_mask;
use super::reg::Reg;

/// Width of the packed column sums through the DSPs.
pub const PACKED_BITS: usize = 40;

#[derive(LogicBlock)]
pub struct ColumnSums {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Stage 0: this beat is the second half of a 2-way shared lane.
    pub hi: Signal<In, Bit>,
    pub cost_lo: Signal<In, Bits<8>>,
    pub cost_hi: Signal<In, Bits<8>>,
    /// Stage 0: the cost of this beat, for the p history.
    pub p_write: Signal<Out, Bits<LANE_PORT_BITS>>,
    /// Stage 2: below the frame, the entering p is the history's last row.
    pub virt: Signal<In, Bit>,
    pub p_last: Signal<In, Bits<LANE_PORT_BITS>>,
    /// Stage 2: the leaving row's p (the history's port A), whether no row
    /// leaves (row 0), and whether the leaving row is row 0 (`p_last`, port
    /// B, holds it then: the window reaches above the frame).
    pub p_leaving: Signal<In, Bits<LANE_PORT_BITS>>,
    pub none_leaving: Signal<In, Bit>,
    pub leaving_row0: Signal<In, Bit>,
    /// Stage 2: the shared multiplicand of the entering row.
    pub k_new: Signal<In, Signed<25>>,
    /// Stage 3: the shared multiplicand of the leaving row.
    pub k_old: Signal<In, Signed<25>>,
    /// Stage 3: the column's packed sum so far (the row buffer's two banks
    /// and which one holds it), and row 0's mask.
    pub sum_read: Signal<In, Bits<LANE_PORT_BITS>>,
    pub sum_read_hi: Signal<In, Bits<LANE_PORT_BITS>>,
    pub sum_bank: Signal<In, Bit>,
    pub row0: Signal<In, Bit>,
    /// Stage 6: the updated packed column sum (written back).
    pub sum_write: Signal<Out, Bits<LANE_PORT_BITS>>,
    /// Stage 6: the same sum repacked for the row pass: `Sp << kh | SIp`.
    pub column: Signal<Out, Bits<PACKED_BITS>>,
    p0: Signal<Local, Bits<8>>,
    p1: Signal<Local, Bits<8>>,
    c: Signal<Local, Bits<PACKED_BITS>>,
    p2: Signal<Local, Bits<PACKED_BITS>>,
    /// The entering p at stages 1 and 2.
    p_live: Reg<Bits<8>>,
    p_enter: Reg<Bits<8>>,
    p_old: Reg<Bits<8>>,
    entering: MulAdd<25, 9, PACKED_BITS, PACKED_BITS>,
    leaving: MulAdd<25, 9, PACKED_BITS, PACKED_BITS>,
    p_mask: Constant<Bits<8>>,
    sum_mask: Constant<Bits<PACKED_BITS>>,
    sip_mask: Constant<Bits<PACKED_BITS>>,
    sp_mask: Constant<Bits<PACKED_BITS>>,
    kv: Constant<Bits<6>>,
    kh: Constant<Bits<6>>,
    shared: Constant<Bit>,
}

/// The packing of one lane's first pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pass1Packing {
    /// Bits of p (the cost, or 8 for the guidance lane).
    pub p_bits: usize,
    /// Position of Sp in a column sum (bits of SIp over 2 ry + 1 rows).
    pub kv: usize,
    /// Bits of a column's Sp.
    pub sp_col_bits: usize,
    /// Position of Sp in a window sum (bits of SIp over the window).
    pub kh: usize,
    /// Bits of a window's Sp.
    pub sp_win_bits: usize,
}

/// Bits of an unsigned value (0 for 0).
pub(crate) fn bits_for(v: u64) -> usize {
    (64 - v.leading_zeros()) as usize
}

impl Pass1Packing {
    /// Sums of p <= `p_max` (and I <= 255) over `rows` rows and `area` samples.
    pub fn new(p_max: u64, rows: u64, area: u64) -> Self {
        Pass1Packing {
            p_bits: bits_for(p_max),
            kv: bits_for(rows * 255 * p_max),
            sp_col_bits: bits_for(rows * p_max),
            kh: bits_for(area * 255 * p_max),
            sp_win_bits: bits_for(area * p_max),
        }
    }
    /// Bits of a stored column sum.
    pub fn column_bits(&self) -> usize {
        self.kv + self.sp_col_bits
    }
    /// Bits of a packed window sum.
    pub fn window_bits(&self) -> usize {
        self.kh + self.sp_win_bits
    }
}

impl ColumnSums {
    /// `t`: lanes shared by 1 or 2 disparities; `mul`: the family's multipliers.
    pub fn new(pk: Pass1Packing, t: usize, mul: Multipliers) -> Self {
        assert!(pk.column_bits() <= LANE_PORT_BITS && pk.window_bits() <= PACKED_BITS);
        ColumnSums {
            clock: Default::default(),
            en: Default::default(),
            hi: Default::default(),
            cost_lo: Default::default(),
            cost_hi: Default::default(),
            p_write: Default::default(),
            virt: Default::default(),
            p_last: Default::default(),
            p_leaving: Default::default(),
            none_leaving: Default::default(),
            leaving_row0: Default::default(),
            k_new: Default::default(),
            k_old: Default::default(),
            sum_read: Default::default(),
            sum_read_hi: Default::default(),
            sum_bank: Default::default(),
            row0: Default::default(),
            sum_write: Default::default(),
            column: Default::default(),
            p0: Default::default(),
            p1: Default::default(),
            c: Default::default(),
            p2: Default::default(),
            p_live: Default::default(),
            p_enter: Default::default(),
            p_old: Default::default(),
            entering: MulAdd::new(AddMode::Registered).on(mul),
            leaving: MulAdd::new(AddMode::Cascade).on(mul),
            p_mask: Constant::new(low_mask(pk.p_bits).into()),
            sum_mask: Constant::new(low_mask(pk.column_bits()).into()),
            sip_mask: Constant::new(low_mask(pk.kv).into()),
            sp_mask: Constant::new(low_mask(pk.sp_col_bits).into()),
            kv: Constant::new((pk.kv as u64).into()),
            kh: Constant::new((pk.kh as u64).into()),
            shared: Constant::new(t == 2),
        }
    }
}

impl Logic for ColumnSums {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, p_live, p_enter, p_old);
        self.entering.clock.next = self.clock.val();
        self.leaving.clock.next = self.clock.val();
        self.entering.enable.next = self.en.val();
        self.leaving.enable.next = self.en.val();

        // Stage 0: this beat's cost.
        self.p0.next = self.cost_lo.val() & self.p_mask.val();
        if self.shared.val() && self.hi.val() {
            self.p0.next = self.cost_hi.val() & self.p_mask.val();
        }
        self.p_write.next = bit_cast::<LANE_PORT_BITS, 8>(self.p0.val());

        // Stage 2: the entering row (or the last real one, below the frame).
        self.p1.next = self.p_enter.q.val();
        if self.virt.val() {
            self.p1.next = self.p_last.val().get_bits::<8>(0) & self.p_mask.val();
        }
        self.entering.a.next = self.k_new.val();
        self.entering.b.next = signed_cast(bit_cast::<9, 8>(self.p1.val()));
        // Stage 3: the column so far (row 0 starts from nothing) and the
        // leaving row.
        self.c.next =
            bit_cast::<PACKED_BITS, LANE_PORT_BITS>(self.sum_read.val()) & self.sum_mask.val();
        if self.sum_bank.val() {
            self.c.next = bit_cast::<PACKED_BITS, LANE_PORT_BITS>(self.sum_read_hi.val())
                & self.sum_mask.val();
        }
        if self.row0.val() {
            self.c.next = 0.into();
        }
        self.entering.c.next = signed_cast(self.c.val());
        self.leaving.a.next = self.k_old.val();
        self.leaving.b.next = signed_cast(bit_cast::<9, 8>(self.p_old.q.val()));
        self.leaving.c.next = self.entering.p.val();

        if self.en.val() {
            self.p_live.d.next = self.p0.val();
            self.p_enter.d.next = self.p_live.q.val();
            self.p_old.d.next = self.p_leaving.val().get_bits::<8>(0) & self.p_mask.val();
            if self.leaving_row0.val() {
                self.p_old.d.next = self.p_last.val().get_bits::<8>(0) & self.p_mask.val();
            }
            // On row 0 the leaving weight is 0 and the history holds no row
            // yet: 0, not its unwritten word, so that no X reaches the
            // multiplier in a four-state simulator (X * 0 is X there).
            if self.none_leaving.val() {
                self.p_old.d.next = 0.into();
            }
        }

        // Stage 6: the new column sum, stored and repacked for the row pass.
        self.p2.next = unsigned_cast(self.leaving.p.val()) & self.sum_mask.val();
        self.sum_write.next = bit_cast::<LANE_PORT_BITS, PACKED_BITS>(self.p2.val());
        self.column.next = (((self.p2.val() >> self.kv.val()) & self.sp_mask.val())
            << self.kh.val())
            | (self.p2.val() & self.sip_mask.val());
    }
}
