//! Regression of the 3x3 median block against the golden model
//! (`model::median::median(d, 3)`), output by output, in Verilator: several
//! frame sizes (two widths, even and odd heights, 1-pixel edges), random,
//! extreme and realistic maps (the model's own `filled` map of synthetic
//! pairs), back-to-back frames, with and without random input gaps and output
//! backpressure, random register/memory initial values, a frame cut short by
//! a new frame start, and the rust-hdl model of the kernel.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::app::synthetic;
use crate::config::CoreConfig;
use crate::hdl::{emit, Design};
use crate::model::frame::Frame;
use crate::model::median::median;
use crate::model::run_model;
use crate::regress::check::{block_spec, ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::Median3;
use crate::sim::{build, RunOptions, SimRun, Simulator};

cases! {
    odd_64x33 => "median: 64x33 (odd height), random + extreme + real, streaming and stalls",
    even_96x40 => "median: 96x40 (even height), random + extreme + real, streaming and stalls",
    single_pixel_edges => "median: 1-pixel edges (1x1 1x4 4x1 2x3)",
    one_level_64x33 => "median: one compare level a stage (ECP5), 64x33, random + extreme + real, streaming and stalls",
    one_level_edges => "median: one compare level a stage (ECP5), 1-pixel edges (1x1 1x4 4x1 2x3)",
    wide_1280 => "median: 1280x3 with stalls",
    resync => "median: resync after a cut frame",
    random_init => "median: random initial values (3 seeds)",
    rust_hdl_model => "median: rust-hdl model of the kernel, 4x3",
}

/// Pipeline latency after the emitting step (enabled cycles).
const LATENCY: u64 = Median3::LATENCY as u64;

pub fn emit_median(w: usize, h: usize) -> Result<Design> {
    emit_median_of(w, h, false)
}

/// The median as an ECP5 core builds it (`one_level`:
/// [`Median3::one_compare_level`]) or as a Xilinx one does.
pub fn emit_median_of(w: usize, h: usize, one_level: bool) -> Result<Design> {
    let m = Median3::new(w, h)?;
    let mut m = if one_level { m.one_compare_level() } else { m };
    Ok(emit(
        &mut m,
        "median3",
        &format!("3x3 median, W={w} H={h}"),
    )?)
}

/// Every simulator is built for random initial values: the same build runs
/// with zeroed (no `x_seed`) or random (`x_seed`) registers and memories,
/// so each parameter point needs one build.
fn simulator(ctx: &Ctx, w: usize, h: usize) -> Result<Simulator> {
    simulator_of(ctx, w, h, false)
}

fn simulator_of(ctx: &Ctx, w: usize, h: usize, one_level: bool) -> Result<Simulator> {
    Ok(build(
        &emit_median_of(w, h, one_level)?,
        &block_spec(),
        &ctx.build_opts_x(),
    )?)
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
fn realistic_maps(w: usize, h: usize) -> Result<Vec<Frame<u8>>> {
    let mut v = vec![];
    for seed in [1u64, 2] {
        let p = synthetic::generate(w, h, seed)?;
        let mut cfg = CoreConfig::paper();
        cfg.dmax = p.dmax;
        let out = run_model(&cfg, &p.left, &p.right)?;
        ensure(out.filled.w == w, || {
            format!("model's filled map is {} wide, not {w}", out.filled.w)
        })?;
        v.push(out.filled);
    }
    Ok(v)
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
) -> Result<SimRun> {
    let want = expected(frames);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    let per_frame = w * h;
    same_stream(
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
    )?;
    Ok(run)
}

fn full_regression(
    ctx: &Ctx,
    w: usize,
    h: usize,
    seed: u64,
    realistic: bool,
    one_level: bool,
) -> Result<()> {
    let sim = simulator_of(ctx, w, h, one_level)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_maps(w, h);
    frames.push(random_map(w, h, 255, &mut rng));
    // few levels: many ties between the network's comparators
    frames.push(random_map(w, h, 3, &mut rng));
    if realistic {
        frames.extend(realistic_maps(w, h)?);
    }
    // back-to-back frames without gaps: one step per cycle, the tail of
    // W + 1 steps per frame, nothing else
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming")?;
    // lag: output (0, 0) leaves at step (1, 1), i.e. after W + 1 input
    // beats, plus the pipeline
    ensure(
        run.first_output_cycle == Some(w as u64 + 1 + LATENCY),
        || {
            format!(
                "latency: first output in cycle {:?}, expected {}",
                run.first_output_cycle,
                w as u64 + 1 + LATENCY
            )
        },
    )?;
    let steps = (frames.len() * (w * (h + 1) + 1)) as u64;
    let drain = RunOptions::default().drain_cycles as u64;
    ensure(run.cycles <= steps + LATENCY + drain, || {
        format!("throughput: {} cycles for {} steps", run.cycles, steps)
    })?;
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
    )?;
    check(
        &sim,
        w,
        h,
        &frames,
        &stalls(seed + 100),
        "with stalls (2nd pattern)",
    )?;
    Ok(())
}

pub fn odd_64x33(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 64, 33, 2, true, false)
}

pub fn even_96x40(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 96, 40, 3, true, false)
}

fn edges(ctx: &Ctx, one_level: bool) -> Result<()> {
    // one pixel, one column, one row, and a window larger than the frame
    for (w, h) in [(1, 1), (1, 4), (4, 1), (2, 3)] {
        full_regression(ctx, w, h, 10 + w as u64 * 7 + h as u64, false, one_level)?;
    }
    Ok(())
}

pub fn single_pixel_edges(ctx: &Ctx) -> Result<()> {
    edges(ctx, false)
}

pub fn one_level_64x33(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 64, 33, 4, true, true)
}

pub fn one_level_edges(ctx: &Ctx) -> Result<()> {
    edges(ctx, true)
}

pub fn wide_1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 3);
    let sim = simulator(ctx, w, h)?;
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![
        random_map(w, h, 255, &mut rng),
        extreme_maps(w, h).remove(3),
    ];
    check(&sim, w, h, &frames, &stalls(7), "with stalls")?;
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A frame cut after row 1 and half of row 2, then a full one: the cut
    // frame gives the outputs its steps emitted (row 0 and the first
    // W/2 - 1 pixels of row 1), and the second frame comes out exactly.
    let (w, h) = (64, 33);
    let sim = simulator(ctx, w, h)?;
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
    let run = sim.run(&input, want.len(), &stalls(8))?;
    same_stream("median resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {v:?}")
    })
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    // Registers and line buffers start random (--x-initial unique): the reset
    // must set the control state, and no unwritten RAM word may be used.
    let (w, h) = (64, 33);
    let sim = simulator(ctx, w, h)?;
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
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"))?;
    }
    Ok(())
}

pub fn rust_hdl_model(_: &Ctx) -> Result<()> {
    // rust-hdl's own simulation of the kernel on a small frame (no stalls):
    // the kernel's Rust semantics agree with the emitted Verilog's, in both
    // forms. Few levels give the compares ties.
    let (w, h) = (4, 3);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![
        random_map(w, h, 255, &mut rng),
        random_map(w, h, 2, &mut rng),
    ];
    let input = stimulus(&frames);
    let want = expected(&frames);
    for one_level in [false, true] {
        let m = Median3::new(w, h)?;
        let mut m = if one_level { m.one_compare_level() } else { m };
        m.connect_all();
        let mut got = vec![];
        let mut k = 0;
        for cycle in 0..(frames.len() * m.steps_per_frame() + 20) {
            m.clock.next = false.into();
            m.reset_n.next = cycle >= 2;
            m.out_ready.next = true;
            let offer = cycle >= 2 && k < input.len();
            m.in_valid.next = offer;
            if offer {
                m.in_data.next = input[k][0].into();
                m.in_sof.next = input[k][1] == 1;
            }
            settle(&mut m)?;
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
            settle(&mut m)?;
        }
        let what = if one_level {
            "rust-hdl median, one compare level"
        } else {
            "rust-hdl median"
        };
        same_stream(what, &got, &want, |i, v| format!("output #{i}: {v:?}"))?;
    }
    Ok(())
}
