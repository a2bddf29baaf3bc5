//! Regression of the grey + x-gradient block against the golden model
//! (`model::grey::grey`, `model::grey::gradient_x`), output by output, in
//! Verilator: several widths (1, 2, 3, 37, 1280), random, extreme and real
//! (synthetic pair) pictures, back-to-back frames, with and without random
//! input gaps and output backpressure, and with random initial values.
//! Also the harness's wide-field (> 64 bits) transport, which this block's
//! 82-bit output is the first user of.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::dwt::dwt_vertical;
use dwt_stereo::model::frame::{Frame, Rgb};
use dwt_stereo::model::grey::{gradient_x, grey_frame};
use dwt_stereo::rtl::pixel::pack;
use dwt_stereo::rtl::{GreyGrad, GreyGradSample, Reg};
use dwt_stereo::sim::{build, Channel, Reset, RunOptions, SimRun, Simulator, StreamSpec};
use dwt_stereo::synthetic;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

fn spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", &["in_data", "in_sof"]),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_sof", "out_eol"],
        ),
    }
}

fn emit_gg(w: usize) -> Design {
    let mut b = GreyGrad::new(w).unwrap();
    emit(&mut b, "grey_grad", &format!("grey + x-gradient, W={w}")).unwrap()
}

/// One build per width, with `x_unique` so that the same binary also runs
/// the random-initial-value checks (without `x_seed` registers start at
/// zero, as in a plain build).
fn simulator(w: usize) -> Simulator {
    let mut o = build_opts();
    o.x_unique = true;
    build(&emit_gg(w), &spec(), &o).unwrap()
}

#[derive(Clone)]
struct Pair {
    left: Frame<Rgb>,
    right: Frame<Rgb>,
}

fn random_pair(w: usize, h: usize, rng: &mut StdRng) -> Pair {
    let mut f = || Frame::from_fn(w, h, |_, _| [rng.gen(), rng.gen(), rng.gen()]);
    Pair {
        left: f(),
        right: f(),
    }
}

/// All-zero / all-max views, and columns alternating 0 and 255 (the largest
/// gradients of both signs, and the grey sum at its maximum).
fn extreme_pairs(w: usize, h: usize) -> Vec<Pair> {
    let flat = |v: u8| Frame::new(w, h, [v; 3]);
    let cols = Frame::from_fn(
        w,
        h,
        |x, y| if (x + y) % 2 == 0 { [255; 3] } else { [0; 3] },
    );
    let inverse = cols.map(|p| [255 - p[0], 255 - p[1], 255 - p[2]]);
    let single = Frame::from_fn(w, h, |x, _| {
        if x == 0 || x + 1 == w {
            [255; 3]
        } else {
            [0; 3]
        }
    });
    vec![
        Pair {
            left: flat(0),
            right: flat(255),
        },
        Pair {
            left: flat(255),
            right: flat(0),
        },
        Pair {
            left: cols,
            right: inverse,
        },
        Pair {
            left: single.clone(),
            right: single.map(|p| [p[0], 255 - p[1], p[2]]),
        },
    ]
}

/// Real image rows: the half-resolution (DWT) synthetic pair, cropped to
/// `w x h` (the generator needs at least 32x32).
fn real_pair(w: usize, h: usize, seed: u64) -> Pair {
    let s = synthetic::generate(w.max(32), (2 * h).max(32), seed).unwrap();
    let crop = |f: &Frame<Rgb>| {
        let d = dwt_vertical(f);
        Frame::from_fn(w, h, |x, y| d.get(x, y))
    };
    Pair {
        left: crop(&s.left),
        right: crop(&s.right),
    }
}

fn stimulus(frames: &[Pair]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for (i, (l, r)) in f.left.data.iter().zip(&f.right.data).enumerate() {
            v.push(vec![pack(*l, *r), u64::from(i == 0)]);
        }
    }
    v
}

/// Expected output beats: the golden grey and gradient of both views.
fn expected(frames: &[Pair]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let (gl, gr) = (grey_frame(&f.left), grey_frame(&f.right));
        let (dl, dr) = (gradient_x(&gl), gradient_x(&gr));
        for y in 0..gl.h {
            for x in 0..gl.w {
                let w = GreyGradSample::pack(
                    pack(f.left.get(x, y), f.right.get(x, y)),
                    [gl.get(x, y), gr.get(x, y)],
                    [dl.get(x, y), dr.get(x, y)],
                );
                v.push(vec![
                    w[0],
                    w[1],
                    u64::from(x == 0 && y == 0),
                    u64::from(x + 1 == gl.w),
                ]);
            }
        }
    }
    v
}

fn describe(w: usize, h: usize) -> impl Fn(usize, &[u64]) -> String {
    move |i, v| {
        let (fr, y, x) = (i / (w * h), (i % (w * h)) / w, i % w);
        let (p, g, d) = GreyGradSample::unpack([v[0], v[1]]);
        format!(
            "frame {fr}, row {y}, x {x}: pixel {p:012x} grey {g:?} grad {d:?} sof {} eol {}",
            v[2], v[3]
        )
    }
}

fn check(
    sim: &Simulator,
    w: usize,
    h: usize,
    frames: &[Pair],
    opts: &RunOptions,
    what: &str,
) -> SimRun {
    let want = expected(frames);
    let run = sim.run(&stimulus(frames), want.len(), opts).unwrap();
    assert_same_stream(
        &format!("grey+grad W={w} {what}"),
        &run.outputs,
        &want,
        describe(w, h),
    );
    run
}

fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}

fn full_regression(w: usize, h: usize, seed: u64) {
    let sim = simulator(w);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_pairs(w, h);
    frames.push(random_pair(w, h, &mut rng));
    frames.push(real_pair(w, h, seed));
    frames.push(random_pair(w, h, &mut rng));
    // back to back, no gaps: one pixel per clock, rows and frames never wait
    // for the row-end output (it leaves with the next row's first pixel)
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming");
    let n_in = (w * h * frames.len()) as u64;
    assert!(
        run.cycles <= n_in + 4 + RunOptions::default().drain_cycles as u64,
        "throughput: {} cycles for {n_in} input pixels",
        run.cycles
    );
    check(&sim, w, h, &frames, &stalls(seed), "with stalls");
    check(
        &sim,
        w,
        h,
        &frames,
        &RunOptions {
            seed: seed + 1,
            idle: 0.7,
            backpressure: 0.1,
            ..RunOptions::default()
        },
        "with sparse input",
    );
}

#[test]
fn grey_grad_37_wide() {
    full_regression(37, 5, 1);
}

#[test]
fn grey_grad_narrow_rows() {
    // One- and three-pixel rows: every output uses a replicated end.
    for w in [1, 3] {
        full_regression(w, 4, 20 + w as u64);
    }
}

#[test]
fn grey_grad_1280_wide() {
    let (w, h) = (1280, 2);
    let sim = simulator(w);
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![
        random_pair(w, h, &mut rng),
        real_pair(w, h, 3),
        extreme_pairs(w, h).remove(2),
    ];
    check(&sim, w, h, &frames, &RunOptions::default(), "streaming");
    check(&sim, w, h, &frames, &stalls(7), "with stalls");
}

#[test]
fn grey_grad_random_initial_values_are_reset() {
    let (w, h) = (37, 3);
    let sim = simulator(w);
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![random_pair(w, h, &mut rng), real_pair(w, h, 9)];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"));
    }
}

#[test]
fn grey_grad_resynchronises_on_frame_start() {
    // A frame cut after 1.5 rows, then a full frame: the cut frame gives
    // its outputs up to the one before the cut (the last one's x+1 never
    // came), the next frame comes out exactly.
    let (w, h) = (37, 3);
    let sim = simulator(w);
    let mut rng = StdRng::seed_from_u64(8);
    let part = random_pair(w, h, &mut rng);
    let full = random_pair(w, h, &mut rng);
    let cut = w + w / 2;
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(cut);
    let mut want = expected(&[part])[..cut - 1].to_vec();
    want.extend(expected(std::slice::from_ref(&full)));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(8)).unwrap();
    assert_same_stream("grey+grad resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    });
}

#[test]
fn grey_grad_emission_is_lint_clean_and_rejects_bad_widths() {
    for w in [1280, 37, 1] {
        let a = emit_gg(w);
        assert_eq!(a, emit_gg(w));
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
    let r = dwt_stereo::sim::yosys_synth_xc7(&emit_gg(1280)).unwrap();
    println!("grey+grad W=1280 yosys synth_xilinx cells: {:?}", r.cells);
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}
