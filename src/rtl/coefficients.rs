//! The guided filter's coefficients for one lane (`model::gifu`'s
//! `coefficients_row`): five DSP48E1s in a chain, saturation in between.
//!
//! - `covN = N SIp - SI Sp` (two slices: `SIp * N`, then `+ Sp * (-SI)`);
//! - `c = sat18(covN * 2^s)`: the shared shift `s` arrives as a one-hot
//!   multiplicand `2^e(s)`, so the slice shifts and the floor is a bit
//!   slice `>> E`. covN fits the slice's 25-bit port as `covN >> kc` (the
//!   floors compose) when `s <= -kc`; for larger `s` a covN outside 25 bits
//!   saturates c anyway, so it enters saturated (`dual` windows only);
//! - `a = sat_A((c * recip) >> (23 - FA))`;
//! - `bs = sat_B(((Sp << FA) + a * (-SI)) >> (FA - 1 + K))`.
//!
//! Stages (enabled cycles; the window sums at 0): shared `-SI` at 1 and
//! 13, the one-hot at 5, the reciprocal at 9 ([`super::guidance`]); a and bs
//! at 17.

use rust_hdl::prelude::*;

use super::column_sums::PACKED_BITS;
use super::delay::ShiftDelay;
use super::dsp::{AddMode, MulAdd, Multipliers};
use super::prefix_window::low_mask;
use super::reg::Reg;

/// Stage at which a and bs leave the unit.
pub const COEF_LATENCY: usize = 17;
/// Stages at which the unit takes its shared operands.
pub const AT_NSI: usize = 1;
pub const AT_ONEHOT: usize = 5;
pub const AT_RECIP: usize = 9;
pub const AT_NSI2: usize = 13;

/// Everything about the coefficients that is fixed at generation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoefFormat {
    /// Window area N.
    pub n: u64,
    /// Position and width of Sp in the packed window (SIp below it).
    pub kh: usize,
    pub sp_bits: usize,
    /// covN's pre-shift (to 25 bits) and c's final shift.
    pub kc: usize,
    /// Some shifts are above -kc (covN then enters saturated to 25 bits).
    pub dual: bool,
    pub c_shift: usize,
    pub fa: u32,
    pub a_bits: u32,
    pub b_shift: u32,
    pub b_bits: u32,
}

#[derive(LogicBlock)]
pub struct CoefUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Stage 0: this lane's packed window sums `Sp << kh | SIp`.
    pub window: Signal<In, Bits<PACKED_BITS>>,
    /// Shared: -SI at stages 1 and 13, `2^(s - s_lo)` at 5, recip at 9.
    pub nsi: Signal<In, Signed<16>>,
    /// Stage 4: the shift is at most -kc.
    pub big: Signal<In, Bit>,
    pub onehot: Signal<In, Signed<18>>,
    pub recip: Signal<In, Bits<13>>,
    pub nsi2: Signal<In, Signed<17>>,
    /// Stage 17: a (Q.FA) and bs, two's complement in their low bits.
    pub a: Signal<Out, Bits<16>>,
    pub bs: Signal<Out, Bits<16>>,
    sip: Signal<Local, Bits<PACKED_BITS>>,
    sp0: Signal<Local, Bits<PACKED_BITS>>,
    cov: Signal<Local, Bits<34>>,
    cov_sh: Signal<Local, Bits<34>>,
    cov_hi: Signal<Local, Bits<34>>,
    pc: Signal<Local, Bits<43>>,
    pc_hi: Signal<Local, Bits<43>>,
    c: Signal<Local, Bits<18>>,
    pa: Signal<Local, Bits<32>>,
    pa_hi: Signal<Local, Bits<32>>,
    a_val: Signal<Local, Bits<16>>,
    pb: Signal<Local, Bits<34>>,
    pb_hi: Signal<Local, Bits<34>>,
    b_val: Signal<Local, Bits<16>>,
    sp1: Reg<Bits<16>>,
    c_r: Reg<Bits<18>>,
    a_r: Reg<Bits<16>>,
    bs_out: Reg<Bits<16>>,
    sp_late: ShiftDelay<16>,
    a_late: ShiftDelay<16>,
    cov_a: MulAdd<25, 9, 34, 34>,
    cov_b: MulAdd<16, 16, 34, 34>,
    norm: MulAdd<25, 18, 43, 43>,
    ratio: MulAdd<18, 14, 32, 32>,
    offset: MulAdd<17, 17, 32, 34>,
    n: Constant<Bits<9>>,
    kh: Constant<Bits<6>>,
    sip_mask: Constant<Bits<PACKED_BITS>>,
    sp_mask: Constant<Bits<PACKED_BITS>>,
    kc: Constant<Bits<6>>,
    kc_fill: Constant<Bits<34>>,
    dual: Constant<Bit>,
    ones10: Constant<Bits<34>>,
    cov_max: Constant<Bits<34>>,
    cov_min: Constant<Bits<34>>,
    shift24: Constant<Bits<6>>,
    c_shift: Constant<Bits<6>>,
    c_hi_shift: Constant<Bits<6>>,
    c_hi_ones: Constant<Bits<43>>,
    c_max: Constant<Bits<18>>,
    c_min: Constant<Bits<18>>,
    a_shift: Constant<Bits<6>>,
    a_hi_shift: Constant<Bits<6>>,
    a_hi_ones: Constant<Bits<32>>,
    a_mask: Constant<Bits<16>>,
    a_sign: Constant<Bits<16>>,
    a_max: Constant<Bits<16>>,
    a_min: Constant<Bits<16>>,
    fa: Constant<Bits<6>>,
    b_shift: Constant<Bits<6>>,
    b_hi_shift: Constant<Bits<6>>,
    b_hi_ones: Constant<Bits<34>>,
    b_mask: Constant<Bits<16>>,
    b_sign: Constant<Bits<16>>,
    b_max: Constant<Bits<16>>,
    b_min: Constant<Bits<16>>,
    b17_sign: Constant<Bits<17>>,
}

/// Saturation limits of a `bits`-wide two's complement field, sign-extended
/// to 16 bits (c: 18 bits).
fn sat_limits(bits: u32) -> (u64, u64) {
    let max = (1u64 << (bits - 1)) - 1;
    let width = bits.max(16) as usize;
    (max, low_mask(width) & !max)
}

impl CoefUnit {
    /// `mul`: the family's multipliers.
    pub fn new(f: CoefFormat, mul: Multipliers) -> Self {
        assert!(f.a_bits <= 16 && f.b_bits <= 16 && f.fa <= 12);
        let a_shift = (23 - f.fa) as usize;
        let b_shift = (f.fa - 1 + f.b_shift) as usize;
        let (a_max, a_min) = sat_limits(f.a_bits);
        let (b_max, b_min) = sat_limits(f.b_bits);
        CoefUnit {
            clock: Default::default(),
            en: Default::default(),
            window: Default::default(),
            nsi: Default::default(),
            big: Default::default(),
            onehot: Default::default(),
            recip: Default::default(),
            nsi2: Default::default(),
            a: Default::default(),
            bs: Default::default(),
            sip: Default::default(),
            sp0: Default::default(),
            cov: Default::default(),
            cov_sh: Default::default(),
            cov_hi: Default::default(),
            pc: Default::default(),
            pc_hi: Default::default(),
            c: Default::default(),
            pa: Default::default(),
            pa_hi: Default::default(),
            a_val: Default::default(),
            pb: Default::default(),
            pb_hi: Default::default(),
            b_val: Default::default(),
            sp1: Default::default(),
            c_r: Default::default(),
            a_r: Default::default(),
            bs_out: Default::default(),
            // Sp from stage 1 to the C input at 14; a from 13 to 17.
            sp_late: ShiftDelay::new(AT_NSI2 + 1 - AT_NSI),
            a_late: ShiftDelay::new(COEF_LATENCY - AT_NSI2),
            cov_a: MulAdd::new(AddMode::None).on(mul),
            cov_b: MulAdd::new(AddMode::Cascade).on(mul),
            norm: MulAdd::with_a_delay(AddMode::None, 2).on(mul),
            ratio: MulAdd::new(AddMode::None).on(mul),
            offset: MulAdd::new(AddMode::Registered).on(mul),
            n: Constant::new(f.n.into()),
            kh: Constant::new((f.kh as u64).into()),
            sip_mask: Constant::new(low_mask(f.kh).into()),
            sp_mask: Constant::new(low_mask(f.sp_bits).into()),
            kc: Constant::new((f.kc as u64).into()),
            kc_fill: Constant::new((low_mask(34) & !(low_mask(34) >> f.kc)).into()),
            dual: Constant::new(f.dual),
            ones10: Constant::new(low_mask(10).into()),
            cov_max: Constant::new(low_mask(24).into()),
            cov_min: Constant::new((low_mask(34) & !low_mask(24)).into()),
            shift24: Constant::new(24u64.into()),
            c_shift: Constant::new((f.c_shift as u64).into()),
            c_hi_shift: Constant::new(((f.c_shift + 17) as u64).into()),
            c_hi_ones: Constant::new(low_mask(43 - f.c_shift - 17).into()),
            c_max: Constant::new(sat_limits(18).0.into()),
            c_min: Constant::new(sat_limits(18).1.into()),
            a_shift: Constant::new((a_shift as u64).into()),
            a_hi_shift: Constant::new(((a_shift + f.a_bits as usize - 1) as u64).into()),
            a_hi_ones: Constant::new(low_mask(32 - a_shift - f.a_bits as usize + 1).into()),
            a_mask: Constant::new(low_mask(f.a_bits as usize).into()),
            a_sign: Constant::new((1u64 << (f.a_bits - 1)).into()),
            a_max: Constant::new(a_max.into()),
            a_min: Constant::new(a_min.into()),
            fa: Constant::new((f.fa as u64).into()),
            b_shift: Constant::new((b_shift as u64).into()),
            b_hi_shift: Constant::new(((b_shift + f.b_bits as usize - 1) as u64).into()),
            b_hi_ones: Constant::new(low_mask(34 - b_shift - f.b_bits as usize + 1).into()),
            b_mask: Constant::new(low_mask(f.b_bits as usize).into()),
            b_sign: Constant::new((1u64 << (f.b_bits - 1)).into()),
            b_max: Constant::new(b_max.into()),
            b_min: Constant::new(b_min.into()),
            b17_sign: Constant::new(0x10000u64.into()),
        }
    }
}

impl Logic for CoefUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, sp1, c_r, a_r, bs_out);
        self.sp_late.clock.next = self.clock.val();
        self.a_late.clock.next = self.clock.val();
        self.cov_a.clock.next = self.clock.val();
        self.cov_b.clock.next = self.clock.val();
        self.norm.clock.next = self.clock.val();
        self.ratio.clock.next = self.clock.val();
        self.offset.clock.next = self.clock.val();
        self.cov_a.enable.next = self.en.val();
        self.cov_b.enable.next = self.en.val();
        self.norm.enable.next = self.en.val();
        self.ratio.enable.next = self.en.val();
        self.offset.enable.next = self.en.val();
        self.sp_late.shift.next = self.en.val();
        self.a_late.shift.next = self.en.val();

        // Stage 0: SIp * N.
        self.sip.next = self.window.val() & self.sip_mask.val();
        self.sp0.next = (self.window.val() >> self.kh.val()) & self.sp_mask.val();
        self.cov_a.a.next = signed_cast(self.sip.val().get_bits::<25>(0));
        self.cov_a.b.next = signed_cast(self.n.val());
        self.cov_a.c.next = 0.into();
        // Stage 1: + Sp * (-SI) in the cascade: covN at stage 4.
        self.cov_b.a.next = self.nsi.val();
        self.cov_b.b.next = signed_cast(self.sp1.q.val());
        self.cov_b.c.next = self.cov_a.p.val();
        // Stage 4: covN >> kc (floor) to the 25-bit port; the one-hot at 5.
        self.cov.next = unsigned_cast(self.cov_b.p.val());
        self.cov_sh.next = self.cov.val() >> self.kc.val();
        if self.cov.val().get_bit(33) {
            self.cov_sh.next = (self.cov.val() >> self.kc.val()) | self.kc_fill.val();
        }
        self.cov_hi.next = self.cov.val() >> self.shift24.val();
        if self.dual.val() && !self.big.val() {
            self.cov_sh.next = self.cov.val();
            if (self.cov_hi.val() != 0) && (self.cov_hi.val() != self.ones10.val()) {
                self.cov_sh.next = self.cov_max.val();
                if self.cov.val().get_bit(33) {
                    self.cov_sh.next = self.cov_min.val();
                }
            }
        }
        self.norm.a.next = signed_cast(self.cov_sh.val().get_bits::<25>(0));
        self.norm.b.next = self.onehot.val();
        self.norm.c.next = 0.into();
        // Stage 8: c = sat18(P >> c_shift); the bits above c's sign must
        // all equal it.
        self.pc.next = unsigned_cast(self.norm.p.val());
        self.pc_hi.next = self.pc.val() >> self.c_hi_shift.val();
        self.c.next = (self.pc.val() >> self.c_shift.val()).get_bits::<18>(0);
        if (self.pc_hi.val() != 0) && (self.pc_hi.val() != self.c_hi_ones.val()) {
            self.c.next = self.c_max.val();
            if self.pc.val().get_bit(42) {
                self.c.next = self.c_min.val();
            }
        }
        // Stage 9: c * recip.
        self.ratio.a.next = signed_cast(self.c_r.q.val());
        self.ratio.b.next = signed_cast(bit_cast::<14, 13>(self.recip.val()));
        self.ratio.c.next = 0.into();
        // Stage 12: a = sat_A(P >> (23 - FA)), sign-extended to 16 bits.
        self.pa.next = unsigned_cast(self.ratio.p.val());
        self.pa_hi.next = self.pa.val() >> self.a_hi_shift.val();
        self.a_val.next =
            (self.pa.val() >> self.a_shift.val()).get_bits::<16>(0) & self.a_mask.val();
        if (self.a_val.val() & self.a_sign.val()) != 0 {
            self.a_val.next = ((self.pa.val() >> self.a_shift.val()).get_bits::<16>(0)
                & self.a_mask.val())
                | !self.a_mask.val();
        }
        if (self.pa_hi.val() != 0) && (self.pa_hi.val() != self.a_hi_ones.val()) {
            self.a_val.next = self.a_max.val();
            if self.pa.val().get_bit(31) {
                self.a_val.next = self.a_min.val();
            }
        }
        // Stage 13: (Sp << FA) + a * (-SI), C a stage later.
        self.offset.a.next = self.nsi2.val();
        self.offset.b.next = signed_cast(bit_cast::<17, 16>(self.a_r.q.val()));
        if self.a_r.q.val().get_bit(15) {
            self.offset.b.next =
                signed_cast(bit_cast::<17, 16>(self.a_r.q.val()) | self.b17_sign.val());
        }
        self.offset.c.next = signed_cast(bit_cast::<32, 16>(self.sp_late.q.val()) << self.fa.val());
        // Stage 16: bs = sat_B(P >> (FA - 1 + K)).
        self.pb.next = unsigned_cast(self.offset.p.val());
        self.pb_hi.next = self.pb.val() >> self.b_hi_shift.val();
        self.b_val.next =
            (self.pb.val() >> self.b_shift.val()).get_bits::<16>(0) & self.b_mask.val();
        if (self.b_val.val() & self.b_sign.val()) != 0 {
            self.b_val.next = ((self.pb.val() >> self.b_shift.val()).get_bits::<16>(0)
                & self.b_mask.val())
                | !self.b_mask.val();
        }
        if (self.pb_hi.val() != 0) && (self.pb_hi.val() != self.b_hi_ones.val()) {
            self.b_val.next = self.b_max.val();
            if self.pb.val().get_bit(33) {
                self.b_val.next = self.b_min.val();
            }
        }

        self.sp_late.d.next = self.sp1.q.val();
        self.a_late.d.next = self.a_r.q.val();
        if self.en.val() {
            self.sp1.d.next = self.sp0.val().get_bits::<16>(0);
            self.c_r.d.next = self.c.val();
            self.a_r.d.next = self.a_val.val();
            self.bs_out.d.next = self.b_val.val();
        }
        self.a.next = self.a_late.q.val();
        self.bs.next = self.bs_out.q.val();
    }
}
