//! Regression of the grey + x-gradient block against the golden model
//! (`model::grey::grey`, `model::grey::gradient_x`), output by output, in
//! Verilator: several widths (1, 3, 37, 1280), random, extreme and real
//! (synthetic pair) pictures, back-to-back frames, with and without random
//! input gaps and output backpressure, and with random initial values.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::app::synthetic;
use crate::hdl::{emit, Design};
use crate::model::dwt::dwt_vertical;
use crate::model::frame::{Frame, Rgb};
use crate::model::grey::{gradient_x, grey_frame};
use crate::regress::check::{block_spec, ensure, same_stream, stalls};
use crate::regress::Ctx;
use crate::rtl::pixel::pack;
use crate::rtl::{GreyGrad, GreyGradSample};
use crate::sim::{build, RunOptions, SimRun, Simulator};

cases! {
    wide_37 => "grey+grad: W=37, random + extreme + real, streaming, stalls, sparse input",
    narrow_1 => "grey+grad: W=1 (replicated ends)",
    narrow_3 => "grey+grad: W=3 (replicated ends)",
    wide_1280 => "grey+grad: W=1280, streaming and stalls",
    random_init => "grey+grad: random initial values (3 seeds)",
    resync => "grey+grad: resync after a cut frame",
}

pub fn emit_gg(w: usize) -> Result<Design> {
    let mut b = GreyGrad::new(w)?;
    Ok(emit(
        &mut b,
        "grey_grad",
        &format!("grey + x-gradient, W={w}"),
    )?)
}

/// One build per width, with `x_unique` so that the same binary also runs
/// the random-initial-value checks (without `x_seed` registers start at
/// zero, as in a plain build).
fn simulator(ctx: &Ctx, w: usize) -> Result<Simulator> {
    Ok(build(&emit_gg(w)?, &block_spec(), &ctx.build_opts_x())?)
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
fn real_pair(w: usize, h: usize, seed: u64) -> Result<Pair> {
    let s = synthetic::generate(w.max(32), (2 * h).max(32), seed)?;
    let crop = |f: &Frame<Rgb>| {
        let d = dwt_vertical(f);
        Frame::from_fn(w, h, |x, y| d.get(x, y))
    };
    Ok(Pair {
        left: crop(&s.left),
        right: crop(&s.right),
    })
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
) -> Result<SimRun> {
    let want = expected(frames);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    same_stream(
        &format!("grey+grad W={w} {what}"),
        &run.outputs,
        &want,
        describe(w, h),
    )?;
    Ok(run)
}

fn full_regression(ctx: &Ctx, w: usize, h: usize, seed: u64) -> Result<()> {
    let sim = simulator(ctx, w)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_pairs(w, h);
    frames.push(random_pair(w, h, &mut rng));
    frames.push(real_pair(w, h, seed)?);
    frames.push(random_pair(w, h, &mut rng));
    // back to back, no gaps: one pixel per clock, rows and frames never wait
    // for the row-end output (it leaves with the next row's first pixel)
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming")?;
    let n_in = (w * h * frames.len()) as u64;
    ensure(
        run.cycles <= n_in + 4 + RunOptions::default().drain_cycles as u64,
        || format!("throughput: {} cycles for {n_in} input pixels", run.cycles),
    )?;
    check(&sim, w, h, &frames, &stalls(seed), "with stalls")?;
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
    )?;
    Ok(())
}

pub fn wide_37(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 37, 5, 1)
}

// One- and three-pixel rows: every output uses a replicated end.
pub fn narrow_1(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 1, 4, 21)
}

pub fn narrow_3(ctx: &Ctx) -> Result<()> {
    full_regression(ctx, 3, 4, 23)
}

pub fn wide_1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 2);
    let sim = simulator(ctx, w)?;
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![
        random_pair(w, h, &mut rng),
        real_pair(w, h, 3)?,
        extreme_pairs(w, h).remove(2),
    ];
    check(&sim, w, h, &frames, &RunOptions::default(), "streaming")?;
    check(&sim, w, h, &frames, &stalls(7), "with stalls")?;
    Ok(())
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let (w, h) = (37, 3);
    let sim = simulator(ctx, w)?;
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![random_pair(w, h, &mut rng), real_pair(w, h, 9)?];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"))?;
    }
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A frame cut after 1.5 rows, then a full frame: the cut frame gives
    // its outputs up to the one before the cut (the last one's x+1 never
    // came), the next frame comes out exactly.
    let (w, h) = (37, 3);
    let sim = simulator(ctx, w)?;
    let mut rng = StdRng::seed_from_u64(8);
    let part = random_pair(w, h, &mut rng);
    let full = random_pair(w, h, &mut rng);
    let cut = w + w / 2;
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(cut);
    let mut want = expected(&[part])[..cut - 1].to_vec();
    want.extend(expected(std::slice::from_ref(&full)));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(8))?;
    same_stream("grey+grad resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    })
}
