//! Row sums of a box window by prefix sums: the horizontal half of a box
//! filter, for one lane. Datapath only; the segment's controller
//! ([`super::gif`]) tells every lane what each cycle is.
//!
//! The controller feeds each sub-row as a sequence of *entries*: column 0
//! `rx + 1` times, columns 1 .. W-2 once, column W-1 `rx + 1` times (edge
//! replication as repeated entries), each entry `t` beats long when the lane
//! is time-shared by `t` disparities (beat `k` of an entry belongs to the
//! k-th). Per beat:
//!
//! - `sum = T + v` where `T` is the running prefix of the same disparity
//!   (`t` registers in a loop) and `v` the column sum (`d`, or for a
//!   repeated entry of a 2-way shared lane the captured first beat `r0`);
//! - the window of the entry `2 rx` entries back is `sum - sum'`, where
//!   `sum'` is the prefix `2 rx + 1` entries back (a delay line of
//!   `t (2 rx + 1)` beats: SRLs), or 0 for a sub-row's first window;
//! - a sub-row's last entry restarts the prefix at 0 (`restart`).
//!
//! Everything is modulo 2^width (`mask`), which is exact because every
//! window sum fits the width. The prefix needs no reset between sub-rows
//! other than `restart`, and the first window subtracts 0, so the sums are
//! right from the first sub-row after reset (the loop is reset too).
//!
//! The beat's flags come from the lane's copy of the enables, which place
//! and route keeps by its chain, so on an ECP5 they arrive late (about 7 ns
//! of routing at the ecp5 preset). There ([`PrefixWindow::new`]'s
//! `late_flags`) both sums and both windows are computed for `d` and `r0`
//! alike, and the flags only select among them: one LUT between a flag and
//! a register, instead of a mux ahead of two carry chains. The segment's
//! spare (its skid register) is one more candidate column: `d_spare`
//! while `spare` is set. The same values modulo 2^width, so the same
//! function.

use rust_hdl::prelude::*;

use super::delay::ShiftDelay;
use super::reg::Reg;

#[derive(LogicBlock)]
pub struct PrefixWindow<const B: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    /// A beat is processed (the segment moves and an entry is offered).
    pub take: Signal<In, Bit>,
    /// Use the captured first beat instead of `d` (2-way lanes only).
    pub replay: Signal<In, Bit>,
    /// Capture `d` as the first beat of the current column.
    pub capture: Signal<In, Bit>,
    /// This beat is in the sub-row's last entry: restart the prefix.
    pub restart: Signal<In, Bit>,
    /// This beat's window is the sub-row's first: subtract 0.
    pub first: Signal<In, Bit>,
    pub d: Signal<In, Bits<B>>,
    /// With late flags only (one each, else none): the spare's column,
    /// taken instead of `d` while `spare` is set (the segment's skid
    /// register, [`super::stall`]).
    pub d_spare: Vec<Signal<In, Bits<B>>>,
    pub spare: Vec<Signal<In, Bit>>,
    /// The window sum of this lane, registered on `take`.
    pub q: Signal<Out, Bits<B>>,
    v: Signal<Local, Bits<B>>,
    /// With late flags: the column taken, `d` or the spare's.
    col: Vec<Signal<Local, Bits<B>>>,
    sum: Signal<Local, Bits<B>>,
    sub: Signal<Local, Bits<B>>,
    /// With late flags (one element, else none): the prefix plus `d`, plus
    /// the spare's column and plus `r0`, the windows of each, and the
    /// beat's window.
    sum_d: Vec<Signal<Local, Bits<B>>>,
    sum_s: Vec<Signal<Local, Bits<B>>>,
    sum_r: Vec<Signal<Local, Bits<B>>>,
    win_d: Vec<Signal<Local, Bits<B>>>,
    win_s: Vec<Signal<Local, Bits<B>>>,
    win_r: Vec<Signal<Local, Bits<B>>>,
    win: Vec<Signal<Local, Bits<B>>>,
    prefix: Vec<Reg<Bits<B>>>,
    r0: Reg<Bits<B>>,
    out: Reg<Bits<B>>,
    back: ShiftDelay<B>,
    mask: Constant<Bits<B>>,
    has_replay: Constant<Bit>,
}

impl<const B: usize> PrefixWindow<B> {
    /// Windows of `2 rx + 1` columns, `t`-way shared lane (1 or 2), sums of
    /// `width` bits; `late_flags` computes ahead of the beat's flags (see
    /// the module doc).
    pub fn new(rx: usize, t: usize, width: usize, late_flags: bool) -> Self {
        assert!((1..=2).contains(&t) && rx >= 1 && (1..=B).contains(&width));
        let n = usize::from(late_flags);
        PrefixWindow {
            clock: Default::default(),
            reset_n: Default::default(),
            take: Default::default(),
            replay: Default::default(),
            capture: Default::default(),
            restart: Default::default(),
            first: Default::default(),
            d: Default::default(),
            d_spare: late(n),
            spare: late(n),
            q: Default::default(),
            v: Default::default(),
            col: late(n),
            sum: Default::default(),
            sub: Default::default(),
            sum_d: late(n),
            sum_s: late(n),
            sum_r: late(n),
            win_d: late(n),
            win_s: late(n),
            win_r: late(n),
            win: late(n),
            prefix: (0..t).map(|_| Default::default()).collect(),
            r0: Default::default(),
            out: Default::default(),
            back: ShiftDelay::new(t * (2 * rx + 1)),
            mask: Constant::new(low_mask(width).into()),
            has_replay: Constant::new(t == 2),
        }
    }
}

/// `n` default-built signals: one with late flags, else none.
fn late<T: Default>(n: usize) -> Vec<T> {
    (0..n).map(|_| T::default()).collect()
}

/// The low `width` bits set.
pub fn low_mask(width: usize) -> u64 {
    if width >= 64 {
        u64::MAX
    } else {
        (1u64 << width) - 1
    }
}

impl<const B: usize> Logic for PrefixWindow<B> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, r0, out);
        self.back.clock.next = self.clock.val();
        for k in 0..self.prefix.len() {
            self.prefix[k].clock.next = self.clock.val();
            self.prefix[k].d.next = self.prefix[k].q.val();
        }

        self.v.next = self.d.val();
        for k in 0..self.col.len() {
            self.col[k].next = self.d.val();
            if self.spare[k].val() {
                self.col[k].next = self.d_spare[k].val();
            }
            self.v.next = self.col[k].val();
        }
        if self.has_replay.val() && self.replay.val() {
            self.v.next = self.r0.q.val();
        }
        // The oldest loop register holds this disparity's prefix.
        self.sum.next = 0.into();
        for k in (self.prefix.len() - 1)..self.prefix.len() {
            self.sum.next = (self.prefix[k].q.val() + self.v.val()) & self.mask.val();
        }
        // Late flags: the same sums and windows, selected last.
        for k in 0..self.sum_d.len() {
            for j in (self.prefix.len() - 1)..self.prefix.len() {
                self.sum_d[k].next = (self.prefix[j].q.val() + self.d.val()) & self.mask.val();
                self.sum_s[k].next =
                    (self.prefix[j].q.val() + self.d_spare[k].val()) & self.mask.val();
                self.sum_r[k].next = (self.prefix[j].q.val() + self.r0.q.val()) & self.mask.val();
            }
            self.win_d[k].next = (self.sum_d[k].val() - self.back.q.val()) & self.mask.val();
            self.win_s[k].next = (self.sum_s[k].val() - self.back.q.val()) & self.mask.val();
            self.win_r[k].next = (self.sum_r[k].val() - self.back.q.val()) & self.mask.val();
            self.sum.next = self.sum_d[k].val();
            self.win[k].next = self.win_d[k].val();
            if self.spare[k].val() {
                self.sum.next = self.sum_s[k].val();
                self.win[k].next = self.win_s[k].val();
            }
            if self.has_replay.val() && self.replay.val() {
                self.sum.next = self.sum_r[k].val();
                self.win[k].next = self.win_r[k].val();
            }
            if self.first.val() {
                self.win[k].next = self.sum.val();
            }
        }
        self.back.shift.next = self.take.val();
        self.back.d.next = self.sum.val();
        self.sub.next = self.back.q.val();
        if self.first.val() {
            self.sub.next = 0.into();
        }

        if self.take.val() {
            self.prefix[0].d.next = self.sum.val();
            if self.restart.val() {
                self.prefix[0].d.next = 0.into();
            }
            for k in 1..self.prefix.len() {
                self.prefix[k].d.next = self.prefix[k - 1].q.val();
            }
            self.out.d.next = (self.sum.val() - self.sub.val()) & self.mask.val();
            for k in 0..self.win.len() {
                self.out.d.next = self.win[k].val();
            }
        }
        if self.capture.val() {
            self.r0.d.next = self.d.val();
            for k in 0..self.col.len() {
                self.r0.d.next = self.col[k].val();
            }
        }
        if !self.reset_n.val() {
            for k in 0..self.prefix.len() {
                self.prefix[k].d.next = 0.into();
            }
        }
        self.q.next = self.out.q.val();
    }
}
