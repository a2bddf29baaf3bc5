//! The guided filter's output for one lane (`model::gifu`'s `output_row`):
//! `Q = floor(Sa * NI / 2^(FA-1+K)) + Sb`, computed in one DSP48E1 as
//! `floor((Sa * NI + Sb * 2^(FA-1+K)) / 2^(FA-1+K))` (the same integer),
//! then `qw = sat16(Q >> SQ)`. Stages: the window sums and the shared NI
//! at 0, qw at 4.

use rust_hdl::prelude::*;

use super::column_taps::SUM_BITS;
use super::dsp::{AddMode, MulAdd, Multipliers};
use super::prefix_window::low_mask;
use super::reg::Reg;

/// Stage at which qw leaves the unit.
pub const OUTPUT_LATENCY: usize = 4;

#[derive(LogicBlock)]
pub struct OutputUnit {
    pub clock: Signal<In, Clock>,
    pub en: Signal<In, Bit>,
    /// Stage 0: the window sums of a and bs (modulo 2^width), and N * I.
    pub sa: Signal<In, Bits<SUM_BITS>>,
    pub sb: Signal<In, Bits<SUM_BITS>>,
    pub ni: Signal<In, Bits<16>>,
    pub q: Signal<Out, Bits<16>>,
    sa_ext: Signal<Local, Bits<SUM_BITS>>,
    sb_ext: Signal<Local, Bits<SUM_BITS>>,
    sb48: Signal<Local, Bits<48>>,
    sa25: Signal<Local, Bits<25>>,
    sum: Signal<Local, Bits<48>>,
    hi: Signal<Local, Bits<48>>,
    qw: Signal<Local, Bits<16>>,
    sb1: Reg<Bits<SUM_BITS>>,
    out: Reg<Bits<16>>,
    mac: MulAdd<25, 16, 48, 48>,
    sa_mask: Constant<Bits<SUM_BITS>>,
    sa_sign: Constant<Bits<SUM_BITS>>,
    sb_mask: Constant<Bits<SUM_BITS>>,
    sb_sign: Constant<Bits<SUM_BITS>>,
    b_scale: Constant<Bits<6>>,
    shift: Constant<Bits<6>>,
    hi_shift: Constant<Bits<6>>,
    hi_ones: Constant<Bits<48>>,
    q_max: Constant<Bits<16>>,
    q_min: Constant<Bits<16>>,
    fill48: Constant<Bits<48>>,
    fill25: Constant<Bits<25>>,
}

impl OutputUnit {
    /// Window sums of `sa_bits` and `sb_bits`; `b_scale = FA - 1 + K`,
    /// `sq` the final shift; `mul`: the family's multipliers.
    pub fn new(
        sa_bits: usize,
        sb_bits: usize,
        b_scale: usize,
        sq: usize,
        mul: Multipliers,
    ) -> Self {
        assert!(sa_bits <= 25 && sb_bits <= SUM_BITS && sb_bits + b_scale < 48);
        let shift = b_scale + sq;
        OutputUnit {
            clock: Default::default(),
            en: Default::default(),
            sa: Default::default(),
            sb: Default::default(),
            ni: Default::default(),
            q: Default::default(),
            sa_ext: Default::default(),
            sb_ext: Default::default(),
            sb48: Default::default(),
            sa25: Default::default(),
            sum: Default::default(),
            hi: Default::default(),
            qw: Default::default(),
            sb1: Default::default(),
            out: Default::default(),
            mac: MulAdd::new(AddMode::Registered).on(mul),
            sa_mask: Constant::new(low_mask(sa_bits).into()),
            sa_sign: Constant::new((1u64 << (sa_bits - 1)).into()),
            sb_mask: Constant::new(low_mask(sb_bits).into()),
            sb_sign: Constant::new((1u64 << (sb_bits - 1)).into()),
            b_scale: Constant::new((b_scale as u64).into()),
            shift: Constant::new((shift as u64).into()),
            hi_shift: Constant::new(((shift + 15) as u64).into()),
            hi_ones: Constant::new(low_mask(48 - shift - 15).into()),
            q_max: Constant::new(0x7fffu64.into()),
            q_min: Constant::new(0x8000u64.into()),
            fill48: Constant::new((low_mask(48) & !low_mask(SUM_BITS)).into()),
            fill25: Constant::new((1u64 << 24).into()),
        }
    }
}

impl Logic for OutputUnit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, sb1, out);
        self.mac.clock.next = self.clock.val();
        self.mac.enable.next = self.en.val();

        self.sa_ext.next = self.sa.val() & self.sa_mask.val();
        if (self.sa.val() & self.sa_sign.val()) != 0 {
            self.sa_ext.next = self.sa.val() | !self.sa_mask.val();
        }
        self.sb_ext.next = self.sb1.q.val() & self.sb_mask.val();
        if (self.sb1.q.val() & self.sb_sign.val()) != 0 {
            self.sb_ext.next = self.sb1.q.val() | !self.sb_mask.val();
        }
        // Stage 0: Sa * NI; Sb << (FA-1+K) one stage later.
        self.sa25.next = bit_cast::<25, SUM_BITS>(self.sa_ext.val());
        if self.sa_ext.val().get_bit(23) {
            self.sa25.next = bit_cast::<25, SUM_BITS>(self.sa_ext.val()) | self.fill25.val();
        }
        self.mac.a.next = signed_cast(self.sa25.val());
        self.mac.b.next = signed_cast(self.ni.val());
        self.sb48.next = bit_cast::<48, SUM_BITS>(self.sb_ext.val());
        if self.sb_ext.val().get_bit(23) {
            self.sb48.next = bit_cast::<48, SUM_BITS>(self.sb_ext.val()) | self.fill48.val();
        }
        self.mac.c.next = signed_cast(self.sb48.val() << self.b_scale.val());
        // Stage 3: qw = sat16(P >> SQ'), the bits above qw's sign all equal it.
        self.sum.next = unsigned_cast(self.mac.p.val());
        self.hi.next = self.sum.val() >> self.hi_shift.val();
        self.qw.next = (self.sum.val() >> self.shift.val()).get_bits::<16>(0);
        if (self.hi.val() != 0) && (self.hi.val() != self.hi_ones.val()) {
            self.qw.next = self.q_max.val();
            if self.sum.val().get_bit(47) {
                self.qw.next = self.q_min.val();
            }
        }
        if self.en.val() {
            self.sb1.d.next = self.sb.val();
            self.out.d.next = self.qw.val();
        }
        self.q.next = self.out.q.val();
    }
}
