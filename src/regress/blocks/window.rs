//! Non-square guided-filter windows ((2rx+1) x (2ry+1), `radius_x` !=
//! `radius`), in Verilator against the golden model, output by output: the
//! box filter (`model::boxfilter::box_sum`) and its delay line at several
//! (rx, ry), including frames narrower than the window, and the cost-volume
//! filter (`model::guidance::guidance_stats` + `model::gifu::gifu`) at the
//! tuned 15 x 5 window, each back to back and with random input gaps and
//! output backpressure. (The whole core with a 15 x 5 window is
//! `regress::core::window_15x5`.)

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use super::boxfilter::B;
use crate::hdl::{emit, Design};
use crate::model::boxfilter::{box_sum, Window};
use crate::model::frame::Frame;
use crate::model::gifu::{gifu, GifFormat};
use crate::model::guidance::guidance_stats;
use crate::regress::check::{block_spec, ensure, same_stream, sign_extend, stalls, to_bits};
use crate::regress::Ctx;
use crate::rtl::{BoxFilter, CostVolumeFilter};
use crate::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};

cases! {
    box_wide_15x5 => "window: box filter 15x5 (rx 7, ry 2), 40x13 and 9x4 (narrower than the window), streaming and stalls",
    box_wide_7x3 => "window: box filter 7x3 (rx 3, ry 1), 23x9 and 5x2, streaming and stalls",
    box_tall_3x7 => "window: box filter 3x7 (rx 1, ry 3), 17x14 and 6x5, streaming and stalls",
    delay_line => "window: box delay line lag at 15x5 (24x9) and 3x7 (13x10), streaming and stalls",
    cvf_wide_15x5 => "window: cost-volume filter 26x9 dmax 4 15x5 eps=16 FA=10, streaming and stalls",
}

// ---- box filter -------------------------------------------------------------

/// The box filter (or, with `delay`, its delay line) over a non-square
/// window, with `B`-bit samples.
pub fn emit_box(w: usize, h: usize, win: Window, delay: bool) -> Result<Design> {
    let mut b = if delay {
        BoxFilter::<B>::delay(w, h, win)
    } else {
        BoxFilter::<B>::new(w, h, win)
    }?;
    let top = if delay { "box_delay" } else { "box_filter" };
    Ok(emit(
        &mut b,
        top,
        &format!("{top}, W={w} H={h} {win}, {B} bits"),
    )?)
}

fn box_frames(w: usize, h: usize, seed: u64) -> Vec<Vec<i64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    // |v| < 2^15: every window sum of up to 31 x 31 samples fits 24 bits.
    let lim = 1i64 << 15;
    vec![
        (0..w * h).map(|_| rng.gen_range(-lim..lim)).collect(),
        vec![lim - 1; w * h],
        // one bright sample per corner and at the centre: shows the window's shape
        (0..w * h)
            .map(|k| {
                let (x, y) = (k % w, k / w);
                let on =
                    (x == 0 || x == w - 1 || x == w / 2) && (y == 0 || y == h - 1 || y == h / 2);
                if on {
                    9999
                } else {
                    0
                }
            })
            .collect(),
        (0..w * h).map(|_| rng.gen_range(0..256)).collect(),
    ]
}

/// Runs the frames through the box filter (or its delay line), back to back
/// and with stalls, and compares every output with `box_sum` over `win` (or
/// the input itself).
fn box_regression(
    ctx: &Ctx,
    w: usize,
    h: usize,
    win: Window,
    delay: bool,
    seed: u64,
) -> Result<()> {
    let sim = build(
        &emit_box(w, h, win, delay)?,
        &block_spec(),
        &ctx.build_opts(),
    )?;
    let frames = box_frames(w, h, seed);
    let stimulus: Vec<Vec<u64>> = frames
        .iter()
        .flat_map(|f| {
            f.iter()
                .enumerate()
                .map(|(k, &v)| vec![to_bits(v, B), u64::from(k == 0)])
        })
        .collect();
    let mut want = vec![];
    for f in &frames {
        let mut s = Vec::new();
        if delay {
            s = f.clone();
        } else {
            box_sum(f, w, h, win, &mut s);
        }
        for (k, &v) in s.iter().enumerate() {
            want.push(vec![
                to_bits(v, B),
                u64::from(k == 0),
                u64::from(k % w == w - 1),
            ]);
        }
    }
    for opts in [RunOptions::default(), stalls(seed)] {
        let run = sim.run(&stimulus, want.len(), &opts)?;
        let what = format!(
            "box{} {w}x{h} {win}, idle {}",
            if delay { " delay" } else { "" },
            opts.idle
        );
        same_stream(&what, &run.outputs, &want, |i, v| {
            let k = i % (w * h);
            format!(
                "frame {}, (x {}, y {}): value {} sof {} eol {}",
                i / (w * h),
                k % w,
                k / w,
                sign_extend(v[0], B),
                v[1],
                v[2]
            )
        })?;
    }
    Ok(())
}

pub fn box_wide_15x5(ctx: &Ctx) -> Result<()> {
    box_regression(ctx, 40, 13, Window::new(7, 2), false, 1)?;
    // Narrower than the window: every row sum replicates both end columns.
    box_regression(ctx, 9, 4, Window::new(7, 2), false, 2)
}

pub fn box_wide_7x3(ctx: &Ctx) -> Result<()> {
    box_regression(ctx, 23, 9, Window::new(3, 1), false, 3)?;
    box_regression(ctx, 5, 2, Window::new(3, 1), false, 4)
}

pub fn box_tall_3x7(ctx: &Ctx) -> Result<()> {
    box_regression(ctx, 17, 14, Window::new(1, 3), false, 5)?;
    box_regression(ctx, 6, 5, Window::new(1, 3), false, 6)
}

/// The delay line has the non-square window's lag.
pub fn delay_line(ctx: &Ctx) -> Result<()> {
    box_regression(ctx, 24, 9, Window::new(7, 2), true, 7)?;
    box_regression(ctx, 13, 10, Window::new(1, 3), true, 8)
}

// ---- cost-volume filter -----------------------------------------------------

#[derive(Clone, Copy)]
struct CvfPoint {
    w: usize,
    h: usize,
    dmax: usize,
    win: Window,
    eps: u32,
    fa: u32,
}

fn cvf_simulator(p: CvfPoint, opts: &BuildOptions) -> Result<Simulator> {
    let mut b = CostVolumeFilter::new(p.w, p.h, p.dmax, p.win, p.eps, p.fa)?;
    let d = emit(
        &mut b,
        "cost_volume_filter",
        &format!(
            "cost-volume filter, W={} H2={} dmax={} {} eps={} FA={}",
            p.w, p.h, p.dmax, p.win, p.eps, p.fa
        ),
    )?;
    let ins: Vec<String> = std::iter::once("in_i".to_string())
        .chain((0..p.dmax).map(|k| format!("in_cost_{k}")))
        .chain(std::iter::once("in_sof".to_string()))
        .collect();
    let outs: Vec<String> = (0..p.dmax)
        .map(|k| format!("out_q_{k}"))
        .chain(["out_sof".to_string(), "out_eol".to_string()])
        .collect();
    let ins: Vec<&str> = ins.iter().map(|s| s.as_str()).collect();
    let outs: Vec<&str> = outs.iter().map(|s| s.as_str()).collect();
    for name in ins.iter().chain(&outs) {
        ensure(d.ports().iter().any(|q| q.name == *name), || {
            format!("no port {name}")
        })?;
    }
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", &ins),
        output: Channel::handshake("out_valid", "out_ready", &outs),
    };
    Ok(build(&d, &spec, opts)?)
}

/// One frame: guidance grey and dmax cost slices.
struct CvfInput {
    i: Frame<u8>,
    costs: Vec<Vec<u8>>,
}

fn cvf_inputs(p: CvfPoint, seed: u64) -> Vec<CvfInput> {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = p.w * p.h;
    let mut costs = |f: &mut dyn FnMut(&mut StdRng, usize) -> u8| -> Vec<Vec<u8>> {
        (0..p.dmax)
            .map(|_| (0..n).map(|k| f(&mut rng, k)).collect())
            .collect()
    };
    // Horizontal and vertical edges: a wide, short window sees them differently.
    let edges = Frame::from_fn(p.w, p.h, |x, y| {
        (if x < p.w / 2 { 30 } else { 200 })
            + (if y < p.h / 2 { 0 } else { 40 })
            + ((x + y) % 5) as u8
    });
    let random_i = Frame::from_fn(p.w, p.h, |x, y| {
        ((x * 131 + y * 71 + (x * y) % 17) % 256) as u8
    });
    vec![
        CvfInput {
            i: edges,
            costs: costs(&mut |r, _| r.gen_range(0..101)),
        },
        CvfInput {
            i: random_i,
            costs: costs(&mut |r, _| r.gen_range(0..=255)),
        },
        // flat guidance: var = 0, den = eps N^2 only
        CvfInput {
            i: Frame::new(p.w, p.h, 200),
            costs: costs(&mut |r, _| r.gen_range(0..101)),
        },
        // extreme: costs 0/255 checkerboard on a black/white guidance step
        CvfInput {
            i: Frame::from_fn(p.w, p.h, |x, y| if (x + y) % 3 == 0 { 0 } else { 255 }),
            costs: costs(&mut |_, k| if k % 2 == 0 { 255 } else { 0 }),
        },
    ]
}

fn cvf_regression(ctx: &Ctx, p: CvfPoint, seed: u64) -> Result<()> {
    let sim = cvf_simulator(p, &ctx.build_opts())?;
    let frames = cvf_inputs(p, seed);
    let mut stimulus = vec![];
    let mut want = vec![];
    for f in &frames {
        let g = guidance_stats(&f.i, p.win, p.eps);
        let qs: Vec<Vec<i16>> = f
            .costs
            .iter()
            .map(|c| {
                let mut q = Vec::new();
                gifu(&g, c, p.win, GifFormat::exact(p.fa), &mut q);
                q
            })
            .collect();
        for k in 0..p.w * p.h {
            let mut s = vec![f.i.data[k] as u64];
            s.extend(f.costs.iter().map(|c| c[k] as u64));
            s.push(u64::from(k == 0));
            stimulus.push(s);
            let mut o: Vec<u64> = qs.iter().map(|q| to_bits(q[k] as i64, 16)).collect();
            o.push(u64::from(k == 0));
            o.push(u64::from(k % p.w == p.w - 1));
            want.push(o);
        }
    }
    let per = p.w * p.h;
    for opts in [RunOptions::default(), stalls(seed)] {
        let run = sim.run(&stimulus, want.len(), &opts)?;
        let what = format!("CVF {} idle {}", p.win, opts.idle);
        same_stream(&what, &run.outputs, &want, |i, v| {
            let k = i % per;
            let q: Vec<i64> = v[..p.dmax].iter().map(|&x| sign_extend(x, 16)).collect();
            format!(
                "frame {}, (x {}, y {}): q {:?} sof {} eol {}",
                i / per,
                k % p.w,
                k / p.w,
                q,
                v[p.dmax],
                v[p.dmax + 1]
            )
        })?;
    }
    Ok(())
}

pub fn cvf_wide_15x5(ctx: &Ctx) -> Result<()> {
    cvf_regression(
        ctx,
        CvfPoint {
            w: 26,
            h: 9,
            dmax: 4,
            win: Window::new(7, 2),
            eps: 16,
            fa: 10,
        },
        11,
    )
}
