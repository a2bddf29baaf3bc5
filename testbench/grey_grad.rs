//! The grey + x-gradient block: its regressions against the golden model
//! (`dwt_stereo::regress::blocks::grey_grad`, also run by `dwt-stereo
//! regress`), emission (lint, widths), the sample layout and synthesis.
//! Also the harness's wide-field (> 64 bits) transport, which this block's
//! 82-bit output is the first user of.

mod common;

use common::*;
use dwt_stereo::hdl::emit;
use dwt_stereo::regress::blocks::grey_grad::{self, emit_gg};
use dwt_stereo::rtl::{GreyGrad, GreyGradSample, Reg};
use dwt_stereo::sim::{build, Channel, RunOptions, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

#[test]
fn grey_grad_37_wide() {
    run(grey_grad::wide_37);
}

#[test]
fn grey_grad_1_wide() {
    run(grey_grad::narrow_1);
}

#[test]
fn grey_grad_3_wide() {
    run(grey_grad::narrow_3);
}

#[test]
fn grey_grad_1280_wide() {
    run(grey_grad::wide_1280);
}

#[test]
fn grey_grad_random_initial_values_are_reset() {
    run(grey_grad::random_init);
}

#[test]
fn grey_grad_resynchronises_on_frame_start() {
    run(grey_grad::resync);
}

#[test]
fn grey_grad_emission_is_lint_clean_and_rejects_bad_widths() {
    for w in [1280, 37, 1] {
        let a = emit_gg(w).unwrap();
        assert_eq!(a, emit_gg(w).unwrap());
        assert_lint_clean(&a);
        assert_eq!(a.port("out_data").map(|p| p.width), Some(82));
    }
    assert!(GreyGrad::new(0).is_err());
    assert!(GreyGrad::new(4097).is_err());
}

#[test]
fn grey_grad_sample_layout() {
    // The packing the tests use is the LogicStruct's layout.
    let s = GreyGradSample {
        pix: 0x0a0b0c0d0e0f.into(),
        grey_l: 0x12.into(),
        grey_r: 0x34.into(),
        grad_l: 0x1ff.into(),
        grad_r: 0x0ff.into(),
    };
    assert_eq!(
        s.to_words(),
        GreyGradSample::pack(0x0a0b0c0d0e0f, [0x12, 0x34], [-1, 255])
    );
    assert_eq!(
        GreyGradSample::unpack(s.to_words()),
        (0x0a0b0c0d0e0f, [0x12, 0x34], [-1, 255])
    );
    assert_eq!(
        GreyGradSample::unpack(GreyGradSample::pack(0, [0, 0], [-255, -256])).2,
        [-255, -256]
    );
}

// --- the harness's wide fields -------------------------------------------

/// Registers a 130-bit and a 64-bit input and a 3-bit one; outputs them, the
/// wide one also inverted, and a 200-bit mix.
#[derive(LogicBlock, Default)]
struct WideProbe {
    pub clock: Signal<In, Clock>,
    pub a: Signal<In, Bits<130>>,
    pub b: Signal<In, Bits<64>>,
    pub c: Signal<In, Bits<3>>,
    pub qa: Signal<Out, Bits<130>>,
    pub qna: Signal<Out, Bits<130>>,
    pub qb: Signal<Out, Bits<64>>,
    pub qc: Signal<Out, Bits<3>>,
    pub qm: Signal<Out, Bits<200>>,
    ra: Reg<Bits<130>>,
    rb: Reg<Bits<64>>,
    rc: Reg<Bits<3>>,
}

impl Logic for WideProbe {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, ra, rb, rc);
        self.ra.d.next = self.a.val();
        self.rb.d.next = self.b.val();
        self.rc.d.next = self.c.val();
        self.qa.next = self.ra.q.val();
        self.qna.next = !self.ra.q.val();
        self.qb.next = self.rb.q.val();
        self.qc.next = self.rc.q.val();
        // bits 0..130 = a, 130..194 = b, 194..197 = c, 197..200 = 0
        self.qm.next = bit_cast::<200, 130>(self.ra.q.val())
            | (bit_cast::<200, 64>(self.rb.q.val()) << 130)
            | (bit_cast::<200, 3>(self.rc.q.val()) << 194);
    }
}

#[test]
fn harness_carries_fields_wider_than_64_bits() {
    let d = emit(&mut WideProbe::default(), "wide_probe", "harness test").unwrap();
    assert_lint_clean(&d);
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["a", "b", "c"]),
        output: Channel::cycle(&["qa", "qna", "qb", "qc", "qm"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let mut rng = StdRng::seed_from_u64(5);
    // a: 3 words (64 + 64 + 2 bits), b: 1, c: 1
    let mut samples: Vec<Vec<u64>> = vec![
        vec![!0, !0, 3, !0, 7],
        vec![0, 0, 0, 0, 0],
        vec![1, 1 << 63, 2, 1 << 63, 4],
    ];
    for _ in 0..50 {
        samples.push(vec![
            rng.gen(),
            rng.gen(),
            rng.gen_range(0..4),
            rng.gen(),
            rng.gen_range(0..8),
        ]);
    }
    let run = sim
        .run(
            &samples,
            0,
            &RunOptions {
                drain_cycles: 1,
                ..RunOptions::default()
            },
        )
        .unwrap();
    assert_eq!(run.outputs.len(), samples.len() + 1);
    for (k, s) in samples.iter().enumerate() {
        let o = &run.outputs[k + 1];
        // qa 3 words, qna 3, qb 1, qc 1, qm 4 (64 + 64 + 64 + 8 bits)
        assert_eq!(o.len(), 12, "output {k}: {o:x?}");
        assert_eq!(&o[0..3], &s[0..3], "qa of sample {k}");
        assert_eq!(&o[3..6], &[!s[0], !s[1], !s[2] & 3], "qna of sample {k}");
        assert_eq!((o[6], o[7]), (s[3], s[4]), "qb, qc of sample {k}");
        let m = [
            s[0],
            s[1],
            (s[2] & 3) | (s[3] << 2),
            (s[3] >> 62) | (s[4] << 2),
        ];
        assert_eq!(&o[8..12], &m, "qm of sample {k}");
    }
    // A value that does not fit its word is refused, not truncated.
    let bad = vec![vec![0, 0, 4, 0, 0]];
    assert!(sim.run(&bad, 0, &RunOptions::default()).is_err());
}

#[test]
fn grey_grad_1280_synthesises_without_multipliers() {
    // The grey weights are shift-adds: no DSP48E1, no latch.
    let r = dwt_stereo::sim::yosys_synth_xc7(&emit_gg(1280).unwrap()).unwrap();
    println!("grey+grad W=1280 yosys synth_xilinx cells: {:?}", r.cells);
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}
