//! Whole-core regressions: every case streams frames through the Verilated
//! core and requires every pixel to equal the golden model.
//!
//! - [`CASES`]: stream-level cases on small cores (five kinds of pairs back
//!   to back and with stalls, an odd height with random initial registers,
//!   a frame cut short by an early `tuser`, the same for the right-guided +
//!   edge-aware core), and a core with a non-square 15 x 5 guided-filter
//!   window through `corerun::simulate`.
//! - [`synthetic_cases`]: frame-level cases through `corerun::simulate`
//!   (as `simulate --check` runs them), no data needed.
//! - [`data_cases`]: the four Middlebury pairs at the dmax their ndisp needs,
//!   uncropped.

use super::check::{ensure, same_stream};
use super::Ctx;
use crate::app::corerun::{core_spec, emit_core, frame_beats, simulate, CoreRun, SimOptions};
use crate::app::eval::{Scene, SCENES};
use crate::app::synthetic::{self, SplitMix};
use crate::config::CoreConfig;
use crate::model::{run_model, Frame, Rgb};
use crate::sim::{build, BuildOptions, RunOptions, Simulator};
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;
use std::time::Instant;

pub struct Case {
    pub name: String,
    pub cfg: CoreConfig,
    pub left: Frame<Rgb>,
    pub right: Frame<Rgb>,
    pub opts: SimOptions,
}

/// The result of one case (block or core).
pub struct Outcome {
    pub name: String,
    pub passed: bool,
    /// Why it failed, or a summary of a passing run (may be empty).
    pub detail: String,
    pub seconds: f64,
}

fn small(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("regress{dmax}_{w}x{h}"),
        dmax,
        width: w,
        height: h,
        ..CoreConfig::paper()
    }
}

/// Synthetic cases (no data needed).
pub fn synthetic_cases() -> Vec<Case> {
    let mut v = vec![];
    let syn = synthetic::generate(96, 48, 21).expect("valid size");
    let mut rng = SplitMix(77);
    let mut noise = || {
        Frame::from_fn(96, 48, |_, _| {
            [
                rng.below(256) as u8,
                rng.below(256) as u8,
                rng.below(256) as u8,
            ]
        })
    };
    let (nl, nr) = (noise(), noise());
    let stalls = RunOptions {
        seed: 5,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    };
    v.push(Case {
        name: "core: synthetic planes 96x48 dmax 16, 2 frames back to back".into(),
        cfg: small(96, 48, 16),
        left: syn.left.clone(),
        right: syn.right.clone(),
        opts: SimOptions {
            frames: 2,
            ..Default::default()
        },
    });
    v.push(Case {
        name: "core: random 96x48 dmax 16, input gaps + output backpressure".into(),
        cfg: small(96, 48, 16),
        left: nl,
        right: nr,
        opts: SimOptions {
            frames: 2,
            run: stalls,
            ..Default::default()
        },
    });
    let syn64 = synthetic::generate(128, 32, 8).expect("valid size");
    v.push(Case {
        name: "core: synthetic planes 128x32 dmax 64 (a reduced frame at core-64's dmax)".into(),
        cfg: small(128, 32, 64),
        left: syn64.left,
        right: syn64.right,
        opts: SimOptions {
            frames: 2,
            run: RunOptions {
                seed: 6,
                idle: 0.1,
                backpressure: 0.2,
                ..RunOptions::default()
            },
            ..Default::default()
        },
    });
    let syn_odd = synthetic::generate(64, 33, 3).expect("valid size");
    v.push(Case {
        name: "core: synthetic 64x33 (odd height) dmax 8, random initial registers".into(),
        cfg: small(64, 33, 8),
        left: syn_odd.left,
        right: syn_odd.right,
        opts: SimOptions {
            frames: 1,
            x_unique: true,
            run: RunOptions {
                x_seed: Some(9),
                ..RunOptions::default()
            },
            ..Default::default()
        },
    });
    v
}

/// The Middlebury pairs at their ndisp (16, 20, 60, 60), uncropped.
pub fn data_cases(dir: &Path) -> Result<Vec<Case>, crate::app::imageio::ImageError> {
    let mut v = vec![];
    for info in SCENES {
        let s = Scene::load(dir, info)?;
        v.push(Case {
            name: format!(
                "core: middlebury {} {}x{} dmax {}",
                info.name, s.left.w, s.left.h, info.ndisp
            ),
            // The paper preset at the scene's ndisp: the same core (and cached
            // Verilator build) as `eval --engine rtl`.
            cfg: CoreConfig {
                dmax: info.ndisp,
                ..CoreConfig::paper()
            },
            left: s.left,
            right: s.right,
            opts: SimOptions {
                frames: 1,
                ..Default::default()
            },
        });
    }
    Ok(v)
}

/// Simulates `cfg` on one pair (`opts.frames` times back to back) and
/// requires every output pixel, and every output's tuser/tlast, to equal
/// the golden model's; the error names the first differing pixel.
fn simulated_equals_model(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
    opts: &SimOptions,
) -> Result<CoreRun> {
    let want = run_model(cfg, left, right)
        .map_err(|e| anyhow!("model: {e}"))?
        .disparity;
    let run = simulate(cfg, left, right, opts).map_err(|e| anyhow!("simulation: {e}"))?;
    if run.flag_errors > 0 {
        bail!("{} output beats had wrong tuser/tlast", run.flag_errors);
    }
    for (f, got) in run.frames.iter().enumerate() {
        let diffs = crate::app::corerun::mismatches(got, &want);
        if let Some(&k) = diffs.first() {
            let n = diffs.len();
            bail!(
                "frame {f}: {n} pixels differ; first at (x {}, y {}): rtl {} model {}",
                k % want.w,
                k / want.w,
                got.data[k],
                want.data[k]
            );
        }
    }
    Ok(run)
}

/// Run one case: simulate, compare with the model, never panic. The build
/// is cached in `ctx.cache_dir` unless the case names its own directory.
pub fn run_case(c: &Case, ctx: &Ctx) -> Outcome {
    let t = Instant::now();
    let mut opts = c.opts.clone();
    if opts.cache_dir.is_none() {
        opts.cache_dir = Some(ctx.cache_dir.clone());
    }
    let cfg = c.cfg.with_size(c.left.w, c.left.h);
    let (passed, detail) = match simulated_equals_model(&cfg, &c.left, &c.right, &opts) {
        Ok(run) => (
            true,
            format!("{} cycles for {} frame(s)", run.cycles, run.frames.len()),
        ),
        Err(e) => (false, format!("{e:#}")),
    };
    Outcome {
        name: c.name.clone(),
        passed,
        detail,
        seconds: t.elapsed().as_secs_f64(),
    }
}

// ------------------------------------------------ stream-level core cases --

cases! {
    back_to_back_and_stalls => "core: 64x32 dmax 8, 5 pairs back to back and with stalls",
    odd_height_random_init => "core: 48x33 dmax 8 (odd height), random initial registers",
    cut_frame_resync => "core: 64x32 dmax 8, resync after a cut frame",
    right_guided_edge_aware_stalls => "core: preset best (right-guided, edge-aware, 15x5) 64x32 dmax 8, back to back and with stalls",
    right_guided_edge_aware_random_init => "core: preset best (right-guided, edge-aware, 15x5) 48x33 dmax 8 (odd height), random initial registers",
    window_15x5 => "core: 15x5 window (radius 2, radius_x 7) 64x32 dmax 8, synthetic back to back and random with stalls",
}

pub(super) fn stream_cfg(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("core{dmax}_{w}x{h}"),
        dmax,
        width: w,
        height: h,
        ..CoreConfig::paper()
    }
}

pub(super) fn core_simulator(c: &CoreConfig, opts: &BuildOptions) -> Result<Simulator> {
    let d = emit_core(c)?;
    build(&d, &core_spec(), opts).with_context(|| format!("building core {}", c.name))
}

pub(super) type Pair = (Frame<Rgb>, Frame<Rgb>);

/// Synthetic planes, random, constant, ramps and shifted stripes.
pub(super) fn pairs(w: usize, h: usize) -> Result<Vec<Pair>> {
    let syn = synthetic::generate(w, h, 11)?;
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
    Ok(vec![
        (syn.left, syn.right),
        random,
        (
            Frame::new(w, h, [128, 128, 128]),
            Frame::new(w, h, [128, 128, 128]),
        ),
        (ramp, ramp_r),
        (stripes, stripes_r),
    ])
}

pub(super) fn expected(c: &CoreConfig, frames: &[Pair]) -> Result<Vec<Vec<u64>>> {
    let mut v = vec![];
    for (l, r) in frames {
        let d = run_model(c, l, r)?.disparity;
        for (k, &p) in d.data.iter().enumerate() {
            v.push(vec![
                p as u64,
                u64::from(k == 0),
                u64::from(k % d.w == d.w - 1),
            ]);
        }
    }
    Ok(v)
}

fn check(
    sim: &Simulator,
    c: &CoreConfig,
    frames: &[Pair],
    opts: &RunOptions,
    what: &str,
) -> Result<u64> {
    let input: Vec<Vec<u64>> = frames.iter().flat_map(|(l, r)| frame_beats(l, r)).collect();
    let want = expected(c, frames)?;
    let run = sim.run(&input, want.len(), opts)?;
    let n = c.width * c.height;
    same_stream(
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
    )?;
    Ok(run.cycles)
}

/// Five pairs back to back (about one pixel per clock: at most `slack_rows`
/// rows of pipeline tail per frame), then again with random input gaps and
/// output backpressure.
fn stream_and_stalls(ctx: &Ctx, c: &CoreConfig, slack_rows: u64, stalls: RunOptions) -> Result<()> {
    let sim = core_simulator(c, &ctx.build_opts())?;
    let f = pairs(c.width, c.height)?;
    let cycles = check(&sim, c, &f, &RunOptions::default(), "back to back")?;
    let n = (c.width * c.height * f.len()) as u64;
    let limit = n + f.len() as u64 * c.width as u64 * slack_rows;
    ensure(cycles < limit, || format!("{cycles} cycles for {n} pixels"))?;
    check(&sim, c, &f, &stalls, "with stalls")?;
    Ok(())
}

/// Two pairs from random initial registers (one run per seed), with light stalls.
fn random_init(ctx: &Ctx, c: &CoreConfig, seeds: [u32; 2], backpressure: f64) -> Result<()> {
    let sim = core_simulator(c, &ctx.build_opts_x())?;
    let f = pairs(c.width, c.height)?;
    for x_seed in seeds {
        check(
            &sim,
            c,
            &f[..2],
            &RunOptions {
                x_seed: Some(x_seed),
                seed: x_seed as u64,
                idle: 0.1,
                backpressure,
                ..RunOptions::default()
            },
            "random init",
        )?;
    }
    Ok(())
}

pub fn back_to_back_and_stalls(ctx: &Ctx) -> Result<()> {
    let stalls = RunOptions {
        seed: 9,
        idle: 0.25,
        backpressure: 0.3,
        ..RunOptions::default()
    };
    stream_and_stalls(ctx, &stream_cfg(64, 32, 8), 24, stalls)
}

pub fn odd_height_random_init(ctx: &Ctx) -> Result<()> {
    random_init(ctx, &stream_cfg(48, 33, 8), [1, 2], 0.1)
}

pub fn cut_frame_resync(ctx: &Ctx) -> Result<()> {
    let c = stream_cfg(64, 32, 8);
    let sim = core_simulator(&c, &ctx.build_opts())?;
    let f = pairs(64, 32)?;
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
    let want = expected(&c, &[padded, f[1].clone()])?;
    let run = sim.run(&input, want.len(), &RunOptions::default())?;
    same_stream("core after a cut frame", &run.outputs, &want, |i, v| {
        format!(
            "output #{i}: disparity {} tuser {} tlast {}",
            v[0], v[1], v[2]
        )
    })
}

/// Preset `best` at a small size: right-guided volume through the view
/// multiplexer, edge-aware up-sampling with its grey side channel, the 15x5
/// window and best's constants.
pub(super) fn right_guided_edge_aware(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("best{dmax}_{w}x{h}"),
        dmax,
        width: w,
        height: h,
        ..CoreConfig::best()
    }
}

pub fn right_guided_edge_aware_stalls(ctx: &Ctx) -> Result<()> {
    // Both volumes share the filter: still about one pixel per clock in.
    let stalls = RunOptions {
        seed: 4,
        idle: 0.25,
        backpressure: 0.35,
        ..RunOptions::default()
    };
    stream_and_stalls(ctx, &right_guided_edge_aware(64, 32, 8), 32, stalls)
}

pub fn right_guided_edge_aware_random_init(ctx: &Ctx) -> Result<()> {
    random_init(ctx, &right_guided_edge_aware(48, 33, 8), [3, 4], 0.2)
}

/// The tuned window and constants of `best` on the RTL's up-sampler and
/// right map, at a size that keeps the Verilator build small.
fn wide_window_core(w: usize, h: usize, dmax: usize) -> CoreConfig {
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

pub fn window_15x5(ctx: &Ctx) -> Result<()> {
    let (w, h) = (64, 32);
    let cfg = wide_window_core(w, h, 8);
    ensure(cfg.window_area() == 75, || {
        format!("window area {}, not 15 x 5", cfg.window_area())
    })?;
    cfg.validate_for_rtl()?;
    let cache_dir = Some(ctx.cache_dir.clone());
    let syn = synthetic::generate(w, h, 11)?;
    simulated_equals_model(
        &cfg,
        &syn.left,
        &syn.right,
        &SimOptions {
            frames: 2,
            cache_dir: cache_dir.clone(),
            ..Default::default()
        },
    )
    .context("synthetic planes, back to back")?;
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
    simulated_equals_model(
        &cfg,
        &l,
        &r,
        &SimOptions {
            frames: 2,
            cache_dir,
            run: RunOptions {
                seed: 9,
                idle: 0.25,
                backpressure: 0.3,
                ..RunOptions::default()
            },
            ..Default::default()
        },
    )
    .context("random, with stalls")?;
    Ok(())
}
