//! Regression of the cost-volume filter (`rtl::CostVolumeFilter`: shared
//! guidance statistics, one GIFU per disparity) against the golden model
//! (`model::guidance::guidance_stats` + `model::gifu::gifu`), output by output
//! in Verilator: several radii, eps and a_frac_bits, random and structured
//! guidance, random and extreme costs, back-to-back frames, random input gaps
//! and output backpressure, and random initial register values.

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::hdl::{emit, Design};
use crate::model::frame::Frame;
use crate::model::gifu::{gifu, GifFormat};
use crate::model::guidance::guidance_stats;
use crate::regress::check::{ensure, same_stream, sign_extend, to_bits};
use crate::regress::Ctx;
use crate::rtl::CostVolumeFilter;
use crate::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};

cases! {
    paper_point => "gif: cost-volume filter 24x11 dmax 4 r=3 eps=1 FA=10, streaming and stalls",
    r1_eps64_fa8 => "gif: cost-volume filter 17x8 dmax 3 r=1 eps=64 FA=8",
    r4_eps65535_fa12 => "gif: cost-volume filter 12x10 dmax 2 r=4 eps=65535 FA=12",
    random_init => "gif: cost-volume filter 16x9 random initial values",
}

/// One parameter point of the filter.
#[derive(Clone, Copy, Debug)]
pub struct Point {
    pub w: usize,
    pub h: usize,
    pub dmax: usize,
    pub r: usize,
    pub eps: u32,
    pub fa: u32,
}

pub fn emit_cvf(p: Point) -> Result<Design> {
    let mut b = CostVolumeFilter::new(p.w, p.h, p.dmax, p.r, p.eps, p.fa)?;
    Ok(emit(
        &mut b,
        "cost_volume_filter",
        &format!(
            "cost-volume filter, W={} H2={} dmax={} r={} eps={} FA={}",
            p.w, p.h, p.dmax, p.r, p.eps, p.fa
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

/// One frame: guidance grey and dmax cost slices.
#[derive(Clone)]
struct Input {
    i: Frame<u8>,
    costs: Vec<Vec<u8>>,
}

fn stimulus(frames: &[Input]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for k in 0..f.i.data.len() {
            let mut s = vec![f.i.data[k] as u64];
            s.extend(f.costs.iter().map(|c| c[k] as u64));
            s.push(u64::from(k == 0));
            v.push(s);
        }
    }
    v
}

fn expected(frames: &[Input], p: Point) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let g = guidance_stats(&f.i, p.r, p.eps);
        let qs: Vec<Vec<i16>> = f
            .costs
            .iter()
            .map(|c| {
                let mut q = Vec::new();
                gifu(&g, c, p.r, GifFormat::exact(p.fa), &mut q);
                q
            })
            .collect();
        for k in 0..f.i.data.len() {
            let mut s: Vec<u64> = qs.iter().map(|q| to_bits(q[k] as i64, 16)).collect();
            s.push(u64::from(k == 0));
            s.push(u64::from(k % p.w == p.w - 1));
            v.push(s);
        }
    }
    v
}

fn inputs(p: Point, seed: u64) -> Vec<Input> {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = p.w * p.h;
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
    vec![
        Input {
            i: edges.clone(),
            costs: costs(&mut |r, _| r.gen_range(0..86)),
        },
        Input {
            i: random_i,
            costs: costs(&mut |r, _| r.gen_range(0..=255)),
        },
        // flat guidance: var = 0, den = eps N^2 only
        Input {
            i: Frame::new(p.w, p.h, 200),
            costs: costs(&mut |r, _| r.gen_range(0..86)),
        },
        // extreme: costs 0/255 checkerboard on a black/white guidance step
        Input {
            i: Frame::from_fn(p.w, p.h, |x, _| if x % 3 == 0 { 0 } else { 255 }),
            costs: costs(&mut |_, k| if k % 2 == 0 { 255 } else { 0 }),
        },
    ]
}

fn check(sim: &Simulator, p: Point, frames: &[Input], opts: &RunOptions, what: &str) -> Result<()> {
    let want = expected(frames, p);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    let per = p.w * p.h;
    same_stream(&format!("CVF {what}"), &run.outputs, &want, |i, v| {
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
    })
}

fn regression(ctx: &Ctx, p: Point, seed: u64) -> Result<()> {
    let sim = simulator(p, &ctx.build_opts())?;
    let f = inputs(p, seed);
    check(&sim, p, &f, &RunOptions::default(), "streaming")?;
    check(
        &sim,
        p,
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

pub fn paper_point(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 24,
            h: 11,
            dmax: 4,
            r: 3,
            eps: 1,
            fa: 10,
        },
        1,
    )
}

pub fn r1_eps64_fa8(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 17,
            h: 8,
            dmax: 3,
            r: 1,
            eps: 64,
            fa: 8,
        },
        2,
    )
}

pub fn r4_eps65535_fa12(ctx: &Ctx) -> Result<()> {
    regression(
        ctx,
        Point {
            w: 12,
            h: 10,
            dmax: 2,
            r: 4,
            eps: 65535,
            fa: 12,
        },
        3,
    )
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let p = Point {
        w: 16,
        h: 9,
        dmax: 2,
        r: 2,
        eps: 3,
        fa: 10,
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
