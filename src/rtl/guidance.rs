//! The guidance statistics shared by every lane (`model::guidance`): from
//! the window sums SI and SII of the guidance grey, `den = N SII - SI^2 +
//! eps N^2` (two DSP48E1s), its normalisation shift `s` as a one-hot
//! multiplicand `2^e(s)` for the lanes' `c` (see [`super::coefficients`]),
//! whether `s <= -kc` (`big`), the mantissa `m = den * 2^s` and the
//! reciprocal `floor(2^23 / m)` from the ROM; and `-SI` for the lanes.
//!
//! Timing matches [`super::coefficients`]: window sums at stage 0, `-SI` at
//! 1 and 13, the one-hot at 5, the reciprocal at 9.

use rust_hdl::prelude::*;

use super::coefficients::{AT_NSI, AT_NSI2};
use super::column_sums::PACKED_BITS;
use super::delay::ShiftDelay;
use super::dsp::{AddMode, MulAdd, Multipliers};
use super::prefix_window::low_mask;
use super::recip_rom::RecipRom;
use super::reg::Reg;

/// Widths of `den` and the one-hot.
const DEN_BITS: usize = 34;
pub const ONEHOT_SPAN: usize = 17;

/// What the guidance unit is built for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GuidanceFormat {
    pub n: u64,
    pub eps: u64,
    /// Position and width of SI in the packed window (SII below it).
    pub kh: usize,
    pub si_bits: usize,
    /// The smallest shift, and the one-hot's exponent for each shift from it.
    pub s_min: i32,
    pub exps: Vec<usize>,
    /// `big` (s <= -kc) is den >= 2^big_at.
    pub big_at: usize,
}

#[derive(LogicBlock)]
pub struct GuidanceUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Stage 0: the guidance lane's packed window sums `SI << kh | SII`.
    pub window: Signal<In, Bits<PACKED_BITS>>,
    pub nsi: Signal<Out, Signed<16>>,
    /// Stage 4 (combinational): s <= -kc.
    pub big: Signal<Out, Bit>,
    pub onehot: Signal<Out, Signed<18>>,
    pub recip: Signal<Out, Bits<13>>,
    pub nsi2: Signal<Out, Signed<17>>,
    sii: Signal<Local, Bits<PACKED_BITS>>,
    si: Signal<Local, Bits<PACKED_BITS>>,
    den: Signal<Local, Bits<DEN_BITS>>,
    oh: Signal<Local, Bits<18>>,
    sj: Signal<Local, Bits<18>>,
    hit: Vec<Signal<Local, Bits<18>>>,
    oh_acc: Vec<Signal<Local, Bits<18>>>,
    m: Signal<Local, Bits<DEN_BITS>>,
    late: Signal<Local, Bits<17>>,
    si1: Reg<Bits<16>>,
    nsi1: Reg<Bits<16>>,
    den5: Reg<Bits<DEN_BITS>>,
    sj5: Reg<Bits<18>>,
    m6: Reg<Bits<11>>,
    recip8: Reg<Bits<13>>,
    recip9: Reg<Bits<13>>,
    nsi_late: ShiftDelay<16>,
    var_n: MulAdd<25, 9, DEN_BITS, DEN_BITS>,
    var_si: MulAdd<16, 16, DEN_BITS, DEN_BITS>,
    rom: RecipRom,
    n: Constant<Bits<9>>,
    eps_n2: Constant<Bits<DEN_BITS>>,
    kh: Constant<Bits<6>>,
    sii_mask: Constant<Bits<PACKED_BITS>>,
    si_mask: Constant<Bits<PACKED_BITS>>,
    /// For one-hot bit e: the leading one of den sits at `lead[e]`.
    lead: Vec<Constant<Bits<6>>>,
    bit: Vec<Constant<Bits<18>>>,
    /// The shift's own one-hot (bit j: s = s_min + j), for the mantissa.
    slot: Vec<Constant<Bits<18>>>,
    big_at: Constant<Bits<6>>,
    /// m = (den << e) >> right: shifts per one-hot bit.
    left: Vec<Constant<Bits<6>>>,
    right: Constant<Bits<6>>,
    sign17: Constant<Bits<17>>,
}

impl GuidanceUnit {
    /// `mul`: the family's multipliers.
    pub fn new(f: GuidanceFormat, mul: Multipliers) -> Self {
        let count = f.exps.len();
        assert!(count > 0 && f.exps.iter().all(|&e| e < ONEHOT_SPAN));
        // s = s_min + j = 12 - bitlen(den): the leading one at 11 - s.
        let lead = (0..count)
            .map(|j| Constant::new(((11 - f.s_min - j as i32) as u64).into()))
            .collect();
        GuidanceUnit {
            clock: Default::default(),
            en: Default::default(),
            window: Default::default(),
            nsi: Default::default(),
            big: Default::default(),
            onehot: Default::default(),
            recip: Default::default(),
            nsi2: Default::default(),
            sii: Default::default(),
            si: Default::default(),
            den: Default::default(),
            oh: Default::default(),
            sj: Default::default(),
            hit: (0..count).map(|_| Default::default()).collect(),
            oh_acc: (0..count).map(|_| Default::default()).collect(),
            m: Default::default(),
            late: Default::default(),
            si1: Default::default(),
            nsi1: Default::default(),
            den5: Default::default(),
            sj5: Default::default(),
            m6: Default::default(),
            recip8: Default::default(),
            recip9: Default::default(),
            nsi_late: ShiftDelay::new(AT_NSI2 - AT_NSI),
            var_n: MulAdd::new(AddMode::Registered).on(mul),
            var_si: MulAdd::new(AddMode::Cascade).on(mul),
            rom: Default::default(),
            n: Constant::new(f.n.into()),
            eps_n2: Constant::new((f.eps * f.n * f.n).into()),
            kh: Constant::new((f.kh as u64).into()),
            sii_mask: Constant::new(low_mask(f.kh).into()),
            si_mask: Constant::new(low_mask(f.si_bits).into()),
            lead,
            bit: f
                .exps
                .iter()
                .map(|&e| Constant::new((1u64 << e).into()))
                .collect(),
            slot: (0..count)
                .map(|j| Constant::new((1u64 << j).into()))
                .collect(),
            // m = (den << left) >> right = den * 2^s.
            left: (0..count)
                .map(|j| Constant::new(((j as i32 + f.s_min.max(0)) as u64).into()))
                .collect(),
            right: Constant::new(((-f.s_min).max(0) as u64).into()),
            big_at: Constant::new((f.big_at as u64).into()),
            sign17: Constant::new(0x10000u64.into()),
        }
    }
}

impl Logic for GuidanceUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, si1, nsi1, den5, sj5, m6, recip8, recip9);
        self.nsi_late.clock.next = self.clock.val();
        self.var_n.clock.next = self.clock.val();
        self.var_si.clock.next = self.clock.val();
        self.rom.clock.next = self.clock.val();
        self.var_n.enable.next = self.en.val();
        self.var_si.enable.next = self.en.val();
        self.nsi_late.shift.next = self.en.val();

        // Stage 0: N * SII (+ eps N^2 a stage later).
        self.sii.next = self.window.val() & self.sii_mask.val();
        self.si.next = (self.window.val() >> self.kh.val()) & self.si_mask.val();
        self.var_n.a.next = signed_cast(self.sii.val().get_bits::<25>(0));
        self.var_n.b.next = signed_cast(self.n.val());
        self.var_n.c.next = signed_cast(self.eps_n2.val());
        // Stage 1: + SI * (-SI) in the cascade: den at stage 4.
        self.var_si.a.next = signed_cast(self.nsi1.q.val());
        self.var_si.b.next = signed_cast(self.si1.q.val());
        self.var_si.c.next = self.var_n.p.val();

        // Stage 4: the one-hot of the shift (den >> lead is 1 exactly when
        // den's leading one is at lead).
        self.den.next = unsigned_cast(self.var_si.p.val());
        for j in 0..self.lead.len() {
            self.hit[j].next = 0.into();
            if (self.den.val() >> self.lead[j].val()) == 1 {
                self.hit[j].next = self.slot[j].val();
            }
        }
        self.oh_acc[0].next = self.hit[0].val();
        for j in 1..self.lead.len() {
            self.oh_acc[j].next = self.oh_acc[j - 1].val() | self.hit[j].val();
        }
        self.sj.next = 0.into();
        for j in (self.lead.len() - 1)..self.lead.len() {
            self.sj.next = self.oh_acc[j].val();
        }
        self.big.next = (self.den.val() >> self.big_at.val()) != 0;
        // Stage 5: the lanes' one-hot 2^e(s), and the mantissa m = den * 2^s.
        self.oh.next = 0.into();
        self.m.next = 0.into();
        for j in 0..self.left.len() {
            if (self.sj5.q.val() & self.slot[j].val()) != 0 {
                self.oh.next = self.bit[j].val();
                self.m.next = (self.den5.q.val() << self.left[j].val()) >> self.right.val();
            }
        }
        // Stage 6: the ROM (its top bit is always set); recip at 7, 8, 9.
        self.rom.enable.next = self.en.val();
        self.rom.address.next = self.m6.q.val();

        self.nsi_late.d.next = self.nsi1.q.val();
        if self.en.val() {
            self.si1.d.next = self.si.val().get_bits::<16>(0);
            self.nsi1.d.next = (!self.si.val().get_bits::<16>(0)) + 1;
            self.den5.d.next = self.den.val();
            self.sj5.d.next = self.sj.val();
            self.m6.d.next = self.m.val().get_bits::<11>(0);
            self.recip8.d.next = self.rom.data.val();
            self.recip9.d.next = self.recip8.q.val();
        }

        self.nsi.next = signed_cast(self.nsi1.q.val());
        self.onehot.next = signed_cast(self.oh.val());
        self.recip.next = self.recip9.q.val();
        self.late.next = bit_cast::<17, 16>(self.nsi_late.q.val());
        if self.nsi_late.q.val().get_bit(15) {
            self.late.next = bit_cast::<17, 16>(self.nsi_late.q.val()) | self.sign17.val();
        }
        self.nsi2.next = signed_cast(self.late.val());
    }
}
