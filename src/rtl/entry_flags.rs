//! A row pass's entry counter and what the lanes and the enables need to
//! know of its value, in registers. The guided filter's row passes
//! ([`super::gif`], segments B and D) feed each sub-row as entries
//! `0 ..= W + 2 rx - 1` (column 0, its `rx` repeats, columns 1 .. W-1, the
//! `rx` repeats of column W-1), and every lane and the segment's enable
//! depend on which entry a beat is. The flags of the counter's next value
//! are computed ahead from the counter itself (not from the enable that
//! advances it), so no compare lies between the enables and the flags, and
//! no compare of the counter between it and the lanes (a 12-bit compare is a
//! carry chain and a few LUTs, and the flags fan out to every lane). Each
//! copy of the enables ([`super::stall`]) has its own counter, so the
//! registers are kept ([`super::kept`]): yosys would merge the copies.

use rust_hdl::prelude::*;

use super::kept::KeptReg;

#[derive(LogicBlock)]
pub struct EntryFlags {
    pub clock: Signal<In, Clock>,
    /// Restart at entry 0 (the segment's reset, active low).
    pub reset_n: Signal<In, Bit>,
    /// Go to the next entry (after the last, entry 0).
    pub advance: Signal<In, Bit>,
    /// The entry.
    pub e: Signal<Out, Bits<12>>,
    /// A repeated entry (the edge replication): `1 <= e <= rx` or `e >= rx + W`.
    pub replay: Signal<Out, Bit>,
    /// The held column is replayed after this live entry: `e == 0` or `e == rx + W - 1`.
    pub keep: Signal<Out, Bit>,
    /// The last replay of a held column: `e == rx` or `e == W + 2 rx - 1`.
    pub end: Signal<Out, Bit>,
    /// The sub-row's last entry.
    pub last: Signal<Out, Bit>,
    /// The entry of the sub-row's first window: `e == 2 rx`.
    pub first: Signal<Out, Bit>,
    /// A window comes out: `e >= 2 rx`.
    pub out: Signal<Out, Bit>,
    pub zero: Signal<Out, Bit>,
    /// The entry after this one, and its flags (from registers only).
    inc: Signal<Local, Bits<12>>,
    i_replay: Signal<Local, Bit>,
    i_keep: Signal<Local, Bit>,
    i_end: Signal<Local, Bit>,
    i_last: Signal<Local, Bit>,
    i_first: Signal<Local, Bit>,
    i_out: Signal<Local, Bit>,
    count: KeptReg<Bits<12>>,
    r_replay: KeptReg<Bit>,
    r_keep: KeptReg<Bit>,
    r_end: KeptReg<Bit>,
    r_last: KeptReg<Bit>,
    r_first: KeptReg<Bit>,
    r_out: KeptReg<Bit>,
    r_zero: KeptReg<Bit>,
    e_rx: Constant<Bits<12>>,
    e_right: Constant<Bits<12>>,
    e_right_live: Constant<Bits<12>>,
    e_last: Constant<Bits<12>>,
    e_first_out: Constant<Bits<12>>,
    /// The flags of entry 0 (the reset's).
    z_keep: Constant<Bit>,
    z_last: Constant<Bit>,
    z_first: Constant<Bit>,
    z_out: Constant<Bit>,
}

impl EntryFlags {
    /// Sub-rows of `w` columns, windows of `2 rx + 1` columns.
    pub fn new(w: usize, rx: usize) -> Self {
        let c = |v: usize| Constant::new((v as u64).into());
        let last = w + 2 * rx - 1;
        EntryFlags {
            clock: Default::default(),
            reset_n: Default::default(),
            advance: Default::default(),
            e: Default::default(),
            replay: Default::default(),
            keep: Default::default(),
            end: Default::default(),
            last: Default::default(),
            first: Default::default(),
            out: Default::default(),
            zero: Default::default(),
            inc: Default::default(),
            i_replay: Default::default(),
            i_keep: Default::default(),
            i_end: Default::default(),
            i_last: Default::default(),
            i_first: Default::default(),
            i_out: Default::default(),
            count: Default::default(),
            r_replay: Default::default(),
            r_keep: Default::default(),
            r_end: Default::default(),
            r_last: Default::default(),
            r_first: Default::default(),
            r_out: Default::default(),
            r_zero: Default::default(),
            e_rx: c(rx),
            e_right: c(rx + w),
            e_right_live: c(rx + w - 1),
            e_last: c(last),
            e_first_out: c(2 * rx),
            // Entry 0: kept (column 0 replays after it), not a replay, not
            // the end of one; the last entry only in a sub-row of one entry.
            z_keep: Constant::new(true),
            z_last: Constant::new(last == 0),
            z_first: Constant::new(rx == 0),
            z_out: Constant::new(rx == 0),
        }
    }
}

impl Logic for EntryFlags {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, count, r_replay, r_keep, r_end, r_last, r_first, r_out, r_zero);
        // The next entry and its flags.
        self.inc.next = self.count.q.val() + 1;
        if self.r_last.q.val() {
            self.inc.next = 0.into();
        }
        self.i_replay.next = ((self.inc.val() >= 1) && (self.inc.val() <= self.e_rx.val()))
            || (self.inc.val() >= self.e_right.val());
        self.i_keep.next = (self.inc.val() == 0) || (self.inc.val() == self.e_right_live.val());
        self.i_end.next =
            (self.inc.val() == self.e_rx.val()) || (self.inc.val() == self.e_last.val());
        self.i_last.next = self.inc.val() == self.e_last.val();
        self.i_first.next = self.inc.val() == self.e_first_out.val();
        self.i_out.next = self.inc.val() >= self.e_first_out.val();
        if self.advance.val() {
            self.count.d.next = self.inc.val();
            self.r_replay.d.next = self.i_replay.val();
            self.r_keep.d.next = self.i_keep.val();
            self.r_end.d.next = self.i_end.val();
            self.r_last.d.next = self.i_last.val();
            self.r_first.d.next = self.i_first.val();
            self.r_out.d.next = self.i_out.val();
            self.r_zero.d.next = self.r_last.q.val();
        }
        if !self.reset_n.val() {
            self.count.d.next = 0.into();
            self.r_replay.d.next = false;
            self.r_keep.d.next = self.z_keep.val();
            self.r_end.d.next = false;
            self.r_last.d.next = self.z_last.val();
            self.r_first.d.next = self.z_first.val();
            self.r_out.d.next = self.z_out.val();
            self.r_zero.d.next = true;
        }
        self.e.next = self.count.q.val();
        self.replay.next = self.r_replay.q.val();
        self.keep.next = self.r_keep.q.val();
        self.end.next = self.r_end.q.val();
        self.last.next = self.r_last.q.val();
        self.first.next = self.r_first.q.val();
        self.out.next = self.r_out.q.val();
        self.zero.next = self.r_zero.q.val();
    }
}
