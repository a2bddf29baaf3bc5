//! Stage 5: winner-take-all, left and right disparity maps, as hardware.
//!
//! Matches [`crate::model::wta::Wta`] bit for bit: per output position x,
//! `dL(x) = argmin_d q(x, d)` (`Wta::offer`) and `dR(x) = argmin_d q(x + d, d)`
//! over `x + d < W` (`Wta::offer_diagonal`), ties to the lowest d.
//!
//! Stream: one vector of `dmax` filtered costs per beat (signed 16 bits each,
//! d = 0 in bits [15:0], `V = 16 * dmax`, see [`q_vector_bits`]), `in_sof` on
//! the first of a frame (it also resets the x counter), valid/ready on both
//! sides. Output per position, in raster order: [`DisparityPair`] (both maps
//! at the same x), `out_sof`, `out_eol`.
//!
//! Structure:
//! - input register (P0): the cost vector of a *push* and what that push
//!   outputs (position flags, the right map's mask);
//! - left map: a comparator tree over P0's vector; its result is delayed by
//!   dmax-1 pushes to line up with the right map;
//! - right map: lane d of P0 delayed by dmax-1-d pushes ([`SkewDelay`]), so
//!   that at push x+dmax-1 the tree sees q(x+d, d) for every d;
//! - comparator trees: ceil(log2 dmax) register stages; a node keeps its
//!   lower-d input unless the upper one is strictly smaller (costs compared
//!   in offset binary, i.e. as signed numbers). Lanes past dmax (padding to
//!   a power of two) and right-map lanes with x + d >= W are replaced by the
//!   largest value: they are always a set of *highest* lanes and d = 0 is
//!   never among them, so with the tie rule they can never win.
//!
//! Lag: dmax-1 samples (the output at x needs the input at x+dmax-1). The
//! tail of a row (its last dmax-1 outputs) is driven by further pushes: the
//! next row's first dmax-1 samples, which output nothing of their own, or,
//! while no sample of the next row has arrived, pushes the block makes by
//! itself in cycles with no input. So a row's tail follows its last sample
//! without waiting, the frame's tail leaves by itself, `in_ready` is never
//! dropped and back-to-back rows and frames stream at one sample per cycle.
//! (Once the next row has started, its samples drive the rest of the tail:
//! a self-made push between them would break their delay lines.) This needs
//! `W >= dmax`, as the config requires.
//!
//! Latency: a push reaches the output register `ceil(log2 dmax) + 2` enabled
//! cycles after it was accepted.

use rust_hdl::prelude::*;

use super::cvc::MAX_DMAX;
use super::disparity::DisparityPair;
use super::dwt::MAX_DIM;
use super::reg::Reg;
use super::skew::SkewDelay;

/// Width of the WTA's input cost vector for `dmax` disparities.
pub const fn q_vector_bits(dmax: usize) -> usize {
    16 * dmax
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WtaParamError {
    #[error("dmax = {dmax} outside 2..={MAX_DMAX}")]
    Dmax { dmax: usize },
    #[error("frame width {w} outside dmax..={MAX_DIM} (dmax = {dmax})")]
    Width { w: usize, dmax: usize },
    #[error("WinnerTakeAll<{v}> carries {v} bits of costs, dmax = {dmax} needs {} (use q_vector_bits(dmax))", 16 * dmax)]
    VectorWidth { v: usize, dmax: usize },
}

#[derive(LogicBlock)]
pub struct WinnerTakeAll<const V: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Bits<V>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, DisparityPair>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    row_end: Signal<Local, Bit>,
    self_push: Signal<Local, Bit>,
    push: Signal<Local, Bit>,
    emit_new: Signal<Local, Bit>,
    emit_tail: Signal<Local, Bit>,
    od_l: Signal<Local, Bits<8>>,
    od_r: Signal<Local, Bits<8>>,
    // tree leaves (offset binary), lanes 0..P
    leaf_l: Vec<Signal<Local, Bits<16>>>,
    leaf_r: Vec<Signal<Local, Bits<16>>>,
    // position and tail state
    x: Reg<Bits<12>>,
    row_first: Reg<Bit>,
    tail: Reg<Bit>,
    tc: Reg<Bits<8>>,
    // P0: the push, whether it outputs, and the output's flags
    p0: Reg<Bit>,
    e0: Reg<Bit>,
    s0: Reg<Bit>,
    l0: Reg<Bit>,
    q0: Reg<Bits<V>>,
    // right-map mask of P0's push for lanes 1..dmax (entry k: lane k+1)
    mask: Vec<Reg<Bit>>,
    /// The right map's lane delays: absent for a left-only WTA.
    skew: Vec<SkewDelay<V>>,
    // trees, heap order: node n (1..P) at [n-1], its inputs at [2n-1], [2n];
    // the winning cost (offset binary) and its disparity, which is built
    // from the top bit down: each level shifts its input's decisions right
    // and puts its own in bit 7
    lc: Vec<Reg<Bits<16>>>,
    ld: Vec<Reg<Bits<8>>>,
    rc: Vec<Reg<Bits<16>>>,
    rd: Vec<Reg<Bits<8>>>,
    // P0's flags alongside the tree levels, and the left map's delay line
    f_push: Vec<Reg<Bit>>,
    f_emit: Vec<Reg<Bit>>,
    f_sof: Vec<Reg<Bit>>,
    f_eol: Vec<Reg<Bit>>,
    dl: Vec<Reg<Bits<8>>>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<DisparityPair>,
    last_x: Constant<Bits<12>>,
    lag: Constant<Bits<12>>,
    last_tc: Constant<Bits<8>>,
    sign16: Constant<Bits<16>>,
    never: Constant<Bits<16>>,
    top_bit: Constant<Bits<8>>,
    disp_shift: Constant<Bits<4>>,
    _w: usize,
    _dmax: usize,
    _p: usize,
    // the right map's lanes: dmax and P, or 0 for a left-only WTA
    _dmax_r: usize,
    _p_r: usize,
    _mask_n1: usize,
}

impl<const V: usize> WinnerTakeAll<V> {
    /// A WTA for rows of `w` positions and disparities `0..dmax`; `V` must be
    /// `q_vector_bits(dmax)`, and `dmax <= w`.
    pub fn new(w: usize, dmax: usize) -> Result<Self, WtaParamError> {
        Self::build(w, dmax, true)
    }

    /// A WTA with the left map only (`out_data.r` = 0): the right-guided
    /// core filters a separate right volume, so the diagonal search and its
    /// lane delays are left out. Same stream, lag and latency as [`Self::new`].
    pub fn left_only(w: usize, dmax: usize) -> Result<Self, WtaParamError> {
        Self::build(w, dmax, false)
    }

    fn build(w: usize, dmax: usize, diagonal: bool) -> Result<Self, WtaParamError> {
        if !(2..=MAX_DMAX).contains(&dmax) {
            return Err(WtaParamError::Dmax { dmax });
        }
        if !(dmax..=MAX_DIM).contains(&w) {
            return Err(WtaParamError::Width { w, dmax });
        }
        if V != q_vector_bits(dmax) {
            return Err(WtaParamError::VectorWidth { v: V, dmax });
        }
        let p = dmax.next_power_of_two();
        let levels = p.trailing_zeros() as usize;
        let (dmax_r, p_r) = if diagonal { (dmax, p) } else { (0, 0) };
        Ok(WinnerTakeAll {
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
            fire: Default::default(),
            cx: Default::default(),
            row_end: Default::default(),
            self_push: Default::default(),
            push: Default::default(),
            emit_new: Default::default(),
            emit_tail: Default::default(),
            od_l: Default::default(),
            od_r: Default::default(),
            leaf_l: (0..p).map(|_| Default::default()).collect(),
            leaf_r: (0..p_r).map(|_| Default::default()).collect(),
            x: Default::default(),
            row_first: Default::default(),
            tail: Default::default(),
            tc: Default::default(),
            p0: Default::default(),
            e0: Default::default(),
            s0: Default::default(),
            l0: Default::default(),
            q0: Default::default(),
            mask: (1..dmax_r).map(|_| Default::default()).collect(),
            skew: if diagonal {
                vec![Default::default()]
            } else {
                vec![]
            },
            lc: (1..p).map(|_| Default::default()).collect(),
            ld: (1..p).map(|_| Default::default()).collect(),
            rc: (1..p_r.max(1)).map(|_| Default::default()).collect(),
            rd: (1..p_r.max(1)).map(|_| Default::default()).collect(),
            f_push: (0..levels).map(|_| Default::default()).collect(),
            f_emit: (0..levels).map(|_| Default::default()).collect(),
            f_sof: (0..levels).map(|_| Default::default()).collect(),
            f_eol: (0..levels).map(|_| Default::default()).collect(),
            dl: (1..dmax).map(|_| Default::default()).collect(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            last_x: Constant::new((w as u64 - 1).into()),
            lag: Constant::new((dmax as u64 - 1).into()),
            last_tc: Constant::new((dmax as u64 - 2).into()),
            sign16: Constant::new(0x8000u64.into()),
            never: Constant::new(0xffffu64.into()),
            top_bit: Constant::new(0x80u64.into()),
            disp_shift: Constant::new(((8 - levels) as u64).into()),
            _w: w,
            _dmax: dmax,
            _p: p,
            _dmax_r: dmax_r,
            _p_r: p_r,
            _mask_n1: dmax_r.saturating_sub(2),
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn dmax(&self) -> usize {
        self._dmax
    }
    /// Output positions behind the input (dmax - 1).
    pub fn lag(&self) -> usize {
        self._dmax - 1
    }
    /// Register stages of each comparator tree, ceil(log2 dmax).
    pub fn tree_levels(&self) -> usize {
        self.f_push.len()
    }
}

impl<const V: usize> Logic for WinnerTakeAll<V> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, x, row_first, tail, tc, p0, e0, s0, l0, q0, ov, osof, oeol, od);
        for i in 0..self.skew.len() {
            self.skew[i].clock.next = self.clock.val();
        }
        for k in 0..self.mask.len() {
            self.mask[k].clock.next = self.clock.val();
            self.mask[k].d.next = self.mask[k].q.val();
        }
        for k in 0..self.dl.len() {
            self.dl[k].clock.next = self.clock.val();
            self.dl[k].d.next = self.dl[k].q.val();
        }
        for n in 0..self.lc.len() {
            self.lc[n].clock.next = self.clock.val();
            self.lc[n].d.next = self.lc[n].q.val();
            self.ld[n].clock.next = self.clock.val();
            self.ld[n].d.next = self.ld[n].q.val();
        }
        for n in 0..self.rc.len() {
            self.rc[n].clock.next = self.clock.val();
            self.rc[n].d.next = self.rc[n].q.val();
            self.rd[n].clock.next = self.clock.val();
            self.rd[n].d.next = self.rd[n].q.val();
        }
        for j in 0..self.f_push.len() {
            self.f_push[j].clock.next = self.clock.val();
            self.f_push[j].d.next = self.f_push[j].q.val();
            self.f_emit[j].clock.next = self.clock.val();
            self.f_emit[j].d.next = self.f_emit[j].q.val();
            self.f_sof[j].clock.next = self.clock.val();
            self.f_sof[j].d.next = self.f_sof[j].q.val();
            self.f_eol[j].clock.next = self.clock.val();
            self.f_eol[j].d.next = self.f_eol[j].q.val();
        }

        // The whole pipeline moves when the output register is free or read.
        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.in_ready.next = self.en.val();
        self.fire.next = self.in_valid.val() && self.en.val();

        // Position of the offered sample; a frame start resynchronises it.
        self.cx.next = self.x.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
        }
        self.row_end.next = self.cx.val() == self.last_x.val();

        // A push is an accepted sample, or, while a row's tail is pending and
        // the next row has not started, a cycle without one.
        self.self_push.next =
            self.en.val() && self.tail.q.val() && !self.fire.val() && (self.x.q.val() == 0);
        self.push.next = self.fire.val() || self.self_push.val();
        // Outputs: the current row's x - (dmax-1), or the pending tail's
        // next one (never both: a tail is over before x reaches dmax-1).
        self.emit_new.next = self.fire.val() && (self.cx.val() >= self.lag.val());
        self.emit_tail.next = self.push.val() && self.tail.q.val();

        if self.fire.val() {
            if self.row_end.val() {
                self.x.d.next = 0.into();
            } else {
                self.x.d.next = self.cx.val() + 1;
            }
            if self.in_sof.val() {
                self.row_first.d.next = true;
            }
            if self.row_end.val() {
                self.row_first.d.next = false;
            }
        }
        if self.push.val() {
            if self.tail.q.val() {
                self.tc.d.next = self.tc.q.val() + 1;
                if self.tc.q.val() == self.last_tc.val() {
                    self.tail.d.next = false;
                }
            }
            if self.fire.val() && self.row_end.val() {
                self.tail.d.next = true;
                self.tc.d.next = 0.into();
            }
            // Right-map mask of this push: tail output W-dmax+1+tc reaches
            // past the row end in lanes d >= dmax-1-tc, one lane more than
            // the previous push; an in-row output masks nothing.
            for k in 0..self._mask_n1 {
                self.mask[k].d.next = self.emit_tail.val() && self.mask[k + 1].q.val();
            }
            for k in self._mask_n1..self.mask.len() {
                self.mask[k].d.next = self.emit_tail.val();
            }
        }

        if self.en.val() {
            self.p0.d.next = self.push.val();
            self.e0.d.next = self.emit_new.val() || self.emit_tail.val();
            self.s0.d.next = self.emit_new.val()
                && (self.cx.val() == self.lag.val())
                && (self.in_sof.val() || self.row_first.q.val());
            self.l0.d.next = self.emit_tail.val() && (self.tc.q.val() == self.last_tc.val());
            self.q0.d.next = self.in_data.val();
        }

        // The right map's lanes advance with every push.
        for i in 0..self.skew.len() {
            self.skew[i].shift.next = self.en.val() && self.p0.q.val();
            self.skew[i].d.next = self.q0.q.val();
        }

        // Leaves in offset binary (unsigned order = signed order).
        for d in 0..self._dmax {
            self.leaf_l[d].next = self.q0.q.val().get_bits::<16>(16 * d) ^ self.sign16.val();
        }
        for i in 0..self.skew.len() {
            self.leaf_r[0].next = self.skew[i].q.val().get_bits::<16>(0) ^ self.sign16.val();
            for d in 1..self._dmax_r {
                self.leaf_r[d].next =
                    self.skew[i].q.val().get_bits::<16>(16 * d) ^ self.sign16.val();
                if self.mask[d - 1].q.val() {
                    self.leaf_r[d].next = self.never.val();
                }
            }
        }
        for d in self._dmax..self._p {
            self.leaf_l[d].next = self.never.val();
        }
        for d in self._dmax_r..self._p_r {
            self.leaf_r[d].next = self.never.val();
        }

        if self.en.val() {
            // Lowest tree level: pairs of leaves.
            for p in self._p..(self._p + 1) {
                for n in (self._p / 2)..self._p {
                    if self.leaf_l[2 * n + 1 - p].val() < self.leaf_l[2 * n - p].val() {
                        self.lc[n - 1].d.next = self.leaf_l[2 * n + 1 - p].val();
                        self.ld[n - 1].d.next = self.top_bit.val();
                    } else {
                        self.lc[n - 1].d.next = self.leaf_l[2 * n - p].val();
                        self.ld[n - 1].d.next = 0.into();
                    }
                }
            }
            for p in self._p_r..(self._p_r + 1) {
                for n in (self._p_r / 2)..self._p_r {
                    if self.leaf_r[2 * n + 1 - p].val() < self.leaf_r[2 * n - p].val() {
                        self.rc[n - 1].d.next = self.leaf_r[2 * n + 1 - p].val();
                        self.rd[n - 1].d.next = self.top_bit.val();
                    } else {
                        self.rc[n - 1].d.next = self.leaf_r[2 * n - p].val();
                        self.rd[n - 1].d.next = 0.into();
                    }
                }
            }
            // Upper levels: the lower child [2n-1] unless the upper [2n]
            // is strictly smaller; this level's decision goes in bit 7.
            for n in 1..(self._p / 2) {
                if self.lc[2 * n].q.val() < self.lc[2 * n - 1].q.val() {
                    self.lc[n - 1].d.next = self.lc[2 * n].q.val();
                    self.ld[n - 1].d.next = (self.ld[2 * n].q.val() >> 1) | self.top_bit.val();
                } else {
                    self.lc[n - 1].d.next = self.lc[2 * n - 1].q.val();
                    self.ld[n - 1].d.next = self.ld[2 * n - 1].q.val() >> 1;
                }
            }
            for n in 1..(self._p_r / 2) {
                if self.rc[2 * n].q.val() < self.rc[2 * n - 1].q.val() {
                    self.rc[n - 1].d.next = self.rc[2 * n].q.val();
                    self.rd[n - 1].d.next = (self.rd[2 * n].q.val() >> 1) | self.top_bit.val();
                } else {
                    self.rc[n - 1].d.next = self.rc[2 * n - 1].q.val();
                    self.rd[n - 1].d.next = self.rd[2 * n - 1].q.val() >> 1;
                }
            }
            // The push's flags travel with it.
            self.f_push[0].d.next = self.p0.q.val();
            self.f_emit[0].d.next = self.e0.q.val();
            self.f_sof[0].d.next = self.s0.q.val();
            self.f_eol[0].d.next = self.l0.q.val();
            for j in 1..self.f_push.len() {
                self.f_push[j].d.next = self.f_push[j - 1].q.val();
                self.f_emit[j].d.next = self.f_emit[j - 1].q.val();
                self.f_sof[j].d.next = self.f_sof[j - 1].q.val();
                self.f_eol[j].d.next = self.f_eol[j - 1].q.val();
            }
        }

        // At the roots: the left winner of each push waits dmax-1 pushes for
        // the right winner of the same position.
        for j in (self.f_push.len() - 1)..self.f_push.len() {
            if self.en.val() && self.f_push[j].q.val() {
                self.dl[0].d.next = self.ld[0].q.val();
                for k in 1..self.dl.len() {
                    self.dl[k].d.next = self.dl[k - 1].q.val();
                }
            }
            if self.en.val() {
                self.ov.d.next = self.f_emit[j].q.val();
                self.osof.d.next = self.f_sof[j].q.val();
                self.oeol.d.next = self.f_eol[j].q.val();
            }
        }
        self.od_l.next = 0.into();
        for k in (self.dl.len() - 1)..self.dl.len() {
            self.od_l.next = self.dl[k].q.val() >> self.disp_shift.val();
        }
        self.od_r.next = 0.into();
        for _i in 0..self.skew.len() {
            self.od_r.next = self.rd[0].q.val() >> self.disp_shift.val();
        }
        if self.en.val() {
            self.od.d.next.l = self.od_l.val();
            self.od.d.next.r = self.od_r.val();
        }

        // Synchronous active-low reset of the control state.
        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.row_first.d.next = false;
            self.tail.d.next = false;
            self.p0.d.next = false;
            self.e0.d.next = false;
            for j in 0..self.f_push.len() {
                self.f_push[j].d.next = false;
                self.f_emit[j].d.next = false;
            }
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
