//! Stage 3: the cost-volume unit (CVC), as hardware: one cost computation
//! unit (CCU) per disparity behind a shift register of right-view samples.
//!
//! Matches [`crate::model::cost::CostParams::cost`] for every `d` in
//! `0..dmax` (left-referenced: left pixel x against right pixel x - d), with
//! `cost_max` where `x < d`, bit for bit.
//!
//! Stream: one [`GreyGradSample`] per beat (the grey + gradient block's
//! output), `in_sof` on the first of a frame (it also resets the x
//! counter), valid/ready on both sides. Output per pixel, in the same order:
//! - `out_data`: the `dmax` costs, 8 bits each, d = 0 in bits [7:0], d in
//!   bits [8d+7:8d] (`V = 8 * dmax` bits, see [`cost_vector_bits`]);
//! - `out_guide`: the left grey, the guidance image of the GIFUs;
//! - `out_sof`, `out_eol` (the last pixel of each row).
//!
//! No window reaches ahead, so there is no lag and no tail: 1 output per
//! input. Latency: 3 enabled cycles (input register, CCU stage 1 with the
//! absolute differences, CCU stage 2 with the truncated sum = output
//! register).
//!
//! The shift register holds the right samples at x-1 .. x-dmax+1 of the
//! current row; a `live` bit per entry says it belongs to the current row
//! (cleared at x = 0), so a CCU never matches the previous row's pixels:
//! where the entry is not live the cost is `cost_max`.

use rust_hdl::prelude::*;

use super::dwt::MAX_DIM;
use super::grey_grad::GreyGradSample;
use super::pack::Pack;
use super::pixel::StereoPixel;
use super::reg::Reg;
use crate::model::cost::CostParams;

/// Largest supported number of disparities (the config's limit).
pub const MAX_DMAX: usize = 256;

/// Width of the CVC's output cost vector for `dmax` disparities.
pub const fn cost_vector_bits(dmax: usize) -> usize {
    8 * dmax
}

/// One view's sample as a CCU sees it: RGB and the x-gradient (two's
/// complement, 9 bits). 33 bits, `r` lowest.
#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct RgbGrad {
    pub r: Bits<8>,
    pub g: Bits<8>,
    pub b: Bits<8>,
    pub grad: Bits<9>,
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CvcParamError {
    #[error("frame width {w} outside 1..={MAX_DIM}")]
    Width { w: usize },
    #[error("dmax = {dmax} outside 2..={MAX_DMAX}")]
    Dmax { dmax: usize },
    #[error("Cvc<{v}> carries {v} bits of costs, dmax = {dmax} needs {} (use cost_vector_bits(dmax))", 8 * dmax)]
    VectorWidth { v: usize, dmax: usize },
    #[error("cost range ({ct} << {cs}) + ({gt} << {gs}) exceeds the 8-bit cost path")]
    CostRange { ct: u32, cs: u32, gt: u32, gs: u32 },
}

/// One CCU: `cost = (min(|dR|+|dG|+|dB|, Tcol) << cs) + (min(|dgx|, Tgrad) << gs)`,
/// or `cost_max` when `matched` is low. Two register stages, both held while
/// `en` is low. All CCUs are identical (the disparity is only in which right
/// sample is wired in), so the emitter prints one module for all of them.
#[derive(LogicBlock)]
pub struct Ccu {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    pub left: Signal<In, RgbGrad>,
    pub right: Signal<In, RgbGrad>,
    pub matched: Signal<In, Bit>,
    pub cost: Signal<Out, Bits<8>>,
    // stage 1: absolute differences |a - b| = (d ^ s) + s, d = a - b with
    // its sign s replicated (one subtract and one increment per channel);
    // the gradients in offset binary, where the difference of two numbers is
    // that of their two's complements
    df_r: Signal<Local, Bits<9>>,
    df_g: Signal<Local, Bits<9>>,
    df_b: Signal<Local, Bits<9>>,
    sm_r: Signal<Local, Bits<8>>,
    sm_g: Signal<Local, Bits<8>>,
    sm_b: Signal<Local, Bits<8>>,
    ob_l: Signal<Local, Bits<10>>,
    ob_r: Signal<Local, Bits<10>>,
    df_x: Signal<Local, Bits<10>>,
    sm_x: Signal<Local, Bits<9>>,
    // stage 2: truncated terms
    m: Signal<Local, Bits<10>>,
    mt: Signal<Local, Bits<10>>,
    gt: Signal<Local, Bits<9>>,
    dr: Reg<Bits<8>>,
    dg: Reg<Bits<8>>,
    db: Reg<Bits<8>>,
    dx: Reg<Bits<9>>,
    ma: Reg<Bit>,
    c: Reg<Bits<8>>,
    sign9: Constant<Bits<10>>,
    ones8: Constant<Bits<8>>,
    ones9: Constant<Bits<9>>,
    t_col: Constant<Bits<10>>,
    t_grad: Constant<Bits<9>>,
    s_col: Constant<Bits<4>>,
    s_grad: Constant<Bits<4>>,
    c_max: Constant<Bits<8>>,
}

impl Ccu {
    /// A CCU for `p`, which must pass [`check_cost_params`].
    fn new(p: &CostParams) -> Self {
        Ccu {
            clock: Default::default(),
            en: Default::default(),
            left: Default::default(),
            right: Default::default(),
            matched: Default::default(),
            cost: Default::default(),
            df_r: Default::default(),
            df_g: Default::default(),
            df_b: Default::default(),
            sm_r: Default::default(),
            sm_g: Default::default(),
            sm_b: Default::default(),
            ob_l: Default::default(),
            ob_r: Default::default(),
            df_x: Default::default(),
            sm_x: Default::default(),
            m: Default::default(),
            mt: Default::default(),
            gt: Default::default(),
            dr: Default::default(),
            dg: Default::default(),
            db: Default::default(),
            dx: Default::default(),
            ma: Default::default(),
            c: Default::default(),
            sign9: Constant::new(0x100u64.into()),
            ones8: Constant::new(0xffu64.into()),
            ones9: Constant::new(0x1ffu64.into()),
            t_col: Constant::new((p.color_trunc as u64).into()),
            t_grad: Constant::new((p.grad_trunc as u64).into()),
            s_col: Constant::new((p.color_shift.min(8) as u64).into()),
            s_grad: Constant::new((p.grad_shift.min(8) as u64).into()),
            c_max: Constant::new((p.cost_max as u64).into()),
        }
    }
}

/// The cost parameters the 8-bit CCU implements exactly: the largest cost
/// `(Tcol << cs) + (Tgrad << gs)` fits 8 bits (then so does every term).
pub fn check_cost_params(p: &CostParams) -> Result<(), CvcParamError> {
    let term = |t: u32, s: u32| {
        if t == 0 {
            Some(0u64)
        } else {
            (t as u64).checked_shl(s).filter(|v| v >> s == t as u64)
        }
    };
    let err = CvcParamError::CostRange {
        ct: p.color_trunc,
        cs: p.color_shift,
        gt: p.grad_trunc,
        gs: p.grad_shift,
    };
    match (
        term(p.color_trunc, p.color_shift),
        term(p.grad_trunc, p.grad_shift),
    ) {
        (Some(a), Some(b)) if a + b <= 255 => Ok(()),
        _ => Err(err),
    }
}

impl Logic for Ccu {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, dr, dg, db, dx, ma, c);
        self.df_r.next = bit_cast::<9, 8>(self.left.val().r) - bit_cast::<9, 8>(self.right.val().r);
        self.df_g.next = bit_cast::<9, 8>(self.left.val().g) - bit_cast::<9, 8>(self.right.val().g);
        self.df_b.next = bit_cast::<9, 8>(self.left.val().b) - bit_cast::<9, 8>(self.right.val().b);
        self.sm_r.next = 0.into();
        if self.df_r.val().get_bit(8) {
            self.sm_r.next = self.ones8.val();
        }
        self.sm_g.next = 0.into();
        if self.df_g.val().get_bit(8) {
            self.sm_g.next = self.ones8.val();
        }
        self.sm_b.next = 0.into();
        if self.df_b.val().get_bit(8) {
            self.sm_b.next = self.ones8.val();
        }
        self.ob_l.next = bit_cast::<10, 9>(self.left.val().grad) ^ self.sign9.val();
        self.ob_r.next = bit_cast::<10, 9>(self.right.val().grad) ^ self.sign9.val();
        self.df_x.next = self.ob_l.val() - self.ob_r.val();
        self.sm_x.next = 0.into();
        if self.df_x.val().get_bit(9) {
            self.sm_x.next = self.ones9.val();
        }

        self.m.next = bit_cast::<10, 8>(self.dr.q.val())
            + bit_cast::<10, 8>(self.dg.q.val())
            + bit_cast::<10, 8>(self.db.q.val());
        self.mt.next = self.m.val();
        if self.m.val() > self.t_col.val() {
            self.mt.next = self.t_col.val();
        }
        self.gt.next = self.dx.q.val();
        if self.dx.q.val() > self.t_grad.val() {
            self.gt.next = self.t_grad.val();
        }

        if self.en.val() {
            self.dr.d.next = (self.df_r.val().get_bits::<8>(0) ^ self.sm_r.val())
                + bit_cast::<8, 1>(self.df_r.val().get_bits::<1>(8));
            self.dg.d.next = (self.df_g.val().get_bits::<8>(0) ^ self.sm_g.val())
                + bit_cast::<8, 1>(self.df_g.val().get_bits::<1>(8));
            self.db.d.next = (self.df_b.val().get_bits::<8>(0) ^ self.sm_b.val())
                + bit_cast::<8, 1>(self.df_b.val().get_bits::<1>(8));
            self.dx.d.next = (self.df_x.val().get_bits::<9>(0) ^ self.sm_x.val())
                + bit_cast::<9, 1>(self.df_x.val().get_bits::<1>(9));
            self.ma.d.next = self.matched.val();
            // Both terms are at most 255 (check_cost_params), so 8 bits hold
            // them and their sum.
            self.c.d.next = (bit_cast::<8, 10>(self.mt.val()) << self.s_col.val())
                + (bit_cast::<8, 9>(self.gt.val()) << self.s_grad.val());
            if !self.ma.q.val() {
                self.c.d.next = self.c_max.val();
            }
        }
        self.cost.next = self.c.q.val();
    }
}

#[derive(LogicBlock)]
pub struct Cvc<const V: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, GreyGradSample>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, Bits<V>>,
    pub out_guide: Signal<Out, Bits<8>>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    shift: Signal<Local, Bit>,
    pix1: Signal<Local, StereoPixel>,
    lview: Signal<Local, RgbGrad>,
    rview: Signal<Local, RgbGrad>,
    x: Reg<Bits<12>>,
    // stage 1: the input sample
    v1: Reg<Bit>,
    sof1: Reg<Bit>,
    first1: Reg<Bit>,
    eol1: Reg<Bit>,
    s1: Reg<GreyGradSample>,
    // right samples at x-1-k, and whether each is from the current row
    sh: Vec<Reg<RgbGrad>>,
    live: Vec<Reg<Bit>>,
    ccu: Vec<Ccu>,
    // flags and guidance alongside the CCU stages
    va: Reg<Bit>,
    sofa: Reg<Bit>,
    eola: Reg<Bit>,
    ga: Reg<Bits<8>>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    og: Reg<Bits<8>>,
    pack: Pack<8, V>,
    last_x: Constant<Bits<12>>,
    _w: usize,
    _dmax: usize,
}

impl<const V: usize> Cvc<V> {
    /// A CVC for rows of `w` pixels and disparities `0..dmax`, with the cost
    /// constants `p` (`CostParams::from_config`). `V` must be
    /// `cost_vector_bits(dmax)`.
    pub fn new(w: usize, dmax: usize, p: &CostParams) -> Result<Self, CvcParamError> {
        if !(1..=MAX_DIM).contains(&w) {
            return Err(CvcParamError::Width { w });
        }
        if !(2..=MAX_DMAX).contains(&dmax) {
            return Err(CvcParamError::Dmax { dmax });
        }
        if V != cost_vector_bits(dmax) {
            return Err(CvcParamError::VectorWidth { v: V, dmax });
        }
        check_cost_params(p)?;
        Ok(Cvc {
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
            out_guide: Default::default(),
            en: Default::default(),
            fire: Default::default(),
            cx: Default::default(),
            shift: Default::default(),
            pix1: Default::default(),
            lview: Default::default(),
            rview: Default::default(),
            x: Default::default(),
            v1: Default::default(),
            sof1: Default::default(),
            first1: Default::default(),
            eol1: Default::default(),
            s1: Default::default(),
            sh: (1..dmax).map(|_| Default::default()).collect(),
            live: (1..dmax).map(|_| Default::default()).collect(),
            ccu: (0..dmax).map(|_| Ccu::new(p)).collect(),
            va: Default::default(),
            sofa: Default::default(),
            eola: Default::default(),
            ga: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            og: Default::default(),
            pack: Default::default(),
            last_x: Constant::new((w as u64 - 1).into()),
            _w: w,
            _dmax: dmax,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn dmax(&self) -> usize {
        self._dmax
    }
}

impl<const V: usize> Logic for Cvc<V> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x, v1, sof1, first1, eol1, s1, va, sofa, eola, ga, ov, osof, oeol, og
        );
        for k in 0..self.sh.len() {
            self.sh[k].clock.next = self.clock.val();
            self.sh[k].d.next = self.sh[k].q.val();
            self.live[k].clock.next = self.clock.val();
            self.live[k].d.next = self.live[k].q.val();
        }
        for d in 0..self.ccu.len() {
            self.ccu[d].clock.next = self.clock.val();
        }

        // The whole pipeline moves when the output register is free or read.
        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.in_ready.next = self.en.val();
        self.fire.next = self.in_valid.val() && self.en.val();

        // Position of the offered pixel; a frame start resynchronises it.
        self.cx.next = self.x.q.val();
        if self.in_sof.val() {
            self.cx.next = 0.into();
        }
        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
            } else {
                self.x.d.next = self.cx.val() + 1;
            }
        }

        // Stage 1's sample, split into the two views.
        self.pix1.next = self.s1.q.val().pix;
        self.lview.next.r = self.pix1.val().lr;
        self.lview.next.g = self.pix1.val().lg;
        self.lview.next.b = self.pix1.val().lb;
        self.lview.next.grad = self.s1.q.val().grad_l;
        self.rview.next.r = self.pix1.val().rr;
        self.rview.next.g = self.pix1.val().rg;
        self.rview.next.b = self.pix1.val().rb;
        self.rview.next.grad = self.s1.q.val().grad_r;

        // CCU d matches the left pixel at x with the right one at x - d:
        // d = 0 is stage 1's own, d >= 1 the shift register's entry d-1,
        // valid only if it is from this row (never at x = 0).
        for d in 0..self.ccu.len() {
            self.ccu[d].en.next = self.en.val();
            self.ccu[d].left.next = self.lview.val();
        }
        self.ccu[0].right.next = self.rview.val();
        self.ccu[0].matched.next = true;
        for d in 1..self.ccu.len() {
            self.ccu[d].right.next = self.sh[d - 1].q.val();
            self.ccu[d].matched.next = !self.first1.q.val() && self.live[d - 1].q.val();
        }

        // Stage 1's sample enters the shift register as it moves on; at a
        // row start the older entries (previous row) stop being live.
        self.shift.next = self.en.val() && self.v1.q.val();
        if self.shift.val() {
            self.sh[0].d.next = self.rview.val();
            self.live[0].d.next = true;
            for k in 1..self.sh.len() {
                self.sh[k].d.next = self.sh[k - 1].q.val();
                self.live[k].d.next = !self.first1.q.val() && self.live[k - 1].q.val();
            }
        }

        if self.en.val() {
            // stage 1
            self.v1.d.next = self.fire.val();
            self.sof1.d.next = self.in_sof.val();
            self.first1.d.next = self.cx.val() == 0;
            self.eol1.d.next = self.cx.val() == self.last_x.val();
            self.s1.d.next = self.in_data.val();
            // alongside CCU stage 1
            self.va.d.next = self.v1.q.val();
            self.sofa.d.next = self.sof1.q.val();
            self.eola.d.next = self.eol1.q.val();
            self.ga.d.next = self.s1.q.val().grey_l;
            // alongside CCU stage 2: the output register
            self.ov.d.next = self.va.q.val();
            self.osof.d.next = self.sofa.q.val();
            self.oeol.d.next = self.eola.q.val();
            self.og.d.next = self.ga.q.val();
        }

        // Synchronous active-low reset of the control state.
        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.v1.d.next = false;
            self.va.d.next = false;
            self.ov.d.next = false;
        }

        for d in 0..self.ccu.len() {
            self.pack.parts[d].next = self.ccu[d].cost.val();
        }
        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.pack.y.val();
        self.out_guide.next = self.og.q.val();
    }
}
