//! Regression of the cost-volume unit (CVC) against the golden model
//! (`model::cost::cost_slice`, i.e. `CostParams::cost` per d with cost_max
//! where x < d), output by output, in Verilator: dmax 4, 16, 20 and 64, rows
//! narrower than, equal to and wider than dmax, two sets of cost constants,
//! random (full 9-bit gradient range), extreme and real (synthetic pair)
//! inputs, back-to-back frames, stalls, random initial values.

use anyhow::{bail, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::app::synthetic;
use crate::config::CoreConfig;
use crate::hdl::{emit, Design};
use crate::model::cost::{cost_slice, CostParams, ViewSamples};
use crate::model::dwt::dwt_vertical;
use crate::model::frame::{Frame, Rgb};
use crate::model::grey::{gradient_x, grey_frame};
use crate::regress::check::{ensure, same_stream, stalls};
use crate::regress::Ctx;
use crate::rtl::pixel::pack;
use crate::rtl::{cost_vector_bits, Cvc, GreyGradSample};
use crate::sim::{build, Channel, Reset, RunOptions, Simulator, StreamSpec};

cases! {
    dmax4_w3 => "cvc: dmax 4, W=3 (narrower than dmax), streaming and stalls",
    dmax4_w4 => "cvc: dmax 4, W=4, streaming and stalls",
    dmax16_w16 => "cvc: dmax 16, W=16, streaming and stalls",
    dmax16_w50 => "cvc: dmax 16, W=50, streaming and stalls",
    dmax20_w20 => "cvc: dmax 20 (not a power of two), W=20",
    dmax20_w45_other_params => "cvc: dmax 20, W=45, other cost constants",
    dmax64_w64 => "cvc: dmax 64, W=64, streaming and stalls",
    dmax64_w1280 => "cvc: dmax 64, W=1280 with stalls",
    random_init => "cvc: random initial values (3 seeds)",
    resync => "cvc: resync after a cut frame",
}

pub fn spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", &["in_data", "in_sof"]),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_guide", "out_sof", "out_eol"],
        ),
    }
}

pub fn paper() -> CostParams {
    CostParams::from_config(&CoreConfig::paper())
}

/// Other constants: both shifts non-zero, larger thresholds (max 200).
pub fn other_params() -> CostParams {
    let mut c = CoreConfig::paper();
    c.tc = 20;
    c.tg = 10;
    c.alpha_color_shift = 1;
    c.alpha_grad_shift = 2;
    CostParams::from_config(&c)
}

/// The CVC at a dmax with a test instance (4, 8, 16, 20, 64).
pub fn emit_cvc(w: usize, dmax: usize, p: &CostParams) -> Result<Design> {
    let header = format!("CVC, W={w} dmax={dmax} params {p:?}");
    macro_rules! go {
        ($($d:literal),*) => {
            match dmax {
                $($d => emit(
                    &mut Cvc::<{ cost_vector_bits($d) }>::new(w, dmax, p)?,
                    "cvc",
                    &header,
                )?,)*
                _ => bail!("no test instance for dmax {dmax}"),
            }
        };
    }
    Ok(go!(4, 8, 16, 20, 64))
}

/// One build per parameter point, with `x_unique` so that the same binary
/// also runs the random-initial-value checks (without `x_seed` registers
/// start at zero, as in a plain build).
fn simulator(ctx: &Ctx, w: usize, dmax: usize, p: &CostParams) -> Result<Simulator> {
    Ok(build(&emit_cvc(w, dmax, p)?, &spec(), &ctx.build_opts_x())?)
}

/// What the CVC sees per pixel (the grey + gradient block's output).
#[derive(Clone)]
struct Input {
    left: Frame<Rgb>,
    right: Frame<Rgb>,
    grey_l: Frame<u8>,
    grey_r: Frame<u8>,
    grad_l: Frame<i16>,
    grad_r: Frame<i16>,
}

impl Input {
    fn w(&self) -> usize {
        self.left.w
    }
    fn h(&self) -> usize {
        self.left.h
    }
}

fn from_views(left: Frame<Rgb>, right: Frame<Rgb>) -> Input {
    let (gl, gr) = (grey_frame(&left), grey_frame(&right));
    Input {
        grad_l: gradient_x(&gl),
        grad_r: gradient_x(&gr),
        grey_l: gl,
        grey_r: gr,
        left,
        right,
    }
}

/// Independent random values in every field, gradients over the whole
/// 9-bit range (-256..=255), so every CCU path is exercised.
fn random_input(w: usize, h: usize, rng: &mut StdRng) -> Input {
    let mut rgb = || Frame::from_fn(w, h, |_, _| [rng.gen(), rng.gen(), rng.gen()]);
    let (left, right) = (rgb(), rgb());
    let mut g8 = || Frame::from_fn(w, h, |_, _| rng.gen::<u8>());
    let (grey_l, grey_r) = (g8(), g8());
    let mut g9 = || Frame::from_fn(w, h, |_, _| rng.gen_range(-256i16..=255));
    let (grad_l, grad_r) = (g9(), g9());
    Input {
        left,
        right,
        grey_l,
        grey_r,
        grad_l,
        grad_r,
    }
}

/// Small differences around the thresholds (costs below and at the caps).
fn near_input(w: usize, h: usize, rng: &mut StdRng) -> Input {
    let left = Frame::from_fn(w, h, |_, _| [rng.gen_range(100..110); 3]);
    let right = Frame::from_fn(w, h, |_, _| {
        [
            rng.gen_range(95..115),
            rng.gen_range(95..115),
            rng.gen_range(95..115),
        ]
    });
    from_views(left, right)
}

/// Flat, saturated and opposite pictures; largest gradient differences.
fn extreme_inputs(w: usize, h: usize) -> Vec<Input> {
    let flat = |v: u8| Frame::new(w, h, [v; 3]);
    let cols = Frame::from_fn(w, h, |x, _| if x % 2 == 0 { [255; 3] } else { [0; 3] });
    let inv = cols.map(|p| [255 - p[0], 255 - p[1], 255 - p[2]]);
    let mut sat = from_views(flat(255), flat(0));
    sat.grad_l = Frame::new(w, h, 255);
    sat.grad_r = Frame::new(w, h, -256);
    vec![
        from_views(flat(0), flat(0)),
        from_views(flat(255), flat(255)),
        from_views(flat(0), flat(255)),
        sat,
        from_views(cols, inv),
    ]
}

/// The half-resolution synthetic pair, cropped to `w x h`.
fn real_input(w: usize, h: usize, seed: u64) -> Result<Input> {
    let s = synthetic::generate(w.max(32), (2 * h).max(32), seed)?;
    let crop = |f: &Frame<Rgb>| {
        let d = dwt_vertical(f);
        Frame::from_fn(w, h, |x, y| d.get(x, y))
    };
    Ok(from_views(crop(&s.left), crop(&s.right)))
}

fn stimulus(frames: &[Input]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for i in 0..f.left.data.len() {
            let w = GreyGradSample::pack(
                pack(f.left.data[i], f.right.data[i]),
                [f.grey_l.data[i], f.grey_r.data[i]],
                [f.grad_l.data[i], f.grad_r.data[i]],
            );
            v.push(vec![w[0], w[1], u64::from(i == 0)]);
        }
    }
    v
}

/// Expected beats: the golden cost slices packed d = 0 lowest, the left
/// grey, sof and eol.
fn expected(frames: &[Input], dmax: usize, p: &CostParams) -> Vec<Vec<u64>> {
    let words = cost_vector_bits(dmax).div_ceil(64);
    let mut v = vec![];
    for f in frames {
        let l = ViewSamples {
            rgb: &f.left,
            grad: &f.grad_l,
        };
        let r = ViewSamples {
            rgb: &f.right,
            grad: &f.grad_r,
        };
        let slices: Vec<Frame<u8>> = (0..dmax).map(|d| cost_slice(p, &l, &r, d, false)).collect();
        for y in 0..f.h() {
            for x in 0..f.w() {
                let mut s = vec![0u64; words];
                for (d, sl) in slices.iter().enumerate() {
                    s[d / 8] |= (sl.get(x, y) as u64) << (8 * (d % 8));
                }
                s.push(f.grey_l.get(x, y) as u64);
                s.push(u64::from(x == 0 && y == 0));
                s.push(u64::from(x + 1 == f.w()));
                v.push(s);
            }
        }
    }
    v
}

fn costs_of(v: &[u64], dmax: usize) -> Vec<u8> {
    (0..dmax)
        .map(|d| (v[d / 8] >> (8 * (d % 8))) as u8)
        .collect()
}

fn check(
    sim: &Simulator,
    dmax: usize,
    p: &CostParams,
    frames: &[Input],
    opts: &RunOptions,
    what: &str,
) -> Result<()> {
    let (w, h) = (frames[0].w(), frames[0].h());
    let want = expected(frames, dmax, p);
    let run = sim.run(&stimulus(frames), want.len(), opts)?;
    let words = cost_vector_bits(dmax).div_ceil(64);
    // On a mismatch, name the first disparity whose cost differs.
    let first_bad = run
        .outputs
        .iter()
        .zip(&want)
        .find(|(g, m)| g != m)
        .and_then(|(g, m)| {
            let (cg, cm) = (costs_of(g, dmax), costs_of(m, dmax));
            (0..dmax).find(|&d| cg[d] != cm[d])
        });
    same_stream(
        &format!("CVC W={w} dmax={dmax} {what} (first differing d: {first_bad:?})"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / (w * h), (i % (w * h)) / w, i % w);
            format!(
                "frame {fr}, row {y}, x {x}: costs {:?} guide {} sof {} eol {}",
                costs_of(v, dmax),
                v[words],
                v[words + 1],
                v[words + 2]
            )
        },
    )?;
    if opts.idle == 0.0 && opts.backpressure == 0.0 {
        let n_in = (w * h * frames.len()) as u64;
        ensure(run.cycles <= n_in + 4 + opts.drain_cycles as u64, || {
            format!("throughput: {} cycles for {n_in} input pixels", run.cycles)
        })?;
    }
    Ok(())
}

/// Random, near-threshold, extreme and real frames back to back, with and
/// without stalls.
fn regression(ctx: &Ctx, w: usize, h: usize, dmax: usize, p: &CostParams, seed: u64) -> Result<()> {
    let sim = simulator(ctx, w, dmax, p)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_inputs(w, h);
    frames.push(random_input(w, h, &mut rng));
    frames.push(near_input(w, h, &mut rng));
    frames.push(real_input(w, h, seed)?);
    frames.push(random_input(w, h, &mut rng));
    check(&sim, dmax, p, &frames, &RunOptions::default(), "streaming")?;
    check(&sim, dmax, p, &frames, &stalls(seed), "with stalls")
}

pub fn dmax4_w3(ctx: &Ctx) -> Result<()> {
    regression(ctx, 3, 3, 4, &paper(), 1)
}

pub fn dmax4_w4(ctx: &Ctx) -> Result<()> {
    regression(ctx, 4, 3, 4, &paper(), 2)
}

pub fn dmax16_w16(ctx: &Ctx) -> Result<()> {
    regression(ctx, 16, 3, 16, &paper(), 4)
}

pub fn dmax16_w50(ctx: &Ctx) -> Result<()> {
    regression(ctx, 50, 3, 16, &paper(), 5)
}

pub fn dmax20_w20(ctx: &Ctx) -> Result<()> {
    regression(ctx, 20, 3, 20, &paper(), 7)
}

pub fn dmax20_w45_other_params(ctx: &Ctx) -> Result<()> {
    regression(ctx, 45, 2, 20, &other_params(), 8)
}

pub fn dmax64_w64(ctx: &Ctx) -> Result<()> {
    regression(ctx, 64, 3, 64, &paper(), 9)
}

pub fn dmax64_w1280(ctx: &Ctx) -> Result<()> {
    let (w, h) = (1280, 2);
    let sim = simulator(ctx, w, 64, &paper())?;
    let mut rng = StdRng::seed_from_u64(10);
    let frames = vec![real_input(w, h, 10)?, random_input(w, h, &mut rng)];
    check(&sim, 64, &paper(), &frames, &stalls(10), "with stalls")
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    // Registers start random: the reset must clear the control state, and
    // the shift register's stale entries must never be matched.
    let (w, h, dmax) = (50, 3, 16);
    let sim = simulator(ctx, w, dmax, &paper())?;
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_input(w, h, &mut rng), real_input(w, h, 11)?];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(
            &sim,
            dmax,
            &paper(),
            &frames,
            &o,
            &format!("x-initial seed {x_seed}"),
        )?;
    }
    Ok(())
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A frame cut mid-row, then a full frame: the cut one's outputs are
    // those of its pixels, and the next frame's first row matches nothing
    // of the cut row.
    let (w, h, dmax) = (50, 3, 16);
    let sim = simulator(ctx, w, dmax, &paper())?;
    let mut rng = StdRng::seed_from_u64(12);
    let part = random_input(w, h, &mut rng);
    let full = random_input(w, h, &mut rng);
    let cut = w + w / 2;
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(cut);
    let mut want = expected(&[part], dmax, &paper())[..cut].to_vec();
    want.extend(expected(std::slice::from_ref(&full), dmax, &paper()));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(12))?;
    same_stream("CVC resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    })
}
