//! Non-square guided-filter windows ((2rx+1) x (2ry+1), `radius_x` !=
//! `radius`), in Verilator against the golden model, output by output: the
//! box filter and its delay line at several (rx, ry) with random input gaps
//! and output backpressure, the cost-volume filter at the tuned 15 x 5
//! window, and a whole core with radius 2, radius_x 7.

mod common;

use common::*;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::corerun::{mismatches, simulate, SimOptions};
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::boxfilter::{box_sum, Window};
use dwt_stereo::model::frame::Frame;
use dwt_stereo::model::gifu::gifu;
use dwt_stereo::model::guidance::guidance_stats;
use dwt_stereo::model::{run_model, Rgb};
use dwt_stereo::rtl::{BoxFilter, CostVolumeFilter};
use dwt_stereo::sim::{build, Channel, Reset, RunOptions, Simulator, StreamSpec};
use dwt_stereo::synthetic::{self, SplitMix};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Width of the box filter's emitted sums (values are sign-extended to it).
const B: usize = 24;

fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}

fn handshake_spec(ins: &[&str], outs: &[&str]) -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", ins),
        output: Channel::handshake("out_valid", "out_ready", outs),
    }
}

// ---- box filter -------------------------------------------------------------

fn emit_box(w: usize, h: usize, win: Window, delay: bool) -> Design {
    let mut b = if delay {
        BoxFilter::<B>::delay(w, h, win)
    } else {
        BoxFilter::<B>::new(w, h, win)
    }
    .unwrap();
    let top = if delay { "box_delay" } else { "box_filter" };
    emit(&mut b, top, &format!("{top}, W={w} H={h} {win}, {B} bits")).unwrap()
}

fn box_simulator(w: usize, h: usize, win: Window, delay: bool) -> Simulator {
    let spec = handshake_spec(&["in_data", "in_sof"], &["out_data", "out_sof", "out_eol"]);
    build(&emit_box(w, h, win, delay), &spec, &build_opts()).unwrap()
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

/// Runs `frames` through the box filter (or its delay line) with stalls and
/// compares every output with `box_sum` over `win` (or the input itself).
fn box_regression(w: usize, h: usize, win: Window, delay: bool, seed: u64) {
    let sim = box_simulator(w, h, win, delay);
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
        let run = sim.run(&stimulus, want.len(), &opts).unwrap();
        let what = format!(
            "box{} {w}x{h} {win}, idle {}",
            if delay { " delay" } else { "" },
            opts.idle
        );
        assert_same_stream(&what, &run.outputs, &want, |i, v| {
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
        });
    }
}

#[test]
fn box_wide_15x5() {
    box_regression(40, 13, Window::new(7, 2), false, 1);
    // Narrower than the window: every row sum replicates both end columns.
    box_regression(9, 4, Window::new(7, 2), false, 2);
}

#[test]
fn box_wide_7x3() {
    box_regression(23, 9, Window::new(3, 1), false, 3);
    box_regression(5, 2, Window::new(3, 1), false, 4);
}

#[test]
fn box_tall_3x7() {
    box_regression(17, 14, Window::new(1, 3), false, 5);
    box_regression(6, 5, Window::new(1, 3), false, 6);
}

#[test]
fn box_delay_line_has_the_non_square_lag() {
    box_regression(24, 9, Window::new(7, 2), true, 7);
    box_regression(13, 10, Window::new(1, 3), true, 8);
}

#[test]
fn box_non_square_is_lint_clean() {
    assert_lint_clean(&emit_box(1280, 360, Window::new(7, 2), false));
    assert_lint_clean(&emit_box(1280, 360, Window::new(7, 2), true));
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

fn cvf_simulator(p: CvfPoint) -> Simulator {
    let mut b = CostVolumeFilter::new(p.w, p.h, p.dmax, p.win, p.eps, p.fa).unwrap();
    let d = emit(
        &mut b,
        "cost_volume_filter",
        &format!(
            "cost-volume filter, W={} H2={} dmax={} {} eps={} FA={}",
            p.w, p.h, p.dmax, p.win, p.eps, p.fa
        ),
    )
    .unwrap();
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
        assert!(d.ports().iter().any(|q| q.name == *name), "no port {name}");
    }
    build(&d, &handshake_spec(&ins, &outs), &build_opts()).unwrap()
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

fn cvf_regression(p: CvfPoint, seed: u64) {
    let sim = cvf_simulator(p);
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
                gifu(&g, c, p.win, p.fa, &mut q);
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
        let run = sim.run(&stimulus, want.len(), &opts).unwrap();
        let what = format!("CVF {} idle {}", p.win, opts.idle);
        assert_same_stream(&what, &run.outputs, &want, |i, v| {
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
}

#[test]
fn cvf_wide_15x5() {
    cvf_regression(
        CvfPoint {
            w: 26,
            h: 9,
            dmax: 4,
            win: Window::new(7, 2),
            eps: 16,
            fa: 10,
        },
        11,
    );
}

#[test]
fn cvf_refuses_windows_past_its_widths() {
    // 15 x 7 = 105 > 81; 9 x 9 = 81 and 15 x 5 = 75 are built.
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(7, 3), 1, 10).is_err());
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(4, 4), 1, 10).is_ok());
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(7, 2), 1, 10).is_ok());
}

// ---- whole core -------------------------------------------------------------

/// The tuned window and constants (issue #6) on the RTL's up-sampler and
/// right map, at a size that keeps the Verilator build small.
fn wide_core(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("wide{dmax}_{w}x{h}"),
        dmax,
        radius: 2,
        radius_x: Some(7),
        eps: 16,
        tc: 12,
        tg: 1,
        alpha_grad_shift: 5,
        width: w,
        height: h,
        ..CoreConfig::paper()
    }
}

fn core_check(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
    opts: SimOptions,
    what: &str,
) {
    let want = run_model(cfg, left, right).unwrap().disparity;
    let run = simulate(
        cfg,
        left,
        right,
        &SimOptions {
            cache_dir: Some(cache_dir()),
            ..opts
        },
    )
    .unwrap();
    assert_eq!(run.flag_errors, 0, "{what}: tuser/tlast misplaced");
    for (f, got) in run.frames.iter().enumerate() {
        let bad = mismatches(got, &want);
        if let Some(&k) = bad.first() {
            panic!(
                "{what}, frame {f}: {} pixels differ; first at (x {}, y {}): RTL {} model {}",
                bad.len(),
                k % want.w,
                k / want.w,
                got.data[k],
                want.data[k]
            );
        }
    }
}

#[test]
fn core_with_a_15x5_window_equals_the_model() {
    let (w, h) = (64, 32);
    let cfg = wide_core(w, h, 8);
    assert_eq!(cfg.window_area(), 75);
    cfg.validate_for_rtl().unwrap();
    let syn = synthetic::generate(w, h, 11).unwrap();
    core_check(
        &cfg,
        &syn.left,
        &syn.right,
        SimOptions {
            frames: 2,
            ..Default::default()
        },
        "synthetic planes, back to back",
    );
    let mut rng = SplitMix(5);
    let mut noise = || {
        Frame::from_fn(w, h, |_, _| {
            [
                rng.below(256) as u8,
                rng.below(256) as u8,
                rng.below(256) as u8,
            ]
        })
    };
    let (l, r) = (noise(), noise());
    core_check(
        &cfg,
        &l,
        &r,
        SimOptions {
            frames: 2,
            run: RunOptions {
                seed: 9,
                idle: 0.25,
                backpressure: 0.3,
                ..RunOptions::default()
            },
            ..Default::default()
        },
        "random, with stalls",
    );
}
