//! Regression of the LR check + fill block against the golden model
//! (`model::lrcheck::lr_check_fill`), output by output, in Verilator: several
//! frame sizes (two widths, even and odd heights, 1-pixel edges), random,
//! extreme (no valid pixel, one valid pixel, valid only at the row ends, the
//! `x >= dL` and `|dL - dR| <= 1` boundaries) and realistic maps (the
//! model's own up-sampled maps of synthetic pairs), back-to-back frames, with
//! and without random input gaps and output backpressure, random
//! register/memory initial values, frames cut short by a new frame start,
//! and the rust-hdl model.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::app::synthetic;
use crate::config::CoreConfig;
use crate::hdl::{emit, Design};
use crate::model::frame::Frame;
use crate::model::lrcheck::{consistency_mask, lr_check_fill};
use crate::model::run_model;
use crate::regress::check::{block_spec, ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::disparity::pack_pair;
use crate::rtl::LrCheckFill;
use crate::sim::{build, RunOptions, SimRun, Simulator};

cases! {
    odd_64x33 => "lrcheck: 64x33 (odd height), random + extreme + real, streaming and stalls",
    even_96x40 => "lrcheck: 96x40 (even height), random + extreme + real, streaming and stalls",
    single_pixel_edges => "lrcheck: 1-pixel edges (1x1 1x4 5x1 3x7)",
    wide_1280 => "lrcheck: 1280x4, disparities up to 255, with stalls",
    resync => "lrcheck: resync after cut frames (2 cut points)",
    random_init => "lrcheck: random initial values (3 seeds)",
    rust_hdl_model => "lrcheck: rust-hdl model of the kernel, 6x4",
}

pub fn emit_lr(w: usize, h: usize) -> Result<Design> {
    let mut b = LrCheckFill::new(w, h)?;
    Ok(emit(
        &mut b,
        "lrcheck",
        &format!("LR check and fill, W={w} H={h}"),
    )?)
}

/// Every simulator is built for random initial values: the same build runs
/// with zeroed (no `x_seed`) or random (`x_seed`) registers and memories,
/// so each parameter point needs one build.
fn simulator(ctx: &Ctx, w: usize, h: usize) -> Result<Simulator> {
    Ok(build(&emit_lr(w, h)?, &block_spec(), &ctx.build_opts_x())?)
}

/// Full-resolution left and right maps of one frame.
#[derive(Clone)]
struct Maps {
    l: Frame<u8>,
    r: Frame<u8>,
}

/// Independent random maps below `dmax`: mostly invalid pixels, long gaps.
fn random_maps(w: usize, h: usize, dmax: u8, rng: &mut StdRng) -> Maps {
    let mut f = || Frame::from_fn(w, h, |_, _| rng.gen_range(0..dmax));
    Maps { l: f(), r: f() }
}

/// Random maps that mostly agree: dR(x - dL) is dL + {-2..2}, so the check
/// sees both sides of its `<= 1` boundary, and some dL exceed x.
fn consistent_maps(w: usize, h: usize, dmax: u8, rng: &mut StdRng) -> Maps {
    let l = Frame::from_fn(w, h, |_, _| rng.gen_range(0..dmax));
    let mut r = Frame::from_fn(w, h, |_, _| rng.gen_range(0..dmax));
    for y in 0..h {
        for x in 0..w {
            let d = l.get(x, y) as usize;
            if x >= d && rng.gen_bool(0.7) {
                let v = (d as i32 + rng.gen_range(-2..=2)).clamp(0, 255) as u8;
                r.set(x - d, y, v);
            }
        }
    }
    Maps { l, r }
}

fn extreme_maps(w: usize, h: usize) -> Vec<Maps> {
    let flat = |v: u8| Frame::new(w, h, v);
    let mut v = vec![
        // all valid (all zero)
        Maps {
            l: flat(0),
            r: flat(0),
        },
        // all max: dL = 255 > x (W < 256): no valid pixel anywhere -> 0
        Maps {
            l: flat(255),
            r: flat(255),
        },
        // dL = x everywhere: x >= dL holds at the boundary, dR(0) decides
        Maps {
            l: Frame::from_fn(w, h, |x, _| x.min(255) as u8),
            r: Frame::from_fn(w, h, |x, y| if x == 0 { (y % 3) as u8 * 200 } else { 9 }),
        },
    ];
    // One valid pixel per row, at a column that moves (first, last, middle),
    // with a value that changes by row, and rows without any valid pixel.
    let pick = |y: usize| match y % 4 {
        0 => Some(0),
        1 => Some(w - 1),
        2 => None,
        _ => Some(w / 2),
    };
    let val = |y: usize, c: usize| ((y * 5 % 8).min(c)) as u8;
    v.push(Maps {
        l: Frame::from_fn(
            w,
            h,
            |x, y| {
                if pick(y) == Some(x) {
                    val(y, x)
                } else {
                    255
                }
            },
        ),
        r: Frame::from_fn(w, h, |_, y| pick(y).map_or(0, |c| val(y, c))),
    });
    // Valid only at both ends of each row (0 at x = 0, e at x = W-1): the
    // inside takes the smaller one.
    let e = |y: usize| ((y * 7 + 3) % w.min(200)) as u8;
    v.push(Maps {
        l: Frame::from_fn(w, h, |x, y| {
            if x == 0 {
                0
            } else if x + 1 == w {
                e(y)
            } else {
                255
            }
        }),
        r: Frame::from_fn(
            w,
            h,
            |x, y| {
                if x + 1 + e(y) as usize == w {
                    e(y)
                } else {
                    0
                }
            },
        ),
    });
    v
}

/// The model's own up-sampled maps of synthetic pairs (what the core's LR
/// check sees), with the model's `filled` as a cross-check.
fn realistic_maps(w: usize, h: usize) -> Result<Vec<Maps>> {
    let mut v = vec![];
    for seed in [1u64, 2] {
        let p = synthetic::generate(w, h, seed)?;
        let mut cfg = CoreConfig::paper();
        cfg.dmax = p.dmax;
        let out = run_model(&cfg, &p.left, &p.right)?;
        ensure(
            out.filled == lr_check_fill(&out.full_left, &out.full_right),
            || format!("the model's filled map is not lr_check_fill of its maps (seed {seed})"),
        )?;
        v.push(Maps {
            l: out.full_left,
            r: out.full_right,
        });
    }
    Ok(v)
}

fn stimulus(frames: &[Maps]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for (i, (l, r)) in f.l.data.iter().zip(&f.r.data).enumerate() {
            v.push(vec![pack_pair(*l, *r), u64::from(i == 0)]);
        }
    }
    v
}

fn expected(frames: &[Maps]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let o = lr_check_fill(&f.l, &f.r);
        for y in 0..o.h {
            for x in 0..o.w {
                v.push(vec![
                    o.get(x, y) as u64,
                    u64::from(x == 0 && y == 0),
                    u64::from(x + 1 == o.w),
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
    frames: &[Maps],
    opts: &RunOptions,
    what: &str,
) -> Result<SimRun> {
    let want = expected(frames);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    let per_frame = w * h;
    same_stream(
        &format!("LR check {w}x{h} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / per_frame, (i % per_frame) / w, i % w);
            let f = &frames[fr.min(frames.len() - 1)];
            let m = consistency_mask(&f.l, &f.r);
            format!(
                "frame {fr}, row {y}, x {x} (dL {} valid {}): filled {} sof {} eol {}",
                f.l.get(x, y),
                m.get(x, y),
                v[0],
                v[1],
                v[2]
            )
        },
    )?;
    Ok(run)
}

fn full_regression(ctx: &Ctx, w: usize, h: usize, seed: u64, realistic: bool) -> Result<()> {
    let sim = simulator(ctx, w, h)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let dmax = w.clamp(2, 40) as u8;
    let mut frames = extreme_maps(w, h);
    frames.push(random_maps(w, h, dmax, &mut rng));
    frames.push(consistent_maps(w, h, dmax, &mut rng));
    frames.push(consistent_maps(w, h, 4, &mut rng));
    if realistic {
        frames.extend(realistic_maps(w, h)?);
    }
    // Back-to-back input, output always ready: one pixel per cycle with no
    // bubble between rows; each frame adds its tail (passes 2 and 3 of its
    // last rows: 2W cycles, plus the pipeline).
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming")?;
    // lag: two rows (passes 1 and 2 of row 0) and the pipeline
    let lag = (2 * w + LrCheckFill::LAG_CYCLES) as u64;
    ensure(run.first_output_cycle == Some(lag), || {
        format!(
            "latency: first output in cycle {:?}, expected {lag}",
            run.first_output_cycle,
        )
    })?;
    let n = (frames.len() * w * h) as u64;
    let tail = lag - 1;
    let drain = RunOptions::default().drain_cycles as u64;
    if w >= 5 {
        // (below 5 columns the ring interlock also stalls pass 1 in a frame)
        ensure(run.cycles <= n + frames.len() as u64 * tail + drain, || {
            format!("throughput: {} cycles for {n} pixels", run.cycles)
        })?;
    }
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
    full_regression(ctx, 64, 33, 2, true)
}

pub fn even_96x40(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 96, 40, 3, true)
}

pub fn single_pixel_edges(ctx: &Ctx) -> Result<()> {
    // one pixel, one column, one row, and rows shorter than the ring
    // interlock's reach
    for (w, h) in [(1, 1), (1, 4), (5, 1), (3, 7)] {
        full_regression(ctx, w, h, 10 + w as u64 * 7 + h as u64, false)?;
    }
    Ok(())
}

pub fn wide_1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 4);
    let sim = simulator(ctx, w, h)?;
    let mut rng = StdRng::seed_from_u64(7);
    // disparities up to 255: the check reaches 255 columns back
    let frames = vec![
        consistent_maps(w, h, 255, &mut rng),
        extreme_maps(w, h).remove(4),
    ];
    check(&sim, w, h, &frames, &stalls(7), "with stalls")?;
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // Cut frames followed by a full one; the full one must come out exactly.
    // (a) cut in row 0: nothing of it can have left, whatever the stalls;
    // (b) cut in row 1, output backpressure only: pass 2 moves at most one
    //     column per accepted beat, so it cannot finish row 0 before the new
    //     frame starts, and nothing of the cut frame leaves either.
    let (w, h) = (64, 33);
    let sim = simulator(ctx, w, h)?;
    let mut rng = StdRng::seed_from_u64(8);
    let part = consistent_maps(w, h, 20, &mut rng);
    let full = consistent_maps(w, h, 20, &mut rng);
    let want = expected(std::slice::from_ref(&full));
    let bp_only = RunOptions {
        seed: 9,
        backpressure: 0.4,
        ..RunOptions::default()
    };
    for (cut, opts) in [(w / 2, stalls(8)), (w + w / 2, bp_only)] {
        let mut input = stimulus(std::slice::from_ref(&part));
        input.truncate(cut);
        input.extend(stimulus(std::slice::from_ref(&full)));
        let run = sim.run(&input, want.len(), &opts)?;
        same_stream(
            &format!("LR check resync after {cut} pixels"),
            &run.outputs,
            &want,
            |i, v| format!("output #{i} (row {}, x {}): {v:?}", i / w, i % w),
        )?;
    }
    Ok(())
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let (w, h) = (64, 33);
    let sim = simulator(ctx, w, h)?;
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![
        consistent_maps(w, h, 30, &mut rng),
        consistent_maps(w, h, 30, &mut rng),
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
    let (w, h) = (6, 4);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![consistent_maps(w, h, 4, &mut rng)];
    let input = stimulus(&frames);
    let want = expected(&frames);
    let mut m = LrCheckFill::new(w, h)?;
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(w * h + 3 * w + 20) {
        m.clock.next = false.into();
        m.reset_n.next = cycle >= 2;
        m.out_ready.next = true;
        let offer = cycle >= 2 && k < input.len();
        m.in_valid.next = offer;
        if offer {
            m.in_data.next.l = (input[k][0] & 0xff).into();
            m.in_data.next.r = (input[k][0] >> 8).into();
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
    same_stream("rust-hdl LR check", &got, &want, |i, v| {
        format!("output #{i}: {v:?}")
    })
}
