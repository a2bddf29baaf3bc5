//! The guided filter's enables, one copy per group of lanes.
//!
//! The filter's five segments ([`super::gif`]) are elastic: a segment moves
//! when its output register is free or the next segment takes it, and the
//! row passes hold a column while they replay it (the edge replication). So
//! each segment's enable depends on every segment after it, back from the
//! filter's `out_ready` ([`StallCopy`]'s kernel). Computed once, each
//! enable would be a net to every lane of its segment, and the chain would
//! pass through the nets of the segments after it; on an FPGA where place
//! and route replicates no register (ECP5 with nextpnr) those nets were most
//! of the critical path. So every group of lanes (and the filter's own
//! controller, and its row buffers) has a [`StallCopy`]: the same function
//! of kept copies of the registers it depends on, the row passes' entry
//! counters included ([`super::entry_flags`]). The copies are equal in
//! every cycle; no enable net spans more than one group.
//!
//! A copy loads the filter registers' next values (`next_state`):
//!
//! | bit | register |
//! |---|---|
//! | 0 | E's last stage holds a sample's last beat (its output is valid) |
//! | 1 | E's last stage holds a sample's first beat (`held` takes it) |
//! | 2 | D's output register is valid |
//! | 3, 4 | C's last stage is valid; it leaves for D (not above row ry) |
//! | 5 | B's output register is valid |
//! | 6, 7 | A's last stage is valid; it leaves for B |
//! | 8, 9 | B's and D's beat phase (a 2-way lane's second disparity) |

use rust_hdl::prelude::*;

use super::entry_flags::EntryFlags;
use super::kept::KeptReg;

/// Bits a copy loads.
pub const STATE_BITS: usize = 10;

#[derive(LogicBlock)]
pub struct StallCopy {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub out_ready: Signal<In, Bit>,
    /// The registers' next values (the table above).
    pub next_state: Vec<Signal<In, Bit>>,
    pub en_a: Signal<Out, Bit>,
    pub en_b: Signal<Out, Bit>,
    pub fire_b: Signal<Out, Bit>,
    pub en_c: Signal<Out, Bit>,
    pub en_d: Signal<Out, Bit>,
    pub fire_d: Signal<Out, Bit>,
    pub en_e: Signal<Out, Bit>,
    /// E's last stage holds a sample's first beat.
    pub e_hold: Signal<Out, Bit>,
    /// The row passes' beat phase (the copies of B's and D's).
    pub b_phase: Signal<Out, Bit>,
    pub d_phase: Signal<Out, Bit>,
    /// The row passes' entry flags (`EntryFlags`).
    pub b_replay: Signal<Out, Bit>,
    pub b_last: Signal<Out, Bit>,
    pub b_first: Signal<Out, Bit>,
    pub b_out: Signal<Out, Bit>,
    pub b_zero: Signal<Out, Bit>,
    pub d_replay: Signal<Out, Bit>,
    pub d_last: Signal<Out, Bit>,
    pub d_first: Signal<Out, Bit>,
    pub d_out: Signal<Out, Bit>,
    pub d_zero: Signal<Out, Bit>,
    state: Vec<KeptReg<Bit>>,
    bflags: EntryFlags,
    dflags: EntryFlags,
    b_last_ph: Signal<Local, Bit>,
    d_last_ph: Signal<Local, Bit>,
    b_consume: Signal<Local, Bit>,
    d_consume: Signal<Local, Bit>,
    shared: Constant<Bit>,
}

impl StallCopy {
    /// Sub-rows of `w` columns, row windows of `2 rx + 1`; `t`-way lanes.
    pub fn new(w: usize, rx: usize, t: usize) -> Self {
        StallCopy {
            clock: Default::default(),
            reset_n: Default::default(),
            out_ready: Default::default(),
            next_state: (0..STATE_BITS).map(|_| Default::default()).collect(),
            en_a: Default::default(),
            en_b: Default::default(),
            fire_b: Default::default(),
            en_c: Default::default(),
            en_d: Default::default(),
            fire_d: Default::default(),
            en_e: Default::default(),
            e_hold: Default::default(),
            b_phase: Default::default(),
            d_phase: Default::default(),
            b_replay: Default::default(),
            b_last: Default::default(),
            b_first: Default::default(),
            b_out: Default::default(),
            b_zero: Default::default(),
            d_replay: Default::default(),
            d_last: Default::default(),
            d_first: Default::default(),
            d_out: Default::default(),
            d_zero: Default::default(),
            state: (0..STATE_BITS).map(|_| Default::default()).collect(),
            bflags: EntryFlags::new(w, rx),
            dflags: EntryFlags::new(w, rx),
            b_last_ph: Default::default(),
            d_last_ph: Default::default(),
            b_consume: Default::default(),
            d_consume: Default::default(),
            shared: Constant::new(t == 2),
        }
    }
}

impl Logic for StallCopy {
    // The consume rules read as the module doc states them: a live entry
    // unless kept, or a kept column's last replay.
    #[allow(clippy::nonminimal_bool)]
    #[hdl_gen]
    fn update(&mut self) {
        for k in 0..self.state.len() {
            self.state[k].clock.next = self.clock.val();
            self.state[k].d.next = self.next_state[k].val();
        }
        // A sample's last beat: the second of a 2-way lane, else every beat.
        self.b_last_ph.next = self.state[8].q.val() || !self.shared.val();
        self.d_last_ph.next = self.state[9].q.val() || !self.shared.val();
        // E moves when its output register is free or taken.
        self.en_e.next = !self.state[0].q.val() || self.out_ready.val();
        self.en_d.next = !self.state[2].q.val() || self.en_e.val();
        self.fire_d.next = self.en_d.val() && self.state[3].q.val() && self.state[4].q.val();
        // D takes C's beat at its last use: a live entry's, unless its column
        // is kept for replays, or a kept column's last replay.
        self.d_consume.next = self.fire_d.val()
            && ((!self.dflags.replay.val() && !(self.d_last_ph.val() && self.dflags.keep.val()))
                || (self.dflags.replay.val() && self.d_last_ph.val() && self.dflags.end.val()));
        self.en_c.next = !self.state[3].q.val() || !self.state[4].q.val() || self.d_consume.val();
        self.en_b.next = !self.state[5].q.val() || self.en_c.val();
        self.fire_b.next = self.en_b.val() && self.state[6].q.val() && self.state[7].q.val();
        self.b_consume.next = self.fire_b.val()
            && ((!self.bflags.replay.val() && !(self.b_last_ph.val() && self.bflags.keep.val()))
                || (self.bflags.replay.val() && self.b_last_ph.val() && self.bflags.end.val()));
        self.en_a.next = !self.state[6].q.val() || !self.state[7].q.val() || self.b_consume.val();
        // The row passes' entries move on after a sample's last beat.
        self.bflags.clock.next = self.clock.val();
        self.bflags.reset_n.next = self.reset_n.val();
        self.bflags.advance.next = self.fire_b.val() && self.b_last_ph.val();
        self.dflags.clock.next = self.clock.val();
        self.dflags.reset_n.next = self.reset_n.val();
        self.dflags.advance.next = self.fire_d.val() && self.d_last_ph.val();
        self.e_hold.next = self.state[1].q.val();
        self.b_phase.next = self.state[8].q.val();
        self.d_phase.next = self.state[9].q.val();
        self.b_replay.next = self.bflags.replay.val();
        self.b_last.next = self.bflags.last.val();
        self.b_first.next = self.bflags.first.val();
        self.b_out.next = self.bflags.out.val();
        self.b_zero.next = self.bflags.zero.val();
        self.d_replay.next = self.dflags.replay.val();
        self.d_last.next = self.dflags.last.val();
        self.d_first.next = self.dflags.first.val();
        self.d_out.next = self.dflags.out.val();
        self.d_zero.next = self.dflags.zero.val();
    }
}
