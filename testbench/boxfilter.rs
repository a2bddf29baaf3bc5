//! Regression of the box filter block (`rtl::BoxFilter`) against the golden
//! model's window sums (`model::boxfilter::box_sum`, edge replication), output
//! by output in Verilator: several frame sizes and radii (including frames
//! smaller than the window), random and extreme values (signed, two's
//! complement at the block's width), back-to-back frames, random input gaps
//! and output backpressure, and random register/memory initial values.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::boxfilter::box_sum;
use dwt_stereo::rtl::BoxFilter;
use dwt_stereo::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Width of the emitted sums (values are sign-extended to it).
const B: usize = 24;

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

fn emit_box(w: usize, h: usize, r: usize) -> Design {
    let mut b = BoxFilter::<B>::new(w, h, r).unwrap();
    emit(
        &mut b,
        "box_filter",
        &format!("box filter, W={w} H={h} r={r}, {B}-bit sums"),
    )
    .unwrap()
}

fn simulator(w: usize, h: usize, r: usize, opts: &BuildOptions) -> Simulator {
    build(&emit_box(w, h, r), &spec(), opts).unwrap()
}

type Frame = Vec<i64>;

fn stimulus(frames: &[Frame]) -> Vec<Vec<u64>> {
    frames
        .iter()
        .flat_map(|f| {
            f.iter()
                .enumerate()
                .map(|(i, &v)| vec![to_bits(v, B), u64::from(i == 0)])
        })
        .collect()
}

fn expected(frames: &[Frame], w: usize, h: usize, r: usize) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let mut s = Vec::new();
        box_sum(f, w, h, r, &mut s);
        for (i, &x) in s.iter().enumerate() {
            v.push(vec![
                to_bits(x, B),
                u64::from(i == 0),
                u64::from(i % w == w - 1),
            ]);
        }
    }
    v
}

fn check(
    sim: &Simulator,
    w: usize,
    h: usize,
    r: usize,
    frames: &[Frame],
    opts: &RunOptions,
    what: &str,
) {
    let want = expected(frames, w, h, r);
    let run = sim.run(&stimulus(frames), want.len(), opts).unwrap();
    assert_same_stream(
        &format!("box {w}x{h} r={r} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let k = i % (w * h);
            format!(
                "frame {}, (x {}, y {}): sum {} sof {} eol {}",
                i / (w * h),
                k % w,
                k / w,
                sign_extend(v[0], B),
                v[1],
                v[2]
            )
        },
    );
}

fn frames(w: usize, h: usize, seed: u64) -> Vec<Frame> {
    let mut rng = StdRng::seed_from_u64(seed);
    // |v| < 2^15 keeps every window sum of up to 15x15 well inside 24 bits.
    let lim = 1i64 << 15;
    vec![
        (0..w * h).map(|_| rng.gen_range(-lim..lim)).collect(),
        vec![lim - 1; w * h],
        vec![-lim; w * h],
        // a single bright pixel at each corner and the centre
        (0..w * h)
            .map(|k| {
                let (x, y) = (k % w, k / w);
                if (x == 0 || x == w - 1 || x == w / 2) && (y == 0 || y == h - 1 || y == h / 2) {
                    9999
                } else {
                    0
                }
            })
            .collect(),
        (0..w * h).map(|_| rng.gen_range(0..256)).collect(),
    ]
}

fn regression(w: usize, h: usize, r: usize, seed: u64) {
    let sim = simulator(w, h, r, &build_opts());
    let f = frames(w, h, seed);
    check(&sim, w, h, r, &f, &RunOptions::default(), "streaming");
    check(
        &sim,
        w,
        h,
        r,
        &f,
        &RunOptions {
            seed,
            idle: 0.3,
            backpressure: 0.3,
            ..RunOptions::default()
        },
        "with stalls",
    );
}

#[test]
fn box_r3_typical() {
    regression(40, 17, 3, 1);
}

#[test]
fn box_r1_and_r2() {
    regression(23, 9, 1, 2);
    regression(16, 12, 2, 3);
}

#[test]
fn box_frame_smaller_than_window() {
    // 3x2 frame with a 7x7 window: every tap is a replicated edge.
    regression(3, 2, 3, 4);
    regression(2, 1, 1, 5);
    assert!(BoxFilter::<B>::new(1, 5, 1).is_err());
}

#[test]
fn box_random_initial_state() {
    let opts = BuildOptions {
        x_unique: true,
        ..build_opts()
    };
    let (w, h, r) = (19, 11, 3);
    let sim = simulator(w, h, r, &opts);
    let f = frames(w, h, 6);
    for x_seed in [1, 2] {
        check(
            &sim,
            w,
            h,
            r,
            &f,
            &RunOptions {
                x_seed: Some(x_seed),
                seed: x_seed as u64,
                idle: 0.2,
                backpressure: 0.2,
                ..RunOptions::default()
            },
            "random init",
        );
    }
}

#[test]
fn box_is_lint_clean_and_deterministic() {
    let a = emit_box(1280, 360, 3);
    assert_lint_clean(&a);
    assert_eq!(a.concatenated(), emit_box(1280, 360, 3).concatenated());
}

#[test]
fn box_line_buffers_map_to_block_ram() {
    let d = emit_box(1280, 360, 3);
    let rep = dwt_stereo::sim::yosys_synth_xc7(&d).unwrap();
    let brams = rep.count("RAMB18E1") + 2 * rep.count("RAMB36E1");
    // 6 row buffers of 1280 x 24 bits: at least two RAMB18 each.
    assert!(
        brams >= 12,
        "only {brams} RAMB18 equivalents: {:?}",
        rep.cells
    );
    assert_eq!(rep.count("DSP48E1"), 0);
    eprintln!(
        "box filter 1280x360 r=3, 24 bits: {} LUT, {} FF, {:?}",
        rep.luts(),
        rep.ffs(),
        rep.cells
    );
}

#[test]
fn delay_mode_reproduces_its_input_with_the_box_lag() {
    let (w, h, r) = (21, 9, 3);
    let mut b = BoxFilter::<B>::delay(w, h, r).unwrap();
    let d = emit(&mut b, "box_delay", "delay line").unwrap();
    assert_lint_clean(&d);
    let sim = build(&d, &spec(), &build_opts()).unwrap();
    let f = frames(w, h, 7);
    let want: Vec<Vec<u64>> = f
        .iter()
        .flat_map(|fr| {
            fr.iter()
                .enumerate()
                .map(|(i, &v)| vec![to_bits(v, B), u64::from(i == 0), u64::from(i % w == w - 1)])
        })
        .collect();
    let opts = RunOptions {
        seed: 3,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    };
    let run = sim.run(&stimulus(&f), want.len(), &opts).unwrap();
    assert_same_stream("box delay", &run.outputs, &want, |i, v| {
        format!("#{i}: {:?}", v)
    });
}
