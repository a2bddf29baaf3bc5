//! Regression of the vertical Haar DWT block against the golden model
//! (`model::dwt::dwt_vertical`), output by output, in Verilator: several frame
//! sizes (two widths, even and odd heights, 1-pixel edges), random and
//! extreme pictures, back-to-back frames, with and without random input gaps
//! and output backpressure, and with random register/memory initial values.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::dwt::dwt_vertical;
use dwt_stereo::model::frame::{Frame, Rgb};
use dwt_stereo::rtl::pixel::{pack, unpack};
use dwt_stereo::rtl::VerticalDwt;
use dwt_stereo::sim::{
    build, yosys_synth_xc7, BuildOptions, Channel, Reset, RunOptions, SimRun, Simulator, StreamSpec,
};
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

fn emit_dwt(w: usize, h: usize) -> Design {
    let mut d = VerticalDwt::new(w, h).unwrap();
    emit(&mut d, "dwt", &format!("vertical DWT, W={w} H={h}")).unwrap()
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Simulator {
    build(&emit_dwt(w, h), &spec(), opts).unwrap()
}

/// A stereo frame pair.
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

/// All-zero, all-max, and rows alternating 255/0 (sums of 510 and 255).
fn extreme_pairs(w: usize, h: usize) -> Vec<Pair> {
    let flat = |v: u8| Frame::new(w, h, [v; 3]);
    let stripes = Frame::from_fn(w, h, |x, y| {
        if y % 2 == 0 {
            [255, 0, 255]
        } else {
            [255, 255, (x % 2) as u8 * 255]
        }
    });
    let inverse = stripes.map(|p| [255 - p[0], 255 - p[1], 255 - p[2]]);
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
            left: stripes,
            right: inverse,
        },
    ]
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

/// Expected output beats: golden DWT of both views, with the flags.
fn expected(frames: &[Pair]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let (l, r) = (dwt_vertical(&f.left), dwt_vertical(&f.right));
        for k in 0..l.h {
            for x in 0..l.w {
                v.push(vec![
                    pack(l.get(x, k), r.get(x, k)),
                    u64::from(x == 0 && k == 0),
                    u64::from(x + 1 == l.w),
                ]);
            }
        }
    }
    v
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
    let per_frame = w * h.div_ceil(2);
    assert_same_stream(
        &format!("DWT {w}x{h} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, k, x) = (i / per_frame, (i % per_frame) / w, i % w);
            let (l, r) = unpack(v[0]);
            format!(
            "frame {fr}, output row {k} (input rows {}, {}), x {x}: left {l:?} right {r:?} sof {} eol {}",
            2 * k,
            (2 * k + 1).min(h - 1),
            v[1],
            v[2]
        )
        },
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
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_pairs(w, h);
    frames.push(random_pair(w, h, &mut rng));
    frames.push(random_pair(w, h, &mut rng));
    // back-to-back frames, no gaps: one pixel per clock in, one out per row pair
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming");
    let n_in = (w * h * frames.len()) as u64;
    assert!(
        run.cycles <= n_in + 2 + RunOptions::default().drain_cycles as u64,
        "throughput: {} cycles for {n_in} input pixels",
        run.cycles
    );
    // random idle input cycles and output backpressure
    check(&sim, w, h, &frames, &stalls(seed), "with stalls");
    check(
        &sim,
        w,
        h,
        &frames,
        &stalls(seed + 1),
        "with stalls (2nd pattern)",
    );
}

#[test]
fn dwt_37_wide_even_height() {
    full_regression(37, 10, 1);
}

#[test]
fn dwt_37_wide_odd_height() {
    full_regression(37, 9, 2);
}

#[test]
fn dwt_160_wide_even_and_odd_height() {
    full_regression(160, 6, 3);
    full_regression(160, 5, 4);
}

#[test]
fn dwt_single_pixel_edges() {
    // 1-pixel-wide columns and 1-row frames (the odd-height rule alone).
    for (w, h) in [(1, 1), (1, 2), (1, 5), (2, 1), (5, 1)] {
        full_regression(w, h, 10 + w as u64 * 7 + h as u64);
    }
}

#[test]
fn dwt_1280_wide() {
    let (w, h) = (1280, 3);
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![random_pair(w, h, &mut rng), extreme_pairs(w, h).remove(2)];
    check(&sim, w, h, &frames, &stalls(7), "with stalls");
}

#[test]
fn dwt_resynchronises_on_frame_start() {
    // A truncated frame (half a row pair) followed by a full one: the second
    // must come out exactly as if the first had never happened.
    let (w, h) = (37, 9);
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(8);
    let full = random_pair(w, h, &mut rng);
    let part = random_pair(w, h, &mut rng);
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(w + w / 2); // row 0 and half of row 1: w/2 outputs
    let want_part = expected(&[part]);
    let mut want = want_part[..w / 2].to_vec();
    want.extend(expected(std::slice::from_ref(&full)));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(8)).unwrap();
    assert_same_stream("DWT resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    });
}

#[test]
fn dwt_random_initial_values_are_reset() {
    // Registers and the line buffer start random (--x-initial unique); the
    // reset must bring the control state to a known value, and nothing may
    // read the line buffer before writing it.
    let (w, h) = (37, 9);
    let mut opts = build_opts();
    opts.x_unique = true;
    let sim = simulator(w, h, &opts);
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![random_pair(w, h, &mut rng), random_pair(w, h, &mut rng)];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"));
    }
}

#[test]
fn dwt_rust_hdl_model_matches_golden() {
    // rust-hdl's own simulation of the kernel (no stalls), on a small frame:
    // kernel semantics, emitted Verilog and the golden model agree.
    let (w, h) = (5, 3);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_pair(w, h, &mut rng)];
    let input = stimulus(&frames);
    let want = expected(&frames);
    let mut m = VerticalDwt::new(w, h).unwrap();
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(input.len() + 10) {
        m.clock.next = false.into();
        m.reset_n.next = cycle >= 2;
        m.out_ready.next = true;
        let offer = cycle >= 2 && k < input.len();
        m.in_valid.next = offer;
        if offer {
            m.in_data.next = input[k][0].into();
            m.in_sof.next = input[k][1] == 1;
        }
        settle(&mut m);
        if m.out_valid.val() {
            got.push(vec![
                m.out_data.val().to_u64(),
                m.out_sof.val() as u64,
                m.out_eol.val() as u64,
            ]);
        }
        if offer && m.in_ready.val() {
            k += 1;
        }
        m.clock.next = true.into();
        settle(&mut m);
    }
    assert_same_stream("rust-hdl DWT", &got, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    });
}

#[test]
fn dwt_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        let a = emit_dwt(w, h);
        assert_eq!(a, emit_dwt(w, h));
        assert_lint_clean(&a);
    }
    assert!(VerticalDwt::new(0, 4).is_err());
    assert!(VerticalDwt::new(4097, 4).is_err());
}

#[test]
fn dwt_1280_synthesises_to_block_ram() {
    let r = yosys_synth_xc7(&emit_dwt(1280, 720)).unwrap();
    println!("DWT W=1280 H=720 yosys synth_xilinx cells: {:?}", r.cells);
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    let brams = r.count("RAMB18E1") + r.count("RAMB36E1");
    assert!(brams >= 1, "line buffer not in block RAM: {:?}", r.cells);
    assert!(
        !r.cells
            .keys()
            .any(|k| k.starts_with("RAM32") || k.starts_with("RAM64") || k.starts_with("RAM128")),
        "LUTRAM used: {:?}",
        r.cells
    );
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}
