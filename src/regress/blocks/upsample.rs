//! Regression of the IDWT up-sampler blocks against the golden model
//! (`model::upsample::upsample_rows`, both maps at once), in average and
//! edge-aware mode, output by output, in Verilator: several frame sizes (two
//! or three widths, even and odd full heights, 1-pixel edges), random,
//! extreme and realistic maps (the model's own half-resolution WTA maps and
//! greys of synthetic pairs), back-to-back frames, with and without random
//! input gaps and output backpressure, random register/memory initial
//! values, a frame cut short by a new frame start, and the rust-hdl model.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::app::synthetic;
use crate::config::{CoreConfig, UpsampleMode};
use crate::hdl::{emit, Design};
use crate::model::dwt::dwt_vertical;
use crate::model::frame::Frame;
use crate::model::grey::grey_frame;
use crate::model::run_model;
use crate::model::upsample::upsample_rows;
use crate::regress::check::{block_spec, ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::disparity::{pack_pair, unpack_pair};
use crate::rtl::upsample::pack_edge_aware;
use crate::rtl::{UpsampleAverage, UpsampleEdgeAware};
use crate::sim::{build, RunOptions, SimRun, Simulator};

use UpsampleMode::{Average, EdgeAware};

cases! {
    odd_64x33 => "up-sampler: average 64x33 (odd height), random + extreme + real, 5 stall patterns",
    even_96x40 => "up-sampler: average 96x40 (even height), 5 stall patterns",
    single_pixel_edges => "up-sampler: average 1-pixel edges (1x1 1x2 2x5 5x2)",
    edge_aware_96x40 => "up-sampler: edge-aware 96x40, 5 stall patterns",
    edge_aware_2x5 => "up-sampler: edge-aware 2x5",
    wide_1280 => "up-sampler: both modes at 1280x5 with stalls",
    resync => "up-sampler: resync after a cut frame",
    random_init => "up-sampler: random initial values (3 seeds)",
    rust_hdl_model => "up-sampler: rust-hdl model of the kernel, 4x5",
}

pub fn emit_up(mode: UpsampleMode, w: usize, h: usize) -> Result<Design> {
    Ok(match mode {
        Average => {
            let mut u = UpsampleAverage::new(w, h)?;
            emit(
                &mut u,
                "upsample",
                &format!("IDWT up-sampler (average), W={w} H={h}"),
            )
        }
        EdgeAware => {
            let mut u = UpsampleEdgeAware::new(w, h)?;
            emit(
                &mut u,
                "upsample_ea",
                &format!("IDWT up-sampler (edge-aware), W={w} H={h}"),
            )
        }
    }?)
}

/// Every simulator is built for random initial values: the same build runs
/// with zeroed (no `x_seed`) or random (`x_seed`) registers and memories,
/// so each parameter point needs one build.
fn simulator(ctx: &Ctx, mode: UpsampleMode, w: usize, h: usize) -> Result<Simulator> {
    Ok(build(
        &emit_up(mode, w, h)?,
        &block_spec(),
        &ctx.build_opts_x(),
    )?)
}

/// One frame: half-resolution left and right maps with their greys (`W x
/// H2`), and the full-resolution greys (`W x H`; edge-aware mode only).
#[derive(Clone)]
struct Half {
    l: Frame<u8>,
    r: Frame<u8>,
    hgl: Frame<u8>,
    hgr: Frame<u8>,
    fgl: Frame<u8>,
    fgr: Frame<u8>,
}

/// Random maps; greys in `0..=g` (a small `g` gives many ties).
fn random_half(w: usize, h: usize, g: u8, rng: &mut StdRng) -> Half {
    let h2 = h.div_ceil(2);
    let mut f = |hh: usize, hi: u8| Frame::from_fn(w, hh, |_, _| rng.gen_range(0..=hi));
    Half {
        l: f(h2, 255),
        r: f(h2, 255),
        hgl: f(h2, g),
        hgr: f(h2, g),
        fgl: f(h, g),
        fgr: f(h, g),
    }
}

/// All-zero against all-max (sum 510), rows alternating 255/254 and 0/1 (odd
/// sums, floor), a single non-zero pixel on the last row; greys at 0 and 255
/// (largest differences) and equal (ties).
fn extreme_halves(w: usize, h: usize) -> Vec<Half> {
    let h2 = h.div_ceil(2);
    let flat = |hh: usize, v: u8| Frame::new(w, hh, v);
    let rows = |a: u8, b: u8| Frame::from_fn(w, h2, |_, k| if k % 2 == 0 { a } else { b });
    let mut last = Frame::new(w, h2, 0u8);
    last.set(w - 1, h2 - 1, 255);
    vec![
        Half {
            l: flat(h2, 0),
            r: flat(h2, 255),
            hgl: flat(h2, 0),
            hgr: flat(h2, 255),
            fgl: flat(h, 255),
            fgr: flat(h, 0),
        },
        Half {
            l: flat(h2, 255),
            r: flat(h2, 0),
            hgl: flat(h2, 7),
            hgr: flat(h2, 7),
            fgl: flat(h, 7),
            fgr: flat(h, 9),
        },
        Half {
            l: rows(255, 254),
            r: rows(0, 1),
            hgl: rows(0, 255),
            hgr: rows(255, 0),
            fgl: Frame::from_fn(w, h, |x, _| if x % 2 == 0 { 0 } else { 255 }),
            fgr: Frame::from_fn(w, h, |x, _| if x % 3 == 0 { 128 } else { 127 }),
        },
        Half {
            l: last.clone(),
            r: Frame::from_fn(w, h2, |x, k| ((x + 3 * k) % 7) as u8 * 40),
            hgl: last,
            hgr: Frame::from_fn(w, h2, |x, k| ((x * 5 + k) % 256) as u8),
            fgl: Frame::from_fn(w, h, |x, y| ((x + y) % 2) as u8 * 255),
            fgr: Frame::from_fn(w, h, |x, y| ((x * 3 + y * 11) % 256) as u8),
        },
    ]
}

/// The model's own WTA maps and greys of synthetic pairs (full size `w x
/// h`), with the model's up-sampled maps in `mode` as a cross-check.
fn realistic_halves(mode: UpsampleMode, w: usize, h: usize) -> Result<Vec<Half>> {
    let mut v = vec![];
    for seed in [1u64, 2] {
        let p = synthetic::generate(w, h, seed)?;
        let mut cfg = CoreConfig::paper();
        cfg.dmax = p.dmax;
        cfg.upsample = mode;
        let out = run_model(&cfg, &p.left, &p.right)?;
        let half = Half {
            l: out.half_left,
            r: out.half_right,
            hgl: grey_frame(&dwt_vertical(&p.left)),
            hgr: grey_frame(&dwt_vertical(&p.right)),
            fgl: grey_frame(&p.left),
            fgr: grey_frame(&p.right),
        };
        let (l, r) = up(mode, &half);
        ensure(out.full_left == l && out.full_right == r, || {
            format!("{mode:?}: the model's full-resolution maps differ from upsample_rows of its half maps (seed {seed})")
        })?;
        v.push(half);
    }
    Ok(v)
}

/// The golden model: both maps up-sampled.
fn up(mode: UpsampleMode, f: &Half) -> (Frame<u8>, Frame<u8>) {
    let h = f.fgl.h;
    (
        upsample_rows(&f.l, h, mode, &f.hgl, &f.fgl),
        upsample_rows(&f.r, h, mode, &f.hgr, &f.fgr),
    )
}

fn stimulus(mode: UpsampleMode, frames: &[Half]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let h = f.fgl.h;
        for k in 0..f.l.h {
            for x in 0..f.l.w {
                let word = match mode {
                    Average => pack_pair(f.l.get(x, k), f.r.get(x, k)),
                    EdgeAware => {
                        // full row 2k+1 does not exist for the last half row of
                        // an odd H: any grey will do there
                        let y = (2 * k + 1).min(h - 1);
                        pack_edge_aware(
                            f.l.get(x, k),
                            f.r.get(x, k),
                            f.hgl.get(x, k),
                            f.hgr.get(x, k),
                            f.fgl.get(x, y),
                            f.fgr.get(x, y),
                        )
                    }
                };
                v.push(vec![word, u64::from(x == 0 && k == 0)]);
            }
        }
    }
    v
}

fn expected(mode: UpsampleMode, frames: &[Half]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let (l, r) = up(mode, f);
        for y in 0..l.h {
            for x in 0..l.w {
                v.push(vec![
                    pack_pair(l.get(x, y), r.get(x, y)),
                    u64::from(x == 0 && y == 0),
                    u64::from(x + 1 == l.w),
                ]);
            }
        }
    }
    v
}

fn check(
    sim: &Simulator,
    mode: UpsampleMode,
    frames: &[Half],
    opts: &RunOptions,
    what: &str,
) -> Result<SimRun> {
    let (w, h) = (frames[0].fgl.w, frames[0].fgl.h);
    let want = expected(mode, frames);
    let run = sim.run(&stimulus(mode, frames), want.len(), opts)?;
    let per_frame = w * h;
    same_stream(
        &format!("up-sampler ({mode:?}) {w}x{h} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / per_frame, (i % per_frame) / w, i % w);
            let (l, r) = unpack_pair(v[0]);
            format!(
                "frame {fr}, full row {y} (half rows {}, {}), x {x}: left {l} right {r} sof {} eol {}",
                y / 2,
                if y % 2 == 1 { (y / 2 + 1).min(h.div_ceil(2) - 1) } else { y / 2 },
                v[1],
                v[2]
            )
        },
    )?;
    Ok(run)
}

fn full_regression(
    ctx: &Ctx,
    mode: UpsampleMode,
    w: usize,
    h: usize,
    seed: u64,
    realistic: bool,
) -> Result<()> {
    let sim = simulator(ctx, mode, w, h)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_halves(w, h);
    frames.push(random_half(w, h, 255, &mut rng));
    frames.push(random_half(w, h, 3, &mut rng));
    if realistic {
        frames.extend(realistic_halves(mode, w, h)?);
    }
    // Back-to-back input, output always ready: one output per cycle, plus a
    // gap of 3 cycles per frame (the next frame's first sample is taken
    // after the last read of the frame before, and is read one cycle later).
    let run = check(&sim, mode, &frames, &RunOptions::default(), "streaming")?;
    // the first input beat is read back one cycle later, 3 pipeline cycles
    ensure(run.first_output_cycle == Some(4), || {
        format!(
            "latency: first output in cycle {:?}, expected 4",
            run.first_output_cycle
        )
    })?;
    let n_out = (frames.len() * w * h) as u64;
    let drain = RunOptions::default().drain_cycles as u64;
    ensure(
        run.cycles <= n_out + 3 * frames.len() as u64 + drain,
        || format!("throughput: {} cycles for {n_out} outputs", run.cycles),
    )?;
    let xs = RunOptions {
        x_seed: Some(seed as u32),
        ..stalls(seed)
    };
    check(
        &sim,
        mode,
        &frames,
        &xs,
        "with stalls, random initial values",
    )?;
    check(
        &sim,
        mode,
        &frames,
        &stalls(seed + 100),
        "with stalls (2nd pattern)",
    )?;
    // Input at the rate the DWT delivers it (about half the output rate).
    let slow = RunOptions {
        seed: seed + 200,
        idle: 0.5,
        ..RunOptions::default()
    };
    check(&sim, mode, &frames, &slow, "half-rate input")?;
    // Output mostly stalled: the writer runs ahead to the ring's limit and
    // must not overwrite a row the reader still needs.
    let fast_in = RunOptions {
        seed: seed + 300,
        backpressure: 0.7,
        ..RunOptions::default()
    };
    check(&sim, mode, &frames, &fast_in, "slow output")?;
    Ok(())
}

pub fn odd_64x33(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, Average, 64, 33, 2, true)
}

pub fn even_96x40(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, Average, 96, 40, 3, true)
}

pub fn single_pixel_edges(ctx: &Ctx) -> Result<()> {
    // H = 1 and 2 (one half row), 1-pixel rows and columns, odd H.
    for (w, h) in [(1, 1), (1, 2), (2, 5), (5, 2)] {
        full_regression(ctx, Average, w, h, 10 + w as u64 * 7 + h as u64, false)?;
    }
    Ok(())
}

pub fn edge_aware_96x40(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, EdgeAware, 96, 40, 21, true)
}

pub fn edge_aware_2x5(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, EdgeAware, 2, 5, 22, false)
}

pub fn wide_1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 5);
    let mut rng = StdRng::seed_from_u64(7);
    for mode in [Average, EdgeAware] {
        let sim = simulator(ctx, mode, w, h)?;
        let frames = vec![
            random_half(w, h, 255, &mut rng),
            extreme_halves(w, h).remove(2),
        ];
        check(&sim, mode, &frames, &stalls(7), "with stalls")?;
    }
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A frame cut in its first half row, then a full frame. While the writer
    // is on half row 0 the reader follows it one sample behind, so the cut
    // frame gives exactly the samples it delivered (full row 0, x < n), with
    // or without stalls; the next frame must come out exactly.
    let (w, h) = (64, 33);
    let sim = simulator(ctx, Average, w, h)?;
    let mut rng = StdRng::seed_from_u64(8);
    let part = random_half(w, h, 255, &mut rng);
    let full = random_half(w, h, 255, &mut rng);
    let n = w / 2;
    let mut input = stimulus(Average, std::slice::from_ref(&part));
    input.truncate(n);
    let mut want = expected(Average, std::slice::from_ref(&part))[..n].to_vec();
    want.extend(expected(Average, std::slice::from_ref(&full)));
    input.extend(stimulus(Average, &[full]));
    for seed in [8, 9] {
        let run = sim.run(&input, want.len(), &stalls(seed))?;
        same_stream("up-sampler resync", &run.outputs, &want, |i, v| {
            format!("output #{i}: {v:x?}")
        })?;
    }
    Ok(())
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let (w, h) = (64, 33);
    let sim = simulator(ctx, Average, w, h)?;
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![
        random_half(w, h, 255, &mut rng),
        random_half(w, h, 255, &mut rng),
    ];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(
            &sim,
            Average,
            &frames,
            &o,
            &format!("x-initial seed {x_seed}"),
        )?;
    }
    Ok(())
}

pub fn rust_hdl_model(_: &Ctx) -> Result<()> {
    let (w, h) = (4, 5);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_half(w, h, 255, &mut rng)];
    let input = stimulus(Average, &frames);
    let want = expected(Average, &frames);
    let mut m = UpsampleAverage::new(w, h)?;
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(w * h + 20) {
        m.clock.next = false.into();
        m.reset_n.next = cycle >= 2;
        m.out_ready.next = true;
        let offer = cycle >= 2 && k < input.len();
        m.in_valid.next = offer;
        if offer {
            let (l, r) = unpack_pair(input[k][0]);
            m.in_data.next.l = (l as u64).into();
            m.in_data.next.r = (r as u64).into();
            m.in_sof.next = input[k][1] == 1;
        }
        settle(&mut m)?;
        if m.out_valid.val() {
            let d = m.out_data.val();
            got.push(vec![
                pack_pair(d.l.to_u64() as u8, d.r.to_u64() as u8),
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
    same_stream("rust-hdl up-sampler", &got, &want, |i, v| {
        format!("output #{i}: {v:x?}")
    })
}
