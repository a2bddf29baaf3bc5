//! Regression of the vertical Haar DWT block against the golden model
//! (`model::dwt::dwt_vertical`), output by output, in Verilator: several frame
//! sizes (two widths, even and odd heights, 1-pixel edges), random and
//! extreme pictures, back-to-back frames, with and without random input gaps
//! and output backpressure, and with random register/memory initial values.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::hdl::{emit, Design};
use crate::model::dwt::dwt_vertical;
use crate::model::frame::{Frame, Rgb};
use crate::regress::check::{block_spec, ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::pixel::{pack, unpack};
use crate::rtl::VerticalDwt;
use crate::sim::{build, BuildOptions, RunOptions, SimRun, Simulator};

cases! {
    even_37x10 => "dwt: 37x10 (even height), random + extreme, streaming and stalls",
    odd_37x9 => "dwt: 37x9 (odd height), random + extreme, streaming and stalls",
    even_160x6 => "dwt: 160x6, random + extreme, streaming and stalls",
    odd_160x5 => "dwt: 160x5, random + extreme, streaming and stalls",
    single_pixel_edges => "dwt: 1-pixel edges (1x1 1x2 1x5 2x1 5x1)",
    wide_1280 => "dwt: 1280x3 with stalls",
    resync => "dwt: resync after a truncated frame",
    random_init => "dwt: random initial values (3 seeds)",
    rust_hdl_model => "dwt: rust-hdl model of the kernel, 5x3",
}

pub fn emit_dwt(w: usize, h: usize) -> Result<Design> {
    let mut d = VerticalDwt::new(w, h)?;
    Ok(emit(&mut d, "dwt", &format!("vertical DWT, W={w} H={h}"))?)
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Result<Simulator> {
    Ok(build(&emit_dwt(w, h)?, &block_spec(), opts)?)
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
) -> Result<SimRun> {
    let want = expected(frames);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    let per_frame = w * h.div_ceil(2);
    same_stream(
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
    )?;
    Ok(run)
}

fn full_regression(ctx: &Ctx, w: usize, h: usize, seed: u64) -> Result<()> {
    let sim = simulator(w, h, &ctx.build_opts())?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_pairs(w, h);
    frames.push(random_pair(w, h, &mut rng));
    frames.push(random_pair(w, h, &mut rng));
    // back-to-back frames, no gaps: one pixel per clock in, one out per row pair
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming")?;
    let n_in = (w * h * frames.len()) as u64;
    ensure(
        run.cycles
            <= n_in + VerticalDwt::LATENCY as u64 + RunOptions::default().drain_cycles as u64,
        || format!("throughput: {} cycles for {n_in} input pixels", run.cycles),
    )?;
    // random idle input cycles and output backpressure
    check(&sim, w, h, &frames, &stalls(seed), "with stalls")?;
    check(
        &sim,
        w,
        h,
        &frames,
        &stalls(seed + 1),
        "with stalls (2nd pattern)",
    )?;
    Ok(())
}

pub fn even_37x10(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 37, 10, 1)
}

pub fn odd_37x9(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 37, 9, 2)
}

pub fn even_160x6(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 160, 6, 3)
}

pub fn odd_160x5(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 160, 5, 4)
}

pub fn single_pixel_edges(ctx: &Ctx) -> Result<()> {
    // 1-pixel-wide columns and 1-row frames (the odd-height rule alone).
    for (w, h) in [(1, 1), (1, 2), (1, 5), (2, 1), (5, 1)] {
        full_regression(ctx, w, h, 10 + w as u64 * 7 + h as u64)?;
    }
    Ok(())
}

pub fn wide_1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 3);
    let sim = simulator(w, h, &ctx.build_opts())?;
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![random_pair(w, h, &mut rng), extreme_pairs(w, h).remove(2)];
    check(&sim, w, h, &frames, &stalls(7), "with stalls")?;
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A truncated frame (half a row pair) followed by a full one: the second
    // must come out exactly as if the first had never happened.
    let (w, h) = (37, 9);
    let sim = simulator(w, h, &ctx.build_opts())?;
    let mut rng = StdRng::seed_from_u64(8);
    let full = random_pair(w, h, &mut rng);
    let part = random_pair(w, h, &mut rng);
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(w + w / 2); // row 0 and half of row 1: w/2 outputs
    let want_part = expected(&[part]);
    let mut want = want_part[..w / 2].to_vec();
    want.extend(expected(std::slice::from_ref(&full)));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(8))?;
    same_stream("DWT resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    })
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    // Registers and the line buffer start random (--x-initial unique); the
    // reset must bring the control state to a known value, and nothing may
    // read the line buffer before writing it.
    let (w, h) = (37, 9);
    let sim = simulator(w, h, &ctx.build_opts_x())?;
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![random_pair(w, h, &mut rng), random_pair(w, h, &mut rng)];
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
    // rust-hdl's own simulation of the kernel (no stalls), on a small frame:
    // kernel semantics, emitted Verilog and the golden model agree.
    let (w, h) = (5, 3);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_pair(w, h, &mut rng)];
    let input = stimulus(&frames);
    let want = expected(&frames);
    let mut m = VerticalDwt::new(w, h)?;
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
    same_stream("rust-hdl DWT", &got, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    })
}
