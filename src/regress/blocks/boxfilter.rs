//! Regression of the box filter block (`rtl::BoxFilter`) against the golden
//! model's window sums (`model::boxfilter::box_sum`, edge replication), output
//! by output in Verilator: several frame sizes and radii (including frames
//! smaller than the window), random and extreme values (signed, two's
//! complement at the block's width), back-to-back frames, random input gaps
//! and output backpressure, and random register/memory initial values.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::hdl::{emit, Design};
use crate::model::boxfilter::box_sum;
use crate::regress::check::{block_spec, ensure, lint_clean, same_stream, sign_extend, to_bits};
use crate::regress::Ctx;
use crate::rtl::BoxFilter;
use crate::sim::{build, BuildOptions, RunOptions, Simulator};

cases! {
    r3_typical => "box filter: 40x17 r=3, streaming and stalls",
    r1 => "box filter: 23x9 r=1, streaming and stalls",
    r2 => "box filter: 16x12 r=2, streaming and stalls",
    smaller_than_window => "box filter: frames smaller than the window (3x2 r=3, 2x1 r=1)",
    random_init => "box filter: 19x11 r=3 random initial values",
    delay_mode => "box filter: delay mode reproduces its input, 21x9 r=3",
}

/// Width of the emitted sums (values are sign-extended to it).
pub const B: usize = 24;

pub fn emit_box(w: usize, h: usize, r: usize) -> Result<Design> {
    let mut b = BoxFilter::<B>::new(w, h, r)?;
    Ok(emit(
        &mut b,
        "box_filter",
        &format!("box filter, W={w} H={h} r={r}, {B}-bit sums"),
    )?)
}

fn simulator(w: usize, h: usize, r: usize, opts: &BuildOptions) -> Result<Simulator> {
    Ok(build(&emit_box(w, h, r)?, &block_spec(), opts)?)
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
) -> Result<()> {
    let want = expected(frames, w, h, r);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    same_stream(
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
    )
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

fn regression(ctx: &Ctx, w: usize, h: usize, r: usize, seed: u64) -> Result<()> {
    let sim = simulator(w, h, r, &ctx.build_opts())?;
    let f = frames(w, h, seed);
    check(&sim, w, h, r, &f, &RunOptions::default(), "streaming")?;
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
    )
}

pub fn r3_typical(ctx: &Ctx) -> Result<()> {
    regression(ctx, 40, 17, 3, 1)
}

pub fn r1(ctx: &Ctx) -> Result<()> {
    regression(ctx, 23, 9, 1, 2)
}

pub fn r2(ctx: &Ctx) -> Result<()> {
    regression(ctx, 16, 12, 2, 3)
}

pub fn smaller_than_window(ctx: &Ctx) -> Result<()> {
    // 3x2 frame with a 7x7 window: every tap is a replicated edge.
    regression(ctx, 3, 2, 3, 4)?;
    regression(ctx, 2, 1, 1, 5)?;
    ensure(BoxFilter::<B>::new(1, 5, 1).is_err(), || {
        "a 1-pixel-wide box filter was accepted".into()
    })
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let (w, h, r) = (19, 11, 3);
    let sim = simulator(w, h, r, &ctx.build_opts_x())?;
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
        )?;
    }
    Ok(())
}

pub fn delay_mode(ctx: &Ctx) -> Result<()> {
    let (w, h, r) = (21, 9, 3);
    let mut b = BoxFilter::<B>::delay(w, h, r)?;
    let d = emit(&mut b, "box_delay", "delay line")?;
    lint_clean(&d)?;
    let sim = build(&d, &block_spec(), &ctx.build_opts())?;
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
    let run = sim.run(&stimulus(&f), want.len(), &opts)?;
    same_stream("box delay", &run.outputs, &want, |i, v| {
        format!("#{i}: {:?}", v)
    })
}
