//! Cost-volume filtering: the shared guidance statistics and one guided
//! filter unit (GIFU) per disparity, bit-exact with `model::guidance` and
//! `model::gifu` (see `src/model/FIXED_POINT.md` for every format).
//!
//! [`CostVolumeFilter`] takes, per half-resolution pixel, the guidance grey I
//! and the dmax costs, and gives the dmax filtered costs qw. It has four
//! elastic segments in series. All the blocks in a segment see the same
//! handshakes, so they run in lockstep:
//! 1. input register: I*I and I*p (one multiplier per disparity);
//! 2. first box pass: window sums of I, I^2, p and I*p, plus a delay line
//!    that keeps I aligned;
//! 3. coefficients (7 stages): var, the normalisation shift, and the
//!    reciprocal ROM (shared); covariance, a and b (per disparity);
//! 4. second box pass: sums of a and b, plus a delay line that keeps N*I aligned;
//! 5. output (3 stages): q = (Sa * N I >> (FA-1)) + Sb, shifted and saturated.
//!
//! Supported: a window of area N = (2rx+1)(2ry+1) <= 81 (each radius within
//! the box filter's 1..=15), a_frac_bits <= 12, eps <= 65535 and costs of up
//! to 8 bits. Every width below depends on the window only through N, and is
//! sized so that nothing overflows inside those bounds (the derivation is
//! `GIF_MAX_WINDOW_AREA`'s). The only saturations are the model's own: c to
//! 18 bits and qw to 16.

use rust_hdl::prelude::*;

use super::boxfilter::{BoxFilter, BoxParamError, Window};
use super::mul::SignedMul;
use super::recip_rom::RecipRom;
use super::reg::Reg;
use crate::model::gifu::q_shift;

/// Largest window area N the fixed widths are built and tested for (the
/// square r = 4; also e.g. 15 x 5). Per width, with costs and I <= 255,
/// |a| <= 2^(6+FA) <= 2^18:
/// - N as the signed 8-bit operand of the three N multiplies: N <= 127;
/// - SI, Sp, N I as signed 16-bit multiply operands (<= 255 N): N <= 128;
/// - SII, SIp in the 24-bit box sums (<= 255^2 N): N <= 129;
/// - Sa in 26 bits (<= 2^18 N): N <= 128; Sb in 36 bits (<= 33150 N^2): N <= 1018;
/// - covN, N SII, den in 32 bits (<= 255^2 N^2, + eps N^2): N <= 181;
/// - Sa * N I in 42 bits (<= 2^18 255 N^2): N <= 181.
///
/// So the widths hold to N = 127; the limit stays at the tested 81.
pub const GIF_MAX_WINDOW_AREA: usize = 81;
/// Largest a_frac_bits the fixed widths support.
pub const GIF_MAX_FA: u32 = 12;
/// Largest eps the fixed widths support.
pub const GIF_MAX_EPS: u32 = 65535;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GifParamError {
    #[error(transparent)]
    Box(#[from] BoxParamError),
    #[error("the RTL guided filter supports a window area N <= {GIF_MAX_WINDOW_AREA}; the {0} window has N = {n}", n = .0.area())]
    WindowArea(Window),
    #[error("the RTL guided filter supports a_frac_bits 1..={GIF_MAX_FA}, got {0}")]
    FracBits(u32),
    #[error("the RTL guided filter supports eps 1..={GIF_MAX_EPS}, got {0}")]
    Eps(u32),
    #[error("dmax must be 1..=256, got {0}")]
    Dmax(usize),
}

/// Per-disparity input stage: registers p and I*p (zero-extended to the box width).
#[derive(LogicBlock, Default)]
pub struct ProductUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    pub i: Signal<In, Bits<8>>,
    pub p: Signal<In, Bits<8>>,
    pub p_out: Signal<Out, Bits<24>>,
    pub ip_out: Signal<Out, Bits<24>>,
    mul: SignedMul<9, 9, 18>,
    p0: Reg<Bits<8>>,
}

impl Logic for ProductUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, p0);
        self.mul.clock.next = self.clock.val();
        self.mul.enable.next = self.en.val();
        self.mul.a.next = signed_cast(bit_cast::<9, 8>(self.i.val()));
        self.mul.b.next = signed_cast(bit_cast::<9, 8>(self.p.val()));
        if self.en.val() {
            self.p0.d.next = self.p.val();
        }
        self.p_out.next = bit_cast::<24, 8>(self.p0.q.val());
        self.ip_out.next = bit_cast::<24, 18>(unsigned_cast(self.mul.p.val()));
    }
}

/// Per-disparity coefficient arithmetic: covN, c, a and bs (stages t1..t7).
#[derive(LogicBlock)]
pub struct CoefUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// First-pass sums at t1.
    pub sp: Signal<In, Bits<24>>,
    pub sip: Signal<In, Bits<24>>,
    /// Shared: SI at t1, the shift s at t4, recip at t5, SI at t6.
    pub si: Signal<In, Bits<24>>,
    pub shift: Signal<In, Bits<6>>,
    pub recip: Signal<In, Bits<13>>,
    pub si_t6: Signal<In, Bits<24>>,
    /// Outputs at t8: a (Q.FA) and bs = 2N b, two's complement.
    pub a: Signal<Out, Bits<26>>,
    pub bs: Signal<Out, Bits<36>>,
    mul_si_sp: SignedMul<16, 16, 32>,
    mul_n_sip: SignedMul<24, 8, 32>,
    mul_c_recip: SignedMul<18, 14, 32>,
    mul_a_si: SignedMul<26, 16, 42>,
    cov3: Reg<Bits<32>>,
    cov4: Reg<Bits<32>>,
    c5: Reg<Bits<18>>,
    a7: Reg<Bits<26>>,
    sp2: Reg<Bits<16>>,
    sp3: Reg<Bits<16>>,
    sp4: Reg<Bits<16>>,
    sp5: Reg<Bits<16>>,
    sp6: Reg<Bits<16>>,
    sp7: Reg<Bits<16>>,
    oa: Reg<Bits<26>>,
    obs: Reg<Bits<36>>,
    cov_ext: Signal<Local, Bits<48>>,
    shifted: Signal<Local, Bits<48>>,
    neg_shift: Signal<Local, Bits<6>>,
    high: Signal<Local, Bits<31>>,
    c: Signal<Local, Bits<18>>,
    a_full: Signal<Local, Bits<32>>,
    a_val: Signal<Local, Bits<32>>,
    sp_fa: Signal<Local, Bits<42>>,
    b_n: Signal<Local, Bits<42>>,
    b_sh: Signal<Local, Bits<42>>,
    n: Constant<Bits<8>>,
    ones48: Constant<Bits<48>>,
    ones31: Constant<Bits<31>>,
    c_max: Constant<Bits<18>>,
    c_min: Constant<Bits<18>>,
    a_shift: Constant<Bits<6>>,
    a_fill: Constant<Bits<32>>,
    fa: Constant<Bits<6>>,
    b_shift: Constant<Bits<6>>,
    b_fill: Constant<Bits<42>>,
}

/// All-ones in the top `k` of `n` bits: the sign fill of an arithmetic shift.
fn high_ones(n: usize, k: usize) -> u64 {
    if k == 0 {
        0
    } else {
        ((1u64 << k) - 1) << (n - k)
    }
}

impl CoefUnit {
    pub fn new(n: u64, fa: u32) -> Self {
        let a_shift = (23 - fa) as usize;
        let b_shift = (fa - 1) as usize;
        CoefUnit {
            clock: Default::default(),
            en: Default::default(),
            sp: Default::default(),
            sip: Default::default(),
            si: Default::default(),
            shift: Default::default(),
            recip: Default::default(),
            si_t6: Default::default(),
            a: Default::default(),
            bs: Default::default(),
            mul_si_sp: Default::default(),
            mul_n_sip: Default::default(),
            mul_c_recip: Default::default(),
            mul_a_si: Default::default(),
            cov3: Default::default(),
            cov4: Default::default(),
            c5: Default::default(),
            a7: Default::default(),
            sp2: Default::default(),
            sp3: Default::default(),
            sp4: Default::default(),
            sp5: Default::default(),
            sp6: Default::default(),
            sp7: Default::default(),
            oa: Default::default(),
            obs: Default::default(),
            cov_ext: Default::default(),
            shifted: Default::default(),
            neg_shift: Default::default(),
            high: Default::default(),
            c: Default::default(),
            a_full: Default::default(),
            a_val: Default::default(),
            sp_fa: Default::default(),
            b_n: Default::default(),
            b_sh: Default::default(),
            n: Constant::new(n.into()),
            ones48: Constant::new(((1u64 << 48) - 1).into()),
            ones31: Constant::new(((1u64 << 31) - 1).into()),
            c_max: Constant::new(((1u64 << 17) - 1).into()),
            c_min: Constant::new((1u64 << 17).into()),
            a_shift: Constant::new((a_shift as u64).into()),
            a_fill: Constant::new(high_ones(32, a_shift).into()),
            fa: Constant::new((fa as u64).into()),
            b_shift: Constant::new((b_shift as u64).into()),
            b_fill: Constant::new(high_ones(42, b_shift).into()),
        }
    }
}

impl Logic for CoefUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, cov3, cov4, c5, a7, sp2, sp3, sp4, sp5, sp6, sp7, oa, obs);
        self.mul_si_sp.clock.next = self.clock.val();
        self.mul_n_sip.clock.next = self.clock.val();
        self.mul_c_recip.clock.next = self.clock.val();
        self.mul_a_si.clock.next = self.clock.val();
        self.mul_si_sp.enable.next = self.en.val();
        self.mul_n_sip.enable.next = self.en.val();
        self.mul_c_recip.enable.next = self.en.val();
        self.mul_a_si.enable.next = self.en.val();

        // t1: SI * Sp and N * SIp (both operands non-negative).
        self.mul_si_sp.a.next = signed_cast(self.si.val().get_bits::<16>(0));
        self.mul_si_sp.b.next = signed_cast(self.sp.val().get_bits::<16>(0));
        self.mul_n_sip.a.next = signed_cast(self.sip.val());
        self.mul_n_sip.b.next = signed_cast(self.n.val());

        // t4: c = sat18(covN << s) for s >= 0, or covN >> -s (floor) for s < 0.
        self.cov_ext.next = bit_cast::<48, 32>(self.cov4.q.val());
        if self.cov4.q.val().get_bit(31) {
            self.cov_ext.next = bit_cast::<48, 32>(self.cov4.q.val()) | (self.ones48.val() << 32);
        }
        self.neg_shift.next = (!self.shift.val()) + 1;
        self.shifted.next = self.cov_ext.val() << self.shift.val().get_bits::<5>(0);
        if self.shift.val().get_bit(5) {
            self.shifted.next = self.cov_ext.val() >> self.neg_shift.val().get_bits::<5>(0);
            if self.cov4.q.val().get_bit(31) {
                self.shifted.next = (self.cov_ext.val() >> self.neg_shift.val().get_bits::<5>(0))
                    | !(self.ones48.val() >> self.neg_shift.val().get_bits::<5>(0));
            }
        }
        // It fits 18 bits iff bits 47..17 are all equal.
        self.high.next = self.shifted.val().get_bits::<31>(17);
        self.c.next = self.shifted.val().get_bits::<18>(0);
        if (self.high.val() != 0) && (self.high.val() != self.ones31.val()) {
            self.c.next = self.c_max.val();
            if self.shifted.val().get_bit(47) {
                self.c.next = self.c_min.val();
            }
        }

        // t5: c * recip.
        self.mul_c_recip.a.next = signed_cast(self.c5.q.val());
        self.mul_c_recip.b.next = signed_cast(bit_cast::<14, 13>(self.recip.val()));

        // t6: a = (c * recip) >> (23 - FA), floor; then a * SI.
        self.a_full.next = unsigned_cast(self.mul_c_recip.p.val());
        self.a_val.next = self.a_full.val() >> self.a_shift.val();
        if self.a_full.val().get_bit(31) {
            self.a_val.next = (self.a_full.val() >> self.a_shift.val()) | self.a_fill.val();
        }
        self.mul_a_si.a.next = signed_cast(self.a_val.val().get_bits::<26>(0));
        self.mul_a_si.b.next = signed_cast(self.si_t6.val().get_bits::<16>(0));

        // t7: bs = ((Sp << FA) - a * SI) >> (FA - 1), floor.
        self.sp_fa.next = bit_cast::<42, 16>(self.sp7.q.val()) << self.fa.val();
        self.b_n.next = self.sp_fa.val() - unsigned_cast(self.mul_a_si.p.val());
        self.b_sh.next = self.b_n.val() >> self.b_shift.val();
        if self.b_n.val().get_bit(41) {
            self.b_sh.next = (self.b_n.val() >> self.b_shift.val()) | self.b_fill.val();
        }

        if self.en.val() {
            // t2 -> t3: covN = N * SIp - SI * Sp.
            self.cov3.d.next =
                unsigned_cast(self.mul_n_sip.p.val()) - unsigned_cast(self.mul_si_sp.p.val());
            self.cov4.d.next = self.cov3.q.val();
            self.c5.d.next = self.c.val();
            self.a7.d.next = self.a_val.val().get_bits::<26>(0);
            self.sp2.d.next = self.sp.val().get_bits::<16>(0);
            self.sp3.d.next = self.sp2.q.val();
            self.sp4.d.next = self.sp3.q.val();
            self.sp5.d.next = self.sp4.q.val();
            self.sp6.d.next = self.sp5.q.val();
            self.sp7.d.next = self.sp6.q.val();
            self.oa.d.next = self.a7.q.val();
            self.obs.d.next = self.b_sh.val().get_bits::<36>(0);
        }
        self.a.next = self.oa.q.val();
        self.bs.next = self.obs.q.val();
    }
}

/// Shared guidance arithmetic: varN, the normalisation (s, m) and the ROM.
#[derive(LogicBlock)]
pub struct GuidanceUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// First-pass sums and the centre I at t1.
    pub si: Signal<In, Bits<24>>,
    pub sii: Signal<In, Bits<24>>,
    pub i: Signal<In, Bits<24>>,
    /// s at t4, recip at t5, SI at t6, N*I at t8.
    pub shift: Signal<Out, Bits<6>>,
    pub recip: Signal<Out, Bits<13>>,
    pub si_t6: Signal<Out, Bits<24>>,
    pub ni: Signal<Out, Bits<16>>,
    mul_si_si: SignedMul<16, 16, 32>,
    mul_n_sii: SignedMul<24, 8, 32>,
    mul_n_i: SignedMul<9, 8, 17>,
    rom: RecipRom,
    den3: Reg<Bits<32>>,
    s4: Reg<Bits<6>>,
    m4: Reg<Bits<12>>,
    si2: Reg<Bits<24>>,
    si3: Reg<Bits<24>>,
    si4: Reg<Bits<24>>,
    si5: Reg<Bits<24>>,
    si6: Reg<Bits<24>>,
    i2: Reg<Bits<8>>,
    i3: Reg<Bits<8>>,
    i4: Reg<Bits<8>>,
    i5: Reg<Bits<8>>,
    i6: Reg<Bits<8>>,
    ni8: Reg<Bits<16>>,
    den: Signal<Local, Bits<32>>,
    bitlen: Signal<Local, Bits<6>>,
    up: Signal<Local, Bits<6>>,
    down: Signal<Local, Bits<6>>,
    m: Signal<Local, Bits<32>>,
    n: Constant<Bits<8>>,
    e: Constant<Bits<32>>,
    mant: Constant<Bits<6>>,
    bit_index: Vec<Constant<Bits<6>>>,
}

impl GuidanceUnit {
    pub fn new(n: u64, eps: u32) -> Self {
        GuidanceUnit {
            clock: Default::default(),
            en: Default::default(),
            si: Default::default(),
            sii: Default::default(),
            i: Default::default(),
            shift: Default::default(),
            recip: Default::default(),
            si_t6: Default::default(),
            ni: Default::default(),
            mul_si_si: Default::default(),
            mul_n_sii: Default::default(),
            mul_n_i: Default::default(),
            rom: Default::default(),
            den3: Default::default(),
            s4: Default::default(),
            m4: Default::default(),
            si2: Default::default(),
            si3: Default::default(),
            si4: Default::default(),
            si5: Default::default(),
            si6: Default::default(),
            i2: Default::default(),
            i3: Default::default(),
            i4: Default::default(),
            i5: Default::default(),
            i6: Default::default(),
            ni8: Default::default(),
            den: Default::default(),
            bitlen: Default::default(),
            up: Default::default(),
            down: Default::default(),
            m: Default::default(),
            n: Constant::new(n.into()),
            e: Constant::new((eps as u64 * n * n).into()),
            mant: Constant::new(12u64.into()),
            bit_index: (0..32)
                .map(|k| Constant::new((k as u64 + 1).into()))
                .collect(),
        }
    }
}

impl Logic for GuidanceUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, den3, s4, m4, si2, si3, si4, si5, si6, i2, i3, i4, i5, i6, ni8);
        self.mul_si_si.clock.next = self.clock.val();
        self.mul_n_sii.clock.next = self.clock.val();
        self.mul_n_i.clock.next = self.clock.val();
        self.rom.clock.next = self.clock.val();
        self.mul_si_si.enable.next = self.en.val();
        self.mul_n_sii.enable.next = self.en.val();
        self.mul_n_i.enable.next = self.en.val();
        self.rom.enable.next = self.en.val();

        // t1: SI^2 and N * SII.
        self.mul_si_si.a.next = signed_cast(self.si.val().get_bits::<16>(0));
        self.mul_si_si.b.next = signed_cast(self.si.val().get_bits::<16>(0));
        self.mul_n_sii.a.next = signed_cast(self.sii.val());
        self.mul_n_sii.b.next = signed_cast(self.n.val());

        // t2: den = N * SII - SI^2 + eps N^2.
        self.den.next = unsigned_cast(self.mul_n_sii.p.val())
            - unsigned_cast(self.mul_si_si.p.val())
            + self.e.val();

        // t3: bit length of den (den >= 1), then m = den * 2^s in [2^11, 2^12).
        self.bitlen.next = 0.into();
        for k in 0..32 {
            if self.den3.q.val().get_bit(k) {
                self.bitlen.next = self.bit_index[k].val();
            }
        }
        self.up.next = self.mant.val() - self.bitlen.val();
        self.down.next = self.bitlen.val() - self.mant.val();
        self.m.next = self.den3.q.val() << self.up.val().get_bits::<5>(0);
        if self.bitlen.val() > self.mant.val() {
            self.m.next = self.den3.q.val() >> self.down.val().get_bits::<5>(0);
        }

        // t4: the ROM reads recip for m (ready at t5).
        self.rom.address.next = self.m4.q.val().get_bits::<11>(0);

        // t6: N * I, for the output stage (ready at t7, registered at t8).
        self.mul_n_i.a.next = signed_cast(bit_cast::<9, 8>(self.i6.q.val()));
        self.mul_n_i.b.next = signed_cast(self.n.val());

        if self.en.val() {
            self.den3.d.next = self.den.val();
            self.s4.d.next = self.up.val();
            self.m4.d.next = self.m.val().get_bits::<12>(0);
            self.si2.d.next = self.si.val();
            self.si3.d.next = self.si2.q.val();
            self.si4.d.next = self.si3.q.val();
            self.si5.d.next = self.si4.q.val();
            self.si6.d.next = self.si5.q.val();
            self.i2.d.next = self.i.val().get_bits::<8>(0);
            self.i3.d.next = self.i2.q.val();
            self.i4.d.next = self.i3.q.val();
            self.i5.d.next = self.i4.q.val();
            self.i6.d.next = self.i5.q.val();
            self.ni8.d.next = unsigned_cast(self.mul_n_i.p.val()).get_bits::<16>(0);
        }
        // SI enters the a * SI multiply at t6 with the value registered at t5->t6.
        self.si_t6.next = self.si6.q.val();
        self.shift.next = self.s4.q.val();
        self.recip.next = self.rom.data.val();
        self.ni.next = self.ni8.q.val();
    }
}

/// Per-disparity output arithmetic: q = (Sa * NI >> (FA-1)) + Sb, qw = sat16(q >> SQ).
#[derive(LogicBlock)]
pub struct OutputUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Second-pass sums and N*I at f1.
    pub sa: Signal<In, Bits<26>>,
    pub sb: Signal<In, Bits<36>>,
    pub ni: Signal<In, Bits<16>>,
    /// qw at f4.
    pub q: Signal<Out, Bits<16>>,
    mul: SignedMul<26, 16, 42>,
    sb2: Reg<Bits<36>>,
    q3: Reg<Bits<42>>,
    oq: Reg<Bits<16>>,
    prod: Signal<Local, Bits<42>>,
    prod_sh: Signal<Local, Bits<42>>,
    sb_ext: Signal<Local, Bits<42>>,
    q_sh: Signal<Local, Bits<42>>,
    high: Signal<Local, Bits<27>>,
    qw: Signal<Local, Bits<16>>,
    p_shift: Constant<Bits<6>>,
    p_fill: Constant<Bits<42>>,
    sb_fill: Constant<Bits<42>>,
    q_shift: Constant<Bits<6>>,
    q_fill: Constant<Bits<42>>,
    ones27: Constant<Bits<27>>,
    q_max: Constant<Bits<16>>,
    q_min: Constant<Bits<16>>,
}

impl OutputUnit {
    pub fn new(n: u64, fa: u32) -> Self {
        let ps = (fa - 1) as usize;
        let qs = q_shift(n as i64, 0) as usize;
        OutputUnit {
            clock: Default::default(),
            en: Default::default(),
            sa: Default::default(),
            sb: Default::default(),
            ni: Default::default(),
            q: Default::default(),
            mul: Default::default(),
            sb2: Default::default(),
            q3: Default::default(),
            oq: Default::default(),
            prod: Default::default(),
            prod_sh: Default::default(),
            sb_ext: Default::default(),
            q_sh: Default::default(),
            high: Default::default(),
            qw: Default::default(),
            p_shift: Constant::new((ps as u64).into()),
            p_fill: Constant::new(high_ones(42, ps).into()),
            sb_fill: Constant::new(high_ones(42, 6).into()),
            q_shift: Constant::new((qs as u64).into()),
            q_fill: Constant::new(high_ones(42, qs).into()),
            ones27: Constant::new(((1u64 << 27) - 1).into()),
            q_max: Constant::new(0x7fffu64.into()),
            q_min: Constant::new(0x8000u64.into()),
        }
    }
}

impl Logic for OutputUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, sb2, q3, oq);
        self.mul.clock.next = self.clock.val();
        self.mul.enable.next = self.en.val();
        // f1: Sa * N I.
        self.mul.a.next = signed_cast(self.sa.val());
        self.mul.b.next = signed_cast(self.ni.val());
        // f2: q = (Sa * NI) >> (FA - 1) (floor) + Sb.
        self.prod.next = unsigned_cast(self.mul.p.val());
        self.prod_sh.next = self.prod.val() >> self.p_shift.val();
        if self.prod.val().get_bit(41) {
            self.prod_sh.next = (self.prod.val() >> self.p_shift.val()) | self.p_fill.val();
        }
        self.sb_ext.next = bit_cast::<42, 36>(self.sb2.q.val());
        if self.sb2.q.val().get_bit(35) {
            self.sb_ext.next = bit_cast::<42, 36>(self.sb2.q.val()) | self.sb_fill.val();
        }
        // f3: qw = sat16(q >> SQ).
        self.q_sh.next = self.q3.q.val() >> self.q_shift.val();
        if self.q3.q.val().get_bit(41) {
            self.q_sh.next = (self.q3.q.val() >> self.q_shift.val()) | self.q_fill.val();
        }
        self.high.next = self.q_sh.val().get_bits::<27>(15);
        self.qw.next = self.q_sh.val().get_bits::<16>(0);
        if (self.high.val() != 0) && (self.high.val() != self.ones27.val()) {
            self.qw.next = self.q_max.val();
            if self.q_sh.val().get_bit(41) {
                self.qw.next = self.q_min.val();
            }
        }
        if self.en.val() {
            self.sb2.d.next = self.sb.val();
            self.q3.d.next = self.prod_sh.val() + self.sb_ext.val();
            self.oq.d.next = self.qw.val();
        }
        self.q.next = self.oq.q.val();
    }
}

/// The whole cost-volume filter for `dmax` disparities.
#[derive(LogicBlock)]
pub struct CostVolumeFilter {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    /// Guidance grey I.
    pub in_i: Signal<In, Bits<8>>,
    /// Cost of disparity d (d = index).
    pub in_cost: Vec<Signal<In, Bits<8>>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    /// Filtered cost qw of disparity d (two's complement).
    pub out_q: Vec<Signal<Out, Bits<16>>>,
    // segment 1: input register and products
    en0: Signal<Local, Bit>,
    v0: Reg<Bit>,
    sof0: Reg<Bit>,
    i0: Reg<Bits<8>>,
    mul_ii: SignedMul<9, 9, 18>,
    products: Vec<ProductUnit>,
    // segment 2: first box pass
    box_i: BoxFilter<24>,
    box_ii: BoxFilter<24>,
    delay_i: BoxFilter<24>,
    box_p: Vec<BoxFilter<24>>,
    box_ip: Vec<BoxFilter<24>>,
    // segment 3: coefficients, valid/flags t2..t8
    en_c: Signal<Local, Bit>,
    cv: Vec<Reg<Bit>>,
    csof: Vec<Reg<Bit>>,
    guidance: GuidanceUnit,
    coef: Vec<CoefUnit>,
    // segment 4: second box pass
    box_a: Vec<BoxFilter<26>>,
    box_b: Vec<BoxFilter<36>>,
    delay_ni: BoxFilter<16>,
    // segment 5: output, valid/flags f2..f4
    en_f: Signal<Local, Bit>,
    fv: Vec<Reg<Bit>>,
    fsof: Vec<Reg<Bit>>,
    feol: Vec<Reg<Bit>>,
    outs: Vec<OutputUnit>,
}

impl CostVolumeFilter {
    /// A filter for a `w x h2` half-resolution frame over the box window
    /// `win` (a radius for a square window, or a [`Window`]).
    pub fn new(
        w: usize,
        h2: usize,
        dmax: usize,
        win: impl Into<Window>,
        eps: u32,
        a_frac_bits: u32,
    ) -> Result<Self, GifParamError> {
        Self::interleaved(w, h2, dmax, win, eps, a_frac_bits, 1)
    }

    /// A filter time-multiplexed over `views` volumes whose rows come
    /// interleaved (`rtl::viewmux`): every box filter keeps `views * w` long
    /// row buffers; everything else is shared.
    pub fn interleaved(
        w: usize,
        h2: usize,
        dmax: usize,
        win: impl Into<Window>,
        eps: u32,
        a_frac_bits: u32,
        views: usize,
    ) -> Result<Self, GifParamError> {
        let win: Window = win.into();
        if !(1..=256).contains(&dmax) {
            return Err(GifParamError::Dmax(dmax));
        }
        if win.area() > GIF_MAX_WINDOW_AREA {
            return Err(GifParamError::WindowArea(win));
        }
        if !(1..=GIF_MAX_FA).contains(&a_frac_bits) {
            return Err(GifParamError::FracBits(a_frac_bits));
        }
        if !(1..=GIF_MAX_EPS).contains(&eps) {
            return Err(GifParamError::Eps(eps));
        }
        let n = win.area() as u64;
        let bx = || BoxFilter::<24>::interleaved(w, h2, win, false, views);
        Ok(CostVolumeFilter {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_i: Default::default(),
            in_cost: (0..dmax).map(|_| Default::default()).collect(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_eol: Default::default(),
            out_q: (0..dmax).map(|_| Default::default()).collect(),
            en0: Default::default(),
            v0: Default::default(),
            sof0: Default::default(),
            i0: Default::default(),
            mul_ii: Default::default(),
            products: (0..dmax).map(|_| Default::default()).collect(),
            box_i: bx()?,
            box_ii: bx()?,
            delay_i: BoxFilter::interleaved(w, h2, win, true, views)?,
            box_p: (0..dmax).map(|_| bx()).collect::<Result<_, _>>()?,
            box_ip: (0..dmax).map(|_| bx()).collect::<Result<_, _>>()?,
            en_c: Default::default(),
            cv: (0..7).map(|_| Default::default()).collect(),
            csof: (0..7).map(|_| Default::default()).collect(),
            guidance: GuidanceUnit::new(n, eps),
            coef: (0..dmax).map(|_| CoefUnit::new(n, a_frac_bits)).collect(),
            box_a: (0..dmax)
                .map(|_| BoxFilter::interleaved(w, h2, win, false, views))
                .collect::<Result<_, _>>()?,
            box_b: (0..dmax)
                .map(|_| BoxFilter::interleaved(w, h2, win, false, views))
                .collect::<Result<_, _>>()?,
            delay_ni: BoxFilter::interleaved(w, h2, win, true, views)?,
            en_f: Default::default(),
            fv: (0..3).map(|_| Default::default()).collect(),
            fsof: (0..3).map(|_| Default::default()).collect(),
            feol: (0..3).map(|_| Default::default()).collect(),
            outs: (0..dmax).map(|_| OutputUnit::new(n, a_frac_bits)).collect(),
        })
    }
}

impl Logic for CostVolumeFilter {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, v0, sof0, i0);
        self.mul_ii.clock.next = self.clock.val();
        for k in 0..self.cv.len() {
            self.cv[k].clock.next = self.clock.val();
            self.cv[k].d.next = self.cv[k].q.val();
            self.csof[k].clock.next = self.clock.val();
            self.csof[k].d.next = self.csof[k].q.val();
        }
        for k in 0..self.fv.len() {
            self.fv[k].clock.next = self.clock.val();
            self.fv[k].d.next = self.fv[k].q.val();
            self.fsof[k].clock.next = self.clock.val();
            self.fsof[k].d.next = self.fsof[k].q.val();
            self.feol[k].clock.next = self.clock.val();
            self.feol[k].d.next = self.feol[k].q.val();
        }

        // The enables, from the output back (each is read after it is written):
        // every segment moves when its last register is free or taken.
        self.en_f.next = !self.fv[2].q.val() || self.out_ready.val();
        self.en_c.next = !self.cv[6].q.val() || self.box_a[0].in_ready.val();
        self.en0.next = !self.v0.q.val() || self.box_i.in_ready.val();

        // Segment 1: input register; I*I and I*p are registered with it.
        self.in_ready.next = self.en0.val();
        for d in 0..self.products.len() {
            self.products[d].clock.next = self.clock.val();
            self.products[d].en.next = self.en0.val();
            self.products[d].i.next = self.in_i.val();
            self.products[d].p.next = self.in_cost[d].val();
        }
        self.mul_ii.enable.next = self.en0.val();
        self.mul_ii.a.next = signed_cast(bit_cast::<9, 8>(self.in_i.val()));
        self.mul_ii.b.next = signed_cast(bit_cast::<9, 8>(self.in_i.val()));
        if self.en0.val() {
            self.v0.d.next = self.in_valid.val();
            self.sof0.d.next = self.in_sof.val();
            self.i0.d.next = self.in_i.val();
        }

        // Segment 2: the first box pass, all filters in lockstep.
        self.box_i.clock.next = self.clock.val();
        self.box_ii.clock.next = self.clock.val();
        self.delay_i.clock.next = self.clock.val();
        self.box_i.reset_n.next = self.reset_n.val();
        self.box_ii.reset_n.next = self.reset_n.val();
        self.delay_i.reset_n.next = self.reset_n.val();
        self.box_i.in_valid.next = self.v0.q.val();
        self.box_ii.in_valid.next = self.v0.q.val();
        self.delay_i.in_valid.next = self.v0.q.val();
        self.box_i.in_sof.next = self.sof0.q.val();
        self.box_ii.in_sof.next = self.sof0.q.val();
        self.delay_i.in_sof.next = self.sof0.q.val();
        self.box_i.in_data.next = bit_cast::<24, 8>(self.i0.q.val());
        self.box_ii.in_data.next = bit_cast::<24, 18>(unsigned_cast(self.mul_ii.p.val()));
        self.delay_i.in_data.next = bit_cast::<24, 8>(self.i0.q.val());
        self.box_i.out_ready.next = self.en_c.val();
        self.box_ii.out_ready.next = self.en_c.val();
        self.delay_i.out_ready.next = self.en_c.val();
        for d in 0..self.box_p.len() {
            self.box_p[d].clock.next = self.clock.val();
            self.box_ip[d].clock.next = self.clock.val();
            self.box_p[d].reset_n.next = self.reset_n.val();
            self.box_ip[d].reset_n.next = self.reset_n.val();
            self.box_p[d].in_valid.next = self.v0.q.val();
            self.box_ip[d].in_valid.next = self.v0.q.val();
            self.box_p[d].in_sof.next = self.sof0.q.val();
            self.box_ip[d].in_sof.next = self.sof0.q.val();
            self.box_p[d].in_data.next = self.products[d].p_out.val();
            self.box_ip[d].in_data.next = self.products[d].ip_out.val();
            self.box_p[d].out_ready.next = self.en_c.val();
            self.box_ip[d].out_ready.next = self.en_c.val();
        }

        // Segment 3: coefficients, 7 stages (t2..t8) behind the box outputs.
        self.guidance.clock.next = self.clock.val();
        self.guidance.en.next = self.en_c.val();
        self.guidance.si.next = self.box_i.out_data.val();
        self.guidance.sii.next = self.box_ii.out_data.val();
        self.guidance.i.next = self.delay_i.out_data.val();
        for d in 0..self.coef.len() {
            self.coef[d].clock.next = self.clock.val();
            self.coef[d].en.next = self.en_c.val();
            self.coef[d].sp.next = self.box_p[d].out_data.val();
            self.coef[d].sip.next = self.box_ip[d].out_data.val();
            self.coef[d].si.next = self.box_i.out_data.val();
            self.coef[d].shift.next = self.guidance.shift.val();
            self.coef[d].recip.next = self.guidance.recip.val();
            self.coef[d].si_t6.next = self.guidance.si_t6.val();
        }
        if self.en_c.val() {
            self.cv[0].d.next = self.box_i.out_valid.val();
            self.csof[0].d.next = self.box_i.out_sof.val();
            for k in 1..7 {
                self.cv[k].d.next = self.cv[k - 1].q.val();
                self.csof[k].d.next = self.csof[k - 1].q.val();
            }
        }

        // Segment 4: the second box pass.
        self.delay_ni.clock.next = self.clock.val();
        self.delay_ni.reset_n.next = self.reset_n.val();
        self.delay_ni.in_valid.next = self.cv[6].q.val();
        self.delay_ni.in_sof.next = self.csof[6].q.val();
        self.delay_ni.in_data.next = self.guidance.ni.val();
        self.delay_ni.out_ready.next = self.en_f.val();
        for d in 0..self.box_a.len() {
            self.box_a[d].clock.next = self.clock.val();
            self.box_b[d].clock.next = self.clock.val();
            self.box_a[d].reset_n.next = self.reset_n.val();
            self.box_b[d].reset_n.next = self.reset_n.val();
            self.box_a[d].in_valid.next = self.cv[6].q.val();
            self.box_b[d].in_valid.next = self.cv[6].q.val();
            self.box_a[d].in_sof.next = self.csof[6].q.val();
            self.box_b[d].in_sof.next = self.csof[6].q.val();
            self.box_a[d].in_data.next = self.coef[d].a.val();
            self.box_b[d].in_data.next = self.coef[d].bs.val();
            self.box_a[d].out_ready.next = self.en_f.val();
            self.box_b[d].out_ready.next = self.en_f.val();
        }

        // Segment 5: output arithmetic, 3 stages (f2..f4).
        for d in 0..self.outs.len() {
            self.outs[d].clock.next = self.clock.val();
            self.outs[d].en.next = self.en_f.val();
            self.outs[d].sa.next = self.box_a[d].out_data.val();
            self.outs[d].sb.next = self.box_b[d].out_data.val();
            self.outs[d].ni.next = self.delay_ni.out_data.val();
            self.out_q[d].next = self.outs[d].q.val();
        }
        if self.en_f.val() {
            self.fv[0].d.next = self.delay_ni.out_valid.val();
            self.fsof[0].d.next = self.delay_ni.out_sof.val();
            self.feol[0].d.next = self.delay_ni.out_eol.val();
            for k in 1..3 {
                self.fv[k].d.next = self.fv[k - 1].q.val();
                self.fsof[k].d.next = self.fsof[k - 1].q.val();
                self.feol[k].d.next = self.feol[k - 1].q.val();
            }
        }

        if !self.reset_n.val() {
            self.v0.d.next = false;
            for k in 0..self.cv.len() {
                self.cv[k].d.next = false;
            }
            for k in 0..self.fv.len() {
                self.fv[k].d.next = false;
            }
        }

        self.out_valid.next = self.fv[2].q.val();
        self.out_sof.next = self.fsof[2].q.val();
        self.out_eol.next = self.feol[2].q.val();
    }
}
