//! Regression of the cost-volume filter (`rtl::CostVolumeFilter`: shared
//! guidance statistics, one guided filter per disparity in time-shared
//! lanes) against the golden model (`model::guidance::guidance_stats` +
//! `model::gifu::gifu`), output by output in Verilator: square and
//! non-square windows, several eps and stored formats (saturating on the
//! extreme inputs), lanes shared by two disparities (odd and even dmax) or
//! not, two interleaved views, random and structured guidance, random and
//! extreme costs, back-to-back frames, random input gaps and output
//! backpressure, and random initial register values.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::hdl::{emit, Design};
use crate::model::boxfilter::Window;
use crate::model::frame::Frame;
use crate::model::gifu::{gifu, GifFormat};
use crate::model::guidance::guidance_stats;
use crate::regress::check::{ensure, same_stream, sign_extend, stalls, to_bits};
use crate::regress::Ctx;
use crate::rtl::dsp::Multipliers;
use crate::rtl::CostVolumeFilter;
use crate::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};

cases! {
    paper_shared => "gif: cost-volume filter 24x11 dmax 4 r=3 eps=1, paper formats, 2-way lanes, streaming and stalls",
    paper_single => "gif: cost-volume filter 24x11 dmax 4 r=3 eps=1, paper formats, 1-way lanes",
    odd_dmax_r1 => "gif: cost-volume filter 17x8 dmax 3 (odd, 2-way) r=1 eps=64 FA=8, narrow saturating formats",
    r4_eps65535 => "gif: cost-volume filter 16x10 dmax 2 r=4 eps=65535 FA=12, 16-bit a and bs",
    r4_eps1_dual => "gif: cost-volume filter 18x10 dmax 3 r=4 eps=1 (covN pre-shift with shifts above it), 2-way lanes",
    wide_views => "gif: cost-volume filter 26x9 dmax 4 15x5 window eps=16, two interleaved views (best's shape)",
    tall_3x7 => "gif: cost-volume filter 17x14 dmax 3 3x7 window, 2-way lanes",
    random_init => "gif: cost-volume filter 16x9 random initial values",
}

/// The paper's and best's stored formats (`config` defaults).
pub const PAPER_FORMAT: GifFormat = GifFormat {
    fa: 6,
    a_bits: 10,
    b_shift: 6,
    b_bits: 13,
};

/// One parameter point of the filter.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub w: usize,
    pub h: usize,
    pub dmax: usize,
    pub win: Window,
    pub eps: u32,
    pub fmt: GifFormat,
    pub cost_max: u64,
    pub views: usize,
    pub t: usize,
    pub mul: Multipliers,
}

pub fn emit_cvf(p: Point) -> Result<Design> {
    let mut b = CostVolumeFilter::new(
        p.w, p.h, p.dmax, p.win, p.eps, p.fmt, p.cost_max, p.views, p.t, p.mul,
    )?;
    Ok(emit(
        &mut b,
        "cost_volume_filter",
        &format!(
            "cost-volume filter, W={} H2={} dmax={} window {} eps={} {:?} views={} t={}",
            p.w, p.h, p.dmax, p.win, p.eps, p.fmt, p.views, p.t
        ),
    )?)
}

fn port_names(d: &Design, prefix: &str) -> Vec<String> {
    let mut v: Vec<String> = d
        .ports()
        .iter()
        .map(|p| p.name.clone())
        .filter(|n| n.starts_with(prefix))
        .collect();
    // in_cost_0, in_cost_1, ..., in_cost_10: numeric order
    v.sort_by_key(|n| {
        n[prefix.len()..]
            .trim_start_matches('_')
            .parse::<usize>()
            .unwrap_or(0)
    });
    v
}

fn spec(d: &Design) -> StreamSpec {
    let mut ins = vec!["in_i".to_string()];
    ins.extend(port_names(d, "in_cost"));
    ins.push("in_sof".into());
    let mut outs = port_names(d, "out_q");
    outs.push("out_sof".into());
    outs.push("out_eol".into());
    let ins: Vec<&str> = ins.iter().map(|s| s.as_str()).collect();
    let outs: Vec<&str> = outs.iter().map(|s| s.as_str()).collect();
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", &ins),
        output: Channel::handshake("out_valid", "out_ready", &outs),
    }
}

fn simulator(p: Point, opts: &BuildOptions) -> Result<Simulator> {
    let d = emit_cvf(p)?;
    let s = spec(&d);
    ensure(s.input.fields.len() == p.dmax + 2, || {
        format!("input fields {:?} for dmax {}", s.input.fields, p.dmax)
    })?;
    Ok(build(&d, &s, opts)?)
}

/// One volume: guidance grey and dmax cost slices.
#[derive(Clone)]
struct Volume {
    i: Frame<u8>,
    costs: Vec<Vec<u8>>,
}

/// One frame: `views` volumes, streamed row by row interleaved.
type Input = Vec<Volume>;

fn stimulus(frames: &[Input], p: Point) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for y in 0..p.h {
            for (view, vol) in f.iter().enumerate() {
                for x in 0..p.w {
                    let k = y * p.w + x;
                    let mut s = vec![vol.i.data[k] as u64];
                    s.extend(vol.costs.iter().map(|c| c[k] as u64));
                    s.push(u64::from(k == 0 && view == 0));
                    v.push(s);
                }
            }
        }
    }
    v
}

fn expected(frames: &[Input], p: Point) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let qs: Vec<Vec<Vec<i16>>> = f
            .iter()
            .map(|vol| {
                let g = guidance_stats(&vol.i, p.win, p.eps);
                vol.costs
                    .iter()
                    .map(|c| {
                        let mut q = Vec::new();
                        gifu(&g, c, p.win, p.fmt, &mut q);
                        q
                    })
                    .collect()
            })
            .collect();
        for y in 0..p.h {
            for (view, q) in qs.iter().enumerate() {
                for x in 0..p.w {
                    let k = y * p.w + x;
                    let mut s: Vec<u64> = q.iter().map(|q| to_bits(q[k] as i64, 16)).collect();
                    s.push(u64::from(k == 0 && view == 0));
                    s.push(u64::from(x == p.w - 1));
                    v.push(s);
                }
            }
        }
    }
    v
}

fn inputs(p: Point, seed: u64) -> Vec<Input> {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = p.w * p.h;
    let cm = p.cost_max as u8;
    let mut costs = |f: &mut dyn FnMut(&mut StdRng, usize) -> u8| -> Vec<Vec<u8>> {
        (0..p.dmax)
            .map(|_| (0..n).map(|k| f(&mut rng, k)).collect())
            .collect()
    };
    let edges = Frame::from_fn(
        p.w,
        p.h,
        |x, y| if x < p.w / 2 { 30 } else { 220 } + ((x + y) % 5) as u8,
    );
    let random_i = Frame::from_fn(p.w, p.h, |x, y| {
        ((x * 131 + y * 71 + (x * y) % 17) % 256) as u8
    });
    let volumes = [
        Volume {
            i: edges,
            costs: costs(&mut |r, _| r.gen_range(0..=cm)),
        },
        Volume {
            i: random_i,
            costs: costs(&mut |r, _| r.gen_range(0..=cm)),
        },
        // flat guidance: var = 0, den = eps N^2 only
        Volume {
            i: Frame::new(p.w, p.h, 200),
            costs: costs(&mut |r, _| r.gen_range(0..=cm)),
        },
        // extreme: costs 0/max checkerboard on a black/white guidance step
        Volume {
            i: Frame::from_fn(p.w, p.h, |x, y| if (x + y) % 3 == 0 { 0 } else { 255 }),
            costs: costs(&mut |_, k| if k % 2 == 0 { cm } else { 0 }),
        },
    ];
    // Frames of `views` volumes: consecutive volumes pair up.
    volumes
        .chunks(p.views)
        .filter(|c| c.len() == p.views)
        .map(|c| c.to_vec())
        .collect()
}

fn check(sim: &Simulator, p: Point, frames: &[Input], opts: &RunOptions, what: &str) -> Result<()> {
    let want = expected(frames, p);
    let run = sim.run(&stimulus(frames, p), want.len(), opts)?;
    let per_row = p.w * p.views;
    let per = per_row * p.h;
    same_stream(&format!("CVF {what}"), &run.outputs, &want, |i, v| {
        let k = i % per;
        let q: Vec<i64> = v[..p.dmax].iter().map(|&x| sign_extend(x, 16)).collect();
        format!(
            "frame {}, view {}, (x {}, y {}): q {:?} sof {} eol {}",
            i / per,
            (k % per_row) / p.w,
            k % p.w,
            k / per_row,
            q,
            v[p.dmax],
            v[p.dmax + 1]
        )
    })
}

fn regression(ctx: &Ctx, p: Point, seed: u64) -> Result<()> {
    let sim = simulator(p, &ctx.build_opts())?;
    let f = inputs(p, seed);
    check(&sim, p, &f, &RunOptions::default(), "streaming")?;
    check(&sim, p, &f, &stalls(seed), "with stalls")
}

fn paper(t: usize) -> Point {
    Point {
        w: 24,
        h: 11,
        dmax: 4,
        win: Window::square(3),
        eps: 1,
        fmt: PAPER_FORMAT,
        cost_max: 85,
        views: 1,
        t,
        mul: Multipliers::Dsp48e1,
    }
}

pub fn paper_shared(ctx: &Ctx) -> Result<()> {
    regression(ctx, paper(2), 1)
}

/// The ECP5's multipliers: every `a` wider than 18 bits is two products.
pub fn paper_mult18(ctx: &Ctx) -> Result<()> {
    let p = Point {
        mul: Multipliers::Mult18x18,
        ..paper(2)
    };
    regression(ctx, p, 7)
}

/// The ECP5's multipliers on 1-way lanes: D takes a beat every cycle, so
/// the C-D spare (`rtl::stall::spare_before_d`) fills and drains under
/// every stall.
pub fn paper_single_mult18(ctx: &Ctx) -> Result<()> {
    let p = Point {
        mul: Multipliers::Mult18x18,
        ..paper(1)
    };
    regression(ctx, p, 19)
}

pub fn paper_single(ctx: &Ctx) -> Result<()> {
    regression(ctx, paper(1), 12)
}

pub fn odd_dmax_r1(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 17,
            h: 8,
            dmax: 3,
            win: Window::square(1),
            eps: 64,
            fmt: GifFormat {
                fa: 8,
                a_bits: 8,
                b_shift: 3,
                b_bits: 9,
            },
            cost_max: 255,
            views: 1,
            t: 2,
            mul: Multipliers::Dsp48e1,
        },
        2,
    )
}

pub fn r4_eps65535(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 16,
            h: 10,
            dmax: 2,
            win: Window::square(4),
            eps: 65535,
            fmt: GifFormat {
                fa: 12,
                a_bits: 16,
                b_shift: 0,
                b_bits: 16,
            },
            cost_max: 255,
            views: 1,
            t: 1,
            mul: Multipliers::Dsp48e1,
        },
        3,
    )
}

pub fn r4_eps1_dual(ctx: &Ctx) -> Result<()> {
    // N = 81, costs to 85: covN needs 27 bits, so it is pre-shifted by 2,
    // while the shift s reaches -1: those pixels take covN saturated instead.
    regression(
        ctx,
        Point {
            w: 18,
            h: 10,
            dmax: 3,
            win: Window::square(4),
            eps: 1,
            fmt: PAPER_FORMAT,
            cost_max: 85,
            views: 1,
            t: 2,
            mul: Multipliers::Dsp48e1,
        },
        6,
    )
}

pub fn wide_views(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 26,
            h: 9,
            dmax: 4,
            win: Window::new(7, 2),
            eps: 16,
            fmt: PAPER_FORMAT,
            cost_max: 100,
            views: 2,
            t: 1,
            mul: Multipliers::Dsp48e1,
        },
        11,
    )
}

fn tall(mul: Multipliers) -> Point {
    Point {
        w: 17,
        h: 14,
        dmax: 3,
        win: Window::new(1, 3),
        eps: 5,
        fmt: PAPER_FORMAT,
        cost_max: 85,
        views: 1,
        t: 2,
        mul,
    }
}

pub fn tall_3x7(ctx: &Ctx) -> Result<()> {
    regression(ctx, tall(Multipliers::Dsp48e1), 5)
}

/// The tall window on the ECP5's multipliers: its p history's ring of
/// 2 ry + 2 slots (one spare) turns over within the frame.
pub fn tall_3x7_mult18(ctx: &Ctx) -> Result<()> {
    regression(ctx, tall(Multipliers::Mult18x18), 5)
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let p = Point {
        w: 16,
        h: 9,
        dmax: 2,
        win: Window::square(2),
        eps: 3,
        fmt: PAPER_FORMAT,
        cost_max: 85,
        views: 1,
        t: 2,
        mul: Multipliers::Dsp48e1,
    };
    let sim = simulator(p, &ctx.build_opts_x())?;
    let f = inputs(p, 4);
    check(
        &sim,
        p,
        &f,
        &RunOptions {
            x_seed: Some(7),
            seed: 7,
            idle: 0.2,
            backpressure: 0.2,
            ..RunOptions::default()
        },
        "random init",
    )
}
