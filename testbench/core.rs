//! Whole-core regressions: the generated core, simulated in Verilator, must
//! give exactly the golden model's disparity for every pixel: synthetic
//! pairs (textured planes at known depths, constant, ramps, random, stripes),
//! frames back to back with no gap, random input gaps with random output
//! backpressure, random initial register values, an odd frame height, and
//! input framing errors (a cut frame is padded with zeros, then the core is
//! back in sync). Small frames keep the suite fast; full-size cores are
//! exercised by `dwt-stereo simulate` / `eval --engine rtl` on real data.

mod common;

use common::*;
use dwt_stereo::config::{CoreConfig, RightMapMode, UpsampleMode};
use dwt_stereo::corerun::{core_spec, emit_core, frame_beats};
use dwt_stereo::model::{run_model, Frame, Rgb};
use dwt_stereo::sim::{build, BuildOptions, RunOptions, Simulator};
use dwt_stereo::synthetic::{self, SplitMix};

fn cfg(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("core{dmax}_{w}x{h}"),
        dmax,
        width: w,
        height: h,
        ..CoreConfig::paper()
    }
}

fn simulator(c: &CoreConfig, opts: &BuildOptions) -> Simulator {
    let d = emit_core(c).unwrap();
    build(&d, &core_spec(), opts).unwrap()
}

type Pair = (Frame<Rgb>, Frame<Rgb>);

fn pairs(w: usize, h: usize) -> Vec<Pair> {
    let syn = synthetic::generate(w, h, 11).unwrap();
    let mut rng = SplitMix(5);
    let mut rand_frame = || {
        Frame::from_fn(w, h, |_, _| {
            [
                rng.below(256) as u8,
                rng.below(256) as u8,
                rng.below(256) as u8,
            ]
        })
    };
    let random = (rand_frame(), rand_frame());
    let ramp = Frame::from_fn(w, h, |x, y| {
        [(x * 4) as u8, (y * 8) as u8, ((x + y) * 2) as u8]
    });
    let ramp_r = Frame::from_fn(w, h, |x, y| {
        [((x + 3) * 4) as u8, (y * 8) as u8, ((x + y + 3) * 2) as u8]
    });
    // vertical stripes shifted by 5 pixels: a known disparity
    let stripes = Frame::from_fn(w, h, |x, _| {
        if (x / 3) % 2 == 0 {
            [250, 20, 20]
        } else {
            [10, 200, 90]
        }
    });
    let stripes_r = Frame::from_fn(w, h, |x, _| {
        if ((x + 5) / 3) % 2 == 0 {
            [250, 20, 20]
        } else {
            [10, 200, 90]
        }
    });
    vec![
        (syn.left, syn.right),
        random,
        (
            Frame::new(w, h, [128, 128, 128]),
            Frame::new(w, h, [128, 128, 128]),
        ),
        (ramp, ramp_r),
        (stripes, stripes_r),
    ]
}

fn expected(c: &CoreConfig, frames: &[Pair]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for (l, r) in frames {
        let d = run_model(c, l, r).unwrap().disparity;
        for (k, &p) in d.data.iter().enumerate() {
            v.push(vec![
                p as u64,
                u64::from(k == 0),
                u64::from(k % d.w == d.w - 1),
            ]);
        }
    }
    v
}

fn check(sim: &Simulator, c: &CoreConfig, frames: &[Pair], opts: &RunOptions, what: &str) -> u64 {
    let input: Vec<Vec<u64>> = frames.iter().flat_map(|(l, r)| frame_beats(l, r)).collect();
    let want = expected(c, frames);
    let run = sim.run(&input, want.len(), opts).unwrap();
    let n = c.width * c.height;
    assert_same_stream(
        &format!("core {} {what}", c.name),
        &run.outputs,
        &want,
        |i, v| {
            let k = i % n;
            format!(
                "frame {}, (x {}, y {}): disparity {} tuser {} tlast {}",
                i / n,
                k % c.width,
                k / c.width,
                v[0],
                v[1],
                v[2]
            )
        },
    );
    run.cycles
}

#[test]
fn core_frames_back_to_back_and_with_stalls() {
    let c = cfg(64, 32, 8);
    let sim = simulator(&c, &build_opts());
    let f = pairs(64, 32);
    let cycles = check(&sim, &c, &f, &RunOptions::default(), "back to back");
    // One pixel per clock in, with one pipeline tail per frame at most.
    let n = (64 * 32 * f.len()) as u64;
    assert!(
        cycles < n + f.len() as u64 * 64 * 24,
        "{cycles} cycles for {n} pixels"
    );
    check(
        &sim,
        &c,
        &f,
        &RunOptions {
            seed: 9,
            idle: 0.25,
            backpressure: 0.3,
            ..RunOptions::default()
        },
        "with stalls",
    );
}

#[test]
fn core_odd_height_and_random_initial_state() {
    let c = cfg(48, 33, 8);
    let opts = BuildOptions {
        x_unique: true,
        ..build_opts()
    };
    let sim = simulator(&c, &opts);
    let f = pairs(48, 33);
    for x_seed in [1u32, 2] {
        check(
            &sim,
            &c,
            &f[..2],
            &RunOptions {
                x_seed: Some(x_seed),
                seed: x_seed as u64,
                idle: 0.1,
                backpressure: 0.1,
                ..RunOptions::default()
            },
            "random init",
        );
    }
}

/// The `best`-style core: right-guided volume through the view multiplexer
/// and edge-aware up-sampling with its grey side channel.
fn right_guided_edge_aware(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("rgea{dmax}_{w}x{h}"),
        upsample: UpsampleMode::EdgeAware,
        right_map: RightMapMode::RightGuided,
        ..cfg(w, h, dmax)
    }
}

#[test]
fn core_right_guided_edge_aware_back_to_back_and_with_stalls() {
    let c = right_guided_edge_aware(64, 32, 8);
    let sim = simulator(&c, &build_opts());
    let f = pairs(64, 32);
    let cycles = check(&sim, &c, &f, &RunOptions::default(), "back to back");
    // Both volumes share the filter: still about one pixel per clock in.
    let n = (64 * 32 * f.len()) as u64;
    assert!(
        cycles < n + f.len() as u64 * 64 * 32,
        "{cycles} cycles for {n} pixels"
    );
    check(
        &sim,
        &c,
        &f,
        &RunOptions {
            seed: 4,
            idle: 0.25,
            backpressure: 0.35,
            ..RunOptions::default()
        },
        "with stalls",
    );
}

#[test]
fn core_right_guided_edge_aware_odd_height_and_random_initial_state() {
    let c = right_guided_edge_aware(48, 33, 8);
    let opts = BuildOptions {
        x_unique: true,
        ..build_opts()
    };
    let sim = simulator(&c, &opts);
    let f = pairs(48, 33);
    for x_seed in [3u32, 4] {
        check(
            &sim,
            &c,
            &f[..2],
            &RunOptions {
                x_seed: Some(x_seed),
                seed: x_seed as u64,
                idle: 0.1,
                backpressure: 0.2,
                ..RunOptions::default()
            },
            "random init",
        );
    }
}

#[test]
fn core_resynchronises_after_a_cut_frame() {
    let c = cfg(64, 32, 8);
    let sim = simulator(&c, &build_opts());
    let f = pairs(64, 32);
    let (w, h) = (64, 32);
    // Frame 0 is cut after 40% of its pixels; the core pads it with zeros.
    let cut = w * h * 2 / 5;
    let mut input: Vec<Vec<u64>> = frame_beats(&f[0].0, &f[0].1)[..cut].to_vec();
    input.extend(frame_beats(&f[1].0, &f[1].1));
    let pad = |img: &Frame<Rgb>| {
        Frame::from_fn(w, h, |x, y| {
            if y * w + x < cut {
                img.get(x, y)
            } else {
                [0, 0, 0]
            }
        })
    };
    let padded = (pad(&f[0].0), pad(&f[0].1));
    let want = expected(&c, &[padded, f[1].clone()]);
    let run = sim.run(&input, want.len(), &RunOptions::default()).unwrap();
    assert_same_stream("core after a cut frame", &run.outputs, &want, |i, v| {
        format!(
            "output #{i}: disparity {} tuser {} tlast {}",
            v[0], v[1], v[2]
        )
    });
}

#[test]
fn core_is_lint_clean_deterministic_and_deduplicated() {
    let c = cfg(1280, 720, 64);
    let a = emit_core(&c).unwrap();
    assert_lint_clean(&a);
    assert_eq!(a.concatenated(), emit_core(&c).unwrap().concatenated());
    // 64 GIFUs: one definition each of the per-disparity units.
    let coef = a
        .modules()
        .iter()
        .filter(|m| m.instances == 64 && m.name.ends_with("_coef"))
        .count();
    assert_eq!(
        coef,
        1,
        "{:?}",
        a.modules().iter().map(|m| &m.name).collect::<Vec<_>>()
    );
    assert!(a.modules().len() < 120, "{} modules", a.modules().len());
}
