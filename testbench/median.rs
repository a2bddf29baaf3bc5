//! Regression of the 3x3 median block against the golden model
//! (`model::median::median(d, 3)`), output by output, in Verilator: several
//! frame sizes (two widths, even and odd heights, 1-pixel edges), random,
//! extreme and realistic maps (the model's own `filled` map of synthetic
//! pairs), back-to-back frames, with and without random input gaps and output
//! backpressure, random register/memory initial values, a frame cut short by
//! a new frame start, lint and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::frame::Frame;
use dwt_stereo::model::median::median;
use dwt_stereo::model::run_model;
use dwt_stereo::rtl::Median3;
use dwt_stereo::sim::{
    build, yosys_synth_xc7, BuildOptions, Channel, Reset, RunOptions, SimRun, Simulator, StreamSpec,
};
use dwt_stereo::synthetic;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

/// Pipeline latency after the emitting step (enabled cycles).
const LATENCY: u64 = 4;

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

fn emit_median(w: usize, h: usize) -> Design {
    let mut m = Median3::new(w, h).expect("valid size");
    emit(&mut m, "median3", &format!("3x3 median, W={w} H={h}")).expect("emits")
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Simulator {
    build(&emit_median(w, h), &spec(), opts).expect("verilator build")
}

fn random_map(w: usize, h: usize, hi: u8, rng: &mut StdRng) -> Frame<u8> {
    Frame::from_fn(w, h, |_, _| rng.gen_range(0..=hi))
}

/// All-zero, all-max, a single spike, a checkerboard of 0/255, vertical and
/// horizontal stripes (each window sees a different mix of extremes).
fn extreme_maps(w: usize, h: usize) -> Vec<Frame<u8>> {
    let mut spike = Frame::new(w, h, 3u8);
    spike.set(w / 2, h / 2, 255);
    vec![
        Frame::new(w, h, 0),
        Frame::new(w, h, 255),
        spike,
        Frame::from_fn(w, h, |x, y| if (x + y) % 2 == 0 { 255 } else { 0 }),
        Frame::from_fn(w, h, |x, _| (x % 3) as u8 * 127),
        Frame::from_fn(w, h, |_, y| if y % 2 == 0 { 255 } else { 1 }),
    ]
}

/// The LR-filled maps the model feeds its own median, on synthetic pairs.
fn realistic_maps(w: usize, h: usize) -> Vec<Frame<u8>> {
    [1u64, 2]
        .iter()
        .map(|&seed| {
            let p = synthetic::generate(w, h, seed).expect("synthetic pair");
            let mut cfg = CoreConfig::paper();
            cfg.dmax = p.dmax;
            let out = run_model(&cfg, &p.left, &p.right).expect("model runs");
            assert_eq!(out.filled.w, w);
            out.filled
        })
        .collect()
}

fn stimulus(frames: &[Frame<u8>]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for (i, d) in f.data.iter().enumerate() {
            v.push(vec![*d as u64, u64::from(i == 0)]);
        }
    }
    v
}

fn expected(frames: &[Frame<u8>]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let m = median(f, 3);
        for y in 0..m.h {
            for x in 0..m.w {
                v.push(vec![
                    m.get(x, y) as u64,
                    u64::from(x == 0 && y == 0),
                    u64::from(x + 1 == m.w),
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
    frames: &[Frame<u8>],
    opts: &RunOptions,
    what: &str,
) -> SimRun {
    let want = expected(frames);
    let run = sim
        .run(&stimulus(frames), want.len(), opts)
        .expect("simulation runs");
    let per_frame = w * h;
    assert_same_stream(
        &format!("median {w}x{h} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / per_frame, (i % per_frame) / w, i % w);
            format!(
                "frame {fr}, row {y}, x {x}: median {} sof {} eol {}",
                v[0], v[1], v[2]
            )
        },
    );
    run
}

/// Every simulator is built for random initial values: the same build runs
/// with zeroed (no `x_seed`) or random (`x_seed`) registers and memories,
/// so each parameter point needs one build.
fn sim_opts() -> BuildOptions {
    let mut o = build_opts();
    o.x_unique = true;
    o
}

fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}

fn full_regression(w: usize, h: usize, seed: u64, realistic: bool) {
    let sim = simulator(w, h, &sim_opts());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_maps(w, h);
    frames.push(random_map(w, h, 255, &mut rng));
    // few levels: many ties between the network's comparators
    frames.push(random_map(w, h, 3, &mut rng));
    if realistic {
        frames.extend(realistic_maps(w, h));
    }
    // back-to-back frames without gaps: one step per cycle, the tail of
    // W + 1 steps per frame, nothing else
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming");
    // lag: output (0, 0) leaves at step (1, 1), i.e. after W + 1 input
    // beats, plus 4 pipeline cycles
    assert_eq!(run.first_output_cycle, Some(w as u64 + 5), "latency");
    let steps = (frames.len() * (w * (h + 1) + 1)) as u64;
    let drain = RunOptions::default().drain_cycles as u64;
    assert!(
        run.cycles <= steps + LATENCY + drain,
        "throughput: {} cycles for {} steps",
        run.cycles,
        steps
    );
    let xs = RunOptions {
        x_seed: Some(seed as u32),
        ..stalls(seed)
    };
    check(
        &sim,
        w,
        h,
        &frames,
        &xs,
        "with stalls, random initial values",
    );
    check(
        &sim,
        w,
        h,
        &frames,
        &stalls(seed + 100),
        "with stalls (2nd pattern)",
    );
}

#[test]
fn median_64_wide_odd_height() {
    full_regression(64, 33, 2, true);
}

#[test]
fn median_96_wide_even_height() {
    full_regression(96, 40, 3, true);
}

#[test]
fn median_single_pixel_edges() {
    // one pixel, one column, one row, and a window larger than the frame
    for (w, h) in [(1, 1), (1, 4), (4, 1), (2, 3)] {
        full_regression(w, h, 10 + w as u64 * 7 + h as u64, false);
    }
}

#[test]
fn median_1280_wide() {
    let (w, h) = (1280, 3);
    let sim = simulator(w, h, &sim_opts());
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![
        random_map(w, h, 255, &mut rng),
        extreme_maps(w, h).remove(3),
    ];
    check(&sim, w, h, &frames, &stalls(7), "with stalls");
}

#[test]
fn median_resynchronises_on_frame_start() {
    // A frame cut after row 1 and half of row 2, then a full one: the cut
    // frame gives the outputs its steps emitted (row 0 and the first
    // W/2 - 1 pixels of row 1), and the second frame comes out exactly.
    let (w, h) = (64, 33);
    let sim = simulator(w, h, &sim_opts());
    let mut rng = StdRng::seed_from_u64(8);
    let part = random_map(w, h, 255, &mut rng);
    let full = random_map(w, h, 255, &mut rng);
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(2 * w + w / 2);
    // steps (x, 1) emit row 0, steps (x, 2) for x < W/2 emit (W-1, 0) and
    // (0..W/2-1, 1)
    let mut want = expected(std::slice::from_ref(&part))[..w + w / 2 - 1].to_vec();
    want.extend(expected(std::slice::from_ref(&full)));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(8)).expect("runs");
    assert_same_stream("median resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {v:?}")
    });
}

#[test]
fn median_random_initial_values_are_reset() {
    // Registers and line buffers start random (--x-initial unique): the reset
    // must set the control state, and no unwritten RAM word may be used.
    let (w, h) = (64, 33);
    let sim = simulator(w, h, &sim_opts());
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![
        random_map(w, h, 255, &mut rng),
        random_map(w, h, 255, &mut rng),
    ];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"));
    }
}

#[test]
fn median_rust_hdl_model_matches_golden() {
    // rust-hdl's own simulation of the kernel on a small frame (no stalls):
    // the kernel's Rust semantics agree with the emitted Verilog's.
    let (w, h) = (4, 3);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_map(w, h, 255, &mut rng)];
    let input = stimulus(&frames);
    let want = expected(&frames);
    let mut m = Median3::new(w, h).expect("valid size");
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(m.steps_per_frame() + 20) {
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
    assert_same_stream("rust-hdl median", &got, &want, |i, v| {
        format!("output #{i}: {v:?}")
    });
}

#[test]
fn median_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        let a = emit_median(w, h);
        assert_eq!(a, emit_median(w, h));
        assert_lint_clean(&a);
    }
    assert!(Median3::new(0, 4).is_err());
    assert!(Median3::new(4, 4097).is_err());
}

#[test]
fn median_1280_line_buffers_are_block_ram() {
    let r = yosys_synth_xc7(&emit_median(1280, 720)).expect("yosys runs");
    println!(
        "median W=1280 H=720 yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    // two 1280x8 line buffers: one RAMB18E1 each (or one shared RAMB36E1)
    let bram18 = r.count("RAMB18E1") + 2 * r.count("RAMB36E1");
    assert!(bram18 >= 2, "line buffers not in block RAM: {:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("RAM32")
            || k.starts_with("RAM64")
            || k.starts_with("RAM128")
            || k.starts_with("RAM256")),
        "LUTRAM used: {:?}",
        r.cells
    );
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
    // the network is 19 8-bit compare-and-select units plus counters: a few
    // hundred LUTs, far from the 20 Kbit of line buffer in LUTs
    assert!(r.luts() < 1000, "{} LUTs: {:?}", r.luts(), r.cells);
}
