//! The guided filter's enables, one copy per group of lanes (or per lane).
//!
//! The filter's five segments ([`super::gif`]) are elastic: a segment moves
//! when its output register is free or the next segment takes it, and the
//! row passes hold a column while they replay it (the edge replication). So
//! the enables of B to E depend on every segment after them, back from the
//! filter's `out_ready` ([`StallCopy`]'s kernel); A's is a register (the
//! spare, below). Computed once, each
//! enable would be a net to every lane of its segment, and the chain would
//! pass through the nets of the segments after it; on an FPGA where place
//! and route replicates no register (ECP5 with nextpnr) those nets were most
//! of the critical path. So every group of lanes ([`lanes_per_copy`]), and
//! the filter's own controller, and its row buffers, has a [`StallCopy`]: the same function
//! of kept copies of the registers it depends on, the row passes' entry
//! counters included ([`super::entry_flags`]). The copies are equal in
//! every cycle; no enable net spans more than one group.
//!
//! Inside a copy the chain (`chain_*`) and the enables it gives its lanes
//! are separate LUTs: each enable the lanes take is one more LUT on the
//! chain, of a second set of kept registers (`lane_*`), so it cannot be
//! merged with its chain link. A link then drives only the next link and
//! one output LUT, so place and route keeps the chain together; only the
//! last net of each enable spans the lanes. (With the link driving its
//! lanes too, every link was placed among the lanes and the chain crossed
//! its group four times: 15.5 ns of routing at the ecp5 preset.)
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
//!
//! Between A and B is a skid register, the *spare*: when A moves while B
//! keeps A's last beat, that beat waits in the spare, and A stops until B
//! has taken it. So A's enable is `!spare`, a register: the chain ends at
//! B, and A (the input's ready, the row buffers' enables) starts from
//! registers. Each copy computes the spare's flag itself (`spare`, and
//! `lane_spare` for its lanes), from its own chain; the lanes load the
//! spare's data whenever A moves and read it while the flag is set.
//!
//! Where every lane has its own copy (ECP5, [`spare_before_d`]) a second
//! spare sits between C and D, the same way: C's enable is `!c_spare`, a
//! register, and B's is one LUT of registers. The chain then ends at D, and
//! no enable a lane takes is more than one LUT from a register.

use rust_hdl::prelude::*;

use super::dsp::Multipliers;
use super::entry_flags::EntryFlags;
use super::kept::KeptReg;

/// Lanes that share one copy, by family. Vivado replicates a register whose
/// fanout spans the die by itself (phys_opt), so four lanes share one on a
/// Xilinx part. On an ECP5, nextpnr replicates nothing, and a group of four
/// lanes already spans much of the die (their row buffers are packed into
/// shared block RAMs): a row pass's entry flag crossed 40 tiles, 5.0 ns, to
/// reach its lanes. So every lane has its own copy there: at the ecp5 preset
/// (nextpnr, seed 1) 59.1 MHz against 54.6 with four lanes a copy, for about
/// 1,500 LUT4 and 1,000 FF.
pub fn lanes_per_copy(mul: Multipliers) -> usize {
    match mul {
        Multipliers::Dsp48e1 => 4,
        Multipliers::Mult18x18 => 1,
    }
}

/// Whether a spare sits between C and D too. On an ECP5 (one copy per lane)
/// C's enable, a combinational chain from D's entry flags, drove each lane's
/// coefficient units and column taps, about 740 sinks a lane: the routed
/// critical path of the ecp5 preset (16.7 ns, 12.3 of them routing). On a
/// Xilinx part four lanes share a copy and Vivado replicates the enable
/// itself; there the spare would cost 48 FF and a multiplexer per lane.
pub fn spare_before_d(mul: Multipliers) -> bool {
    lanes_per_copy(mul) == 1
}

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
    /// The spare holds A's last beat (B reads it instead of A's last stage).
    pub a_spare: Signal<Out, Bit>,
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
    /// The spare between C and D holds C's last beat (one bit where
    /// [`spare_before_d`], else none).
    pub c_spare: Vec<Signal<Out, Bit>>,
    state: Vec<KeptReg<Bit>>,
    /// The spare's flag (the chain's copy, and the lanes').
    spare: KeptReg<Bit>,
    lane_spare: KeptReg<Bit>,
    /// B has a beat from A: the spare's, or A's last stage's (for B).
    a_ready: Signal<Local, Bit>,
    spare_next: Signal<Local, Bit>,
    /// The copies of state bits 0, 2, 3, 4, 5, 6 and 7 that the lanes'
    /// enables read.
    lane_e: KeptReg<Bit>,
    lane_d: KeptReg<Bit>,
    lane_cv: KeptReg<Bit>,
    lane_cout: KeptReg<Bit>,
    lane_b: KeptReg<Bit>,
    lane_av: KeptReg<Bit>,
    lane_aout: KeptReg<Bit>,
    chain_en_e: Signal<Local, Bit>,
    chain_en_d: Signal<Local, Bit>,
    chain_fire_d: Signal<Local, Bit>,
    chain_en_c: Signal<Local, Bit>,
    chain_en_b: Signal<Local, Bit>,
    chain_fire_b: Signal<Local, Bit>,
    bflags: EntryFlags,
    dflags: EntryFlags,
    b_last_ph: Signal<Local, Bit>,
    d_last_ph: Signal<Local, Bit>,
    b_consume: Signal<Local, Bit>,
    d_consume: Signal<Local, Bit>,
    shared: Constant<Bit>,
    /// The C-D spare's flag (the chain's copy, the lanes'), D has a beat
    /// from C, and the flag's next value: one each where there is a spare.
    cd_spare: Vec<KeptReg<Bit>>,
    lane_cd_spare: Vec<KeptReg<Bit>>,
    c_ready: Vec<Signal<Local, Bit>>,
    cd_spare_next: Vec<Signal<Local, Bit>>,
    _cd: usize,
}

impl StallCopy {
    /// Sub-rows of `w` columns, row windows of `2 rx + 1`; `t`-way lanes;
    /// `cd_spare`: a spare between C and D ([`spare_before_d`]).
    pub fn new(w: usize, rx: usize, t: usize, cd_spare: bool) -> Self {
        let cd = usize::from(cd_spare);
        StallCopy {
            clock: Default::default(),
            reset_n: Default::default(),
            out_ready: Default::default(),
            next_state: (0..STATE_BITS).map(|_| Default::default()).collect(),
            en_a: Default::default(),
            a_spare: Default::default(),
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
            spare: Default::default(),
            lane_spare: Default::default(),
            a_ready: Default::default(),
            spare_next: Default::default(),
            lane_e: Default::default(),
            lane_d: Default::default(),
            lane_cv: Default::default(),
            lane_cout: Default::default(),
            lane_b: Default::default(),
            lane_av: Default::default(),
            lane_aout: Default::default(),
            chain_en_e: Default::default(),
            chain_en_d: Default::default(),
            chain_fire_d: Default::default(),
            chain_en_c: Default::default(),
            chain_en_b: Default::default(),
            chain_fire_b: Default::default(),
            bflags: EntryFlags::new(w, rx),
            dflags: EntryFlags::new(w, rx),
            b_last_ph: Default::default(),
            d_last_ph: Default::default(),
            b_consume: Default::default(),
            d_consume: Default::default(),
            shared: Constant::new(t == 2),
            c_spare: (0..cd).map(|_| Default::default()).collect(),
            cd_spare: (0..cd).map(|_| Default::default()).collect(),
            lane_cd_spare: (0..cd).map(|_| Default::default()).collect(),
            c_ready: (0..cd).map(|_| Default::default()).collect(),
            cd_spare_next: (0..cd).map(|_| Default::default()).collect(),
            _cd: cd,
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
        dff_setup!(
            self, clock, spare, lane_spare, lane_e, lane_d, lane_cv, lane_cout, lane_b, lane_av,
            lane_aout
        );
        self.lane_e.d.next = self.next_state[0].val();
        self.lane_d.d.next = self.next_state[2].val();
        self.lane_cv.d.next = self.next_state[3].val();
        self.lane_cout.d.next = self.next_state[4].val();
        self.lane_b.d.next = self.next_state[5].val();
        self.lane_av.d.next = self.next_state[6].val();
        self.lane_aout.d.next = self.next_state[7].val();
        // The chain. E moves when its output register is free or taken.
        self.chain_en_e.next = !self.state[0].q.val() || self.out_ready.val();
        self.chain_en_d.next = !self.state[2].q.val() || self.chain_en_e.val();
        // Without a C-D spare D has C's beat when C's last stage holds one;
        // with it, from the spare or C's last stage.
        for _k in self._cd..1 {
            self.chain_fire_d.next =
                self.chain_en_d.val() && self.state[3].q.val() && self.state[4].q.val();
        }
        for k in 0..self._cd {
            self.cd_spare[k].clock.next = self.clock.val();
            self.lane_cd_spare[k].clock.next = self.clock.val();
            self.c_ready[k].next =
                self.cd_spare[k].q.val() || (self.state[3].q.val() && self.state[4].q.val());
            self.chain_fire_d.next = self.chain_en_d.val() && self.c_ready[k].val();
        }
        // D takes C's beat at its last use: a live entry's, unless its column
        // is kept for replays, or a kept column's last replay.
        self.d_consume.next = self.chain_fire_d.val()
            && ((!self.dflags.replay.val() && !(self.d_last_ph.val() && self.dflags.keep.val()))
                || (self.dflags.replay.val() && self.d_last_ph.val() && self.dflags.end.val()));
        for _k in self._cd..1 {
            self.chain_en_c.next =
                !self.state[3].q.val() || !self.state[4].q.val() || self.d_consume.val();
        }
        // The C-D spare, as the A-B one below: C moves while it is empty.
        for k in 0..self._cd {
            self.chain_en_c.next = !self.cd_spare[k].q.val();
            self.cd_spare_next[k].next =
                self.c_ready[k].val() && !self.d_consume.val() && self.reset_n.val();
            self.cd_spare[k].d.next = self.cd_spare_next[k].val();
            self.lane_cd_spare[k].d.next = self.cd_spare_next[k].val();
        }
        self.chain_en_b.next = !self.state[5].q.val() || self.chain_en_c.val();
        self.a_ready.next = self.spare.q.val() || (self.state[6].q.val() && self.state[7].q.val());
        self.chain_fire_b.next = self.chain_en_b.val() && self.a_ready.val();
        self.b_consume.next = self.chain_fire_b.val()
            && ((!self.bflags.replay.val() && !(self.b_last_ph.val() && self.bflags.keep.val()))
                || (self.bflags.replay.val() && self.b_last_ph.val() && self.bflags.end.val()));
        // The spare: B's beat from A stays until B takes it; while the spare
        // is empty A moves, and its last beat for B, unless taken, goes there.
        self.spare_next.next = self.a_ready.val() && !self.b_consume.val() && self.reset_n.val();
        self.spare.d.next = self.spare_next.val();
        self.lane_spare.d.next = self.spare_next.val();
        // The lanes' enables: the same functions, each from one chain link
        // and the lane copies.
        self.en_e.next = !self.lane_e.q.val() || self.out_ready.val();
        self.en_d.next = !self.lane_d.q.val() || self.chain_en_e.val();
        for _k in self._cd..1 {
            self.fire_d.next = (!self.lane_d.q.val() || self.chain_en_e.val())
                && self.lane_cv.q.val()
                && self.lane_cout.q.val();
            self.en_c.next =
                !self.lane_cv.q.val() || !self.lane_cout.q.val() || self.d_consume.val();
        }
        for k in 0..self._cd {
            self.fire_d.next = (!self.lane_d.q.val() || self.chain_en_e.val())
                && (self.lane_cd_spare[k].q.val()
                    || (self.lane_cv.q.val() && self.lane_cout.q.val()));
            self.en_c.next = !self.lane_cd_spare[k].q.val();
            self.c_spare[k].next = self.lane_cd_spare[k].q.val();
        }
        self.en_b.next = !self.lane_b.q.val() || self.chain_en_c.val();
        self.fire_b.next = (!self.lane_b.q.val() || self.chain_en_c.val())
            && (self.lane_spare.q.val() || (self.lane_av.q.val() && self.lane_aout.q.val()));
        self.en_a.next = !self.lane_spare.q.val();
        self.a_spare.next = self.lane_spare.q.val();
        // The row passes' entries move on after a sample's last beat.
        self.bflags.clock.next = self.clock.val();
        self.bflags.reset_n.next = self.reset_n.val();
        self.bflags.advance.next = self.chain_fire_b.val() && self.b_last_ph.val();
        self.dflags.clock.next = self.clock.val();
        self.dflags.reset_n.next = self.reset_n.val();
        self.dflags.advance.next = self.chain_fire_d.val() && self.d_last_ph.val();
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
