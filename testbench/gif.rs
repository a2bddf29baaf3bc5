//! Regression of the cost-volume filter (`rtl::CostVolumeFilter`: shared
//! guidance statistics, one GIFU per disparity) against the golden model
//! (`model::guidance::guidance_stats` + `model::gifu::gifu`), output by output
//! in Verilator: several radii, eps and a_frac_bits, random and structured
//! guidance, random and extreme costs, back-to-back frames, random input gaps
//! and output backpressure, and random initial register values.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::frame::Frame;
use dwt_stereo::model::gifu::gifu;
use dwt_stereo::model::guidance::guidance_stats;
use dwt_stereo::rtl::CostVolumeFilter;
use dwt_stereo::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

#[derive(Clone, Copy)]
struct Point {
    w: usize,
    h: usize,
    dmax: usize,
    r: usize,
    eps: u32,
    fa: u32,
}

fn emit_cvf(p: Point) -> Design {
    let mut b = CostVolumeFilter::new(p.w, p.h, p.dmax, p.r, p.eps, p.fa).unwrap();
    emit(
        &mut b,
        "cost_volume_filter",
        &format!(
            "cost-volume filter, W={} H2={} dmax={} r={} eps={} FA={}",
            p.w, p.h, p.dmax, p.r, p.eps, p.fa
        ),
    )
    .unwrap()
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

fn simulator(p: Point, opts: &BuildOptions) -> Simulator {
    let d = emit_cvf(p);
    let s = spec(&d);
    assert_eq!(s.input.fields.len(), p.dmax + 2, "{:?}", s.input.fields);
    build(&d, &s, opts).unwrap()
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
                gifu(&g, c, p.r, p.fa, &mut q);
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

fn check(sim: &Simulator, p: Point, frames: &[Input], opts: &RunOptions, what: &str) {
    let want = expected(frames, p);
    let run = sim.run(&stimulus(frames), want.len(), opts).unwrap();
    let per = p.w * p.h;
    assert_same_stream(&format!("CVF {what}"), &run.outputs, &want, |i, v| {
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
    });
}

fn regression(p: Point, seed: u64) {
    let sim = simulator(p, &build_opts());
    let f = inputs(p, seed);
    check(&sim, p, &f, &RunOptions::default(), "streaming");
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
    );
}

#[test]
fn cvf_paper_point() {
    regression(
        Point {
            w: 24,
            h: 11,
            dmax: 4,
            r: 3,
            eps: 1,
            fa: 10,
        },
        1,
    );
}

#[test]
fn cvf_other_radii_eps_and_fraction_bits() {
    regression(
        Point {
            w: 17,
            h: 8,
            dmax: 3,
            r: 1,
            eps: 64,
            fa: 8,
        },
        2,
    );
    regression(
        Point {
            w: 12,
            h: 10,
            dmax: 2,
            r: 4,
            eps: 65535,
            fa: 12,
        },
        3,
    );
}

#[test]
fn cvf_random_initial_state() {
    let p = Point {
        w: 16,
        h: 9,
        dmax: 2,
        r: 2,
        eps: 3,
        fa: 10,
    };
    let opts = BuildOptions {
        x_unique: true,
        ..build_opts()
    };
    let sim = simulator(p, &opts);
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
    );
}

#[test]
fn cvf_is_lint_clean_and_shares_one_gifu_definition() {
    let d = emit_cvf(Point {
        w: 64,
        h: 16,
        dmax: 16,
        r: 3,
        eps: 1,
        fa: 10,
    });
    assert_lint_clean(&d);
    let coef = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("a * b") && m.name.contains("mul"))
        .count();
    assert!(coef <= 8, "multiplier definitions: {coef}");
    for m in d.modules() {
        assert!(m.instances >= 1);
    }
    let per_d = d
        .modules()
        .iter()
        .filter(|m| m.instances >= 16)
        .map(|m| m.name.clone())
        .collect::<Vec<_>>();
    assert!(!per_d.is_empty(), "no module shared by the 16 disparities");
}
