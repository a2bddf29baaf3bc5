//! Regression of the winner-take-all block against the golden model
//! (`model::wta::Wta::offer` for the left map, `offer_diagonal` for the
//! right map), output by output, in Verilator: dmax 2, 4, 16, 20 (not a power
//! of two) and 64, each at W = dmax and a wider row; random volumes over the
//! whole i16 range, heavy ties, saturated values (i16::MIN / i16::MAX),
//! row-end traps (the next row's costs far below the current row's, which
//! the right map must not see), real costs (synthetic pair), back-to-back
//! frames, stalls, sparse input (self-driven row tails), random initial
//! values, resynchronisation, and the rust-hdl model of the kernel.

use anyhow::{bail, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::app::synthetic;
use crate::config::CoreConfig;
use crate::hdl::{emit, Design};
use crate::model::cost::{cost_slice, CostParams, ViewSamples};
use crate::model::dwt::dwt_vertical;
use crate::model::frame::Frame;
use crate::model::grey::{gradient_x, grey_frame};
use crate::model::wta::Wta;
use crate::regress::check::{block_spec, ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::{q_vector_bits, WinnerTakeAll};
use crate::sim::{build, RunOptions, Simulator};

cases! {
    dmax4_w4 => "wta: dmax 4, W=4, streaming, stalls, sparse, random init",
    dmax4_w37 => "wta: dmax 4, W=37",
    dmax2_w2 => "wta: dmax 2 (smallest tree), W=2",
    dmax16_w16 => "wta: dmax 16, W=16",
    dmax16_w50 => "wta: dmax 16, W=50",
    dmax20_w20 => "wta: dmax 20 (not a power of two), W=20",
    dmax20_w45 => "wta: dmax 20, W=45",
    dmax64_w64 => "wta: dmax 64, W=64",
    dmax64_w200 => "wta: dmax 64, W=200",
    resync => "wta: resync after cut frames (2 cut points)",
    rust_hdl_model => "wta: rust-hdl model of the kernel, 6x3 dmax 4",
}

/// The WTA at a dmax with a test instance (2, 4, 8, 16, 20, 64).
pub fn emit_wta(w: usize, dmax: usize) -> Result<Design> {
    let header = format!("WTA, W={w} dmax={dmax}");
    macro_rules! go {
        ($($d:literal),*) => {
            match dmax {
                $($d => emit(
                    &mut WinnerTakeAll::<{ q_vector_bits($d) }>::new(w, dmax)?,
                    "wta",
                    &header,
                )?,)*
                _ => bail!("no test instance for dmax {dmax}"),
            }
        };
    }
    Ok(go!(2, 4, 8, 16, 20, 64))
}

/// One build per parameter point, with `x_unique` so that the same binary
/// also runs the random-initial-value checks (without `x_seed` registers
/// start at zero, as in a plain build).
fn simulator(ctx: &Ctx, w: usize, dmax: usize) -> Result<Simulator> {
    Ok(build(
        &emit_wta(w, dmax)?,
        &block_spec(),
        &ctx.build_opts_x(),
    )?)
}

/// A cost volume: `q[d]` is the `w x h` slice of disparity d.
#[derive(Clone)]
struct Volume {
    w: usize,
    h: usize,
    q: Vec<Vec<i16>>,
}

fn volume(
    w: usize,
    h: usize,
    dmax: usize,
    mut f: impl FnMut(usize, usize, usize) -> i16,
) -> Volume {
    let q = (0..dmax)
        .map(|d| {
            let mut s = Vec::with_capacity(w * h);
            for y in 0..h {
                for x in 0..w {
                    s.push(f(x, y, d));
                }
            }
            s
        })
        .collect();
    Volume { w, h, q }
}

/// Random volumes (full range, heavy ties, saturated mixes), extremes and
/// row-end traps.
fn volumes(w: usize, h: usize, dmax: usize, rng: &mut StdRng) -> Vec<Volume> {
    let mut v = vec![
        volume(w, h, dmax, |_, _, _| rng.gen()),
        volume(w, h, dmax, |_, _, _| rng.gen_range(-2..=2)),
        volume(w, h, dmax, |_, _, _| match rng.gen_range(0..4) {
            0 => i16::MIN,
            1 => i16::MAX,
            2 => i16::MIN + 1,
            _ => rng.gen(),
        }),
        volume(w, h, dmax, |_, _, _| {
            if rng.gen_bool(0.7) {
                i16::MAX
            } else {
                rng.gen_range(i16::MAX - 2..=i16::MAX)
            }
        }),
        volume(w, h, dmax, |_, _, _| 0),
        volume(w, h, dmax, |_, _, _| i16::MAX),
        volume(w, h, dmax, |_, _, _| i16::MIN),
        // the highest d always best: dR at the row end must still pick an
        // unmasked lane
        volume(w, h, dmax, |_, _, d| 1000 - d as i16),
        // odd rows far below even rows: a row's tail must not see the next
        // row's costs (even rows), nor a stale one (odd rows)
        volume(w, h, dmax, |x, y, d| {
            if y % 2 == 1 {
                i16::MIN + (x + d) as i16 % 3
            } else {
                i16::MAX - ((x * 7 + d * 3) % 5) as i16
            }
        }),
    ];
    // one lane clearly best per position, at a random d (incl. the ends)
    let best: Vec<usize> = (0..w * h)
        .map(|_| match rng.gen_range(0..4) {
            0 => 0,
            1 => dmax - 1,
            _ => rng.gen_range(0..dmax),
        })
        .collect();
    v.push(volume(w, h, dmax, |x, y, d| {
        if best[y * w + x] == d {
            -5
        } else {
            rng.gen_range(-4..100)
        }
    }));
    v
}

/// Real costs: the synthetic pair's cost volume (half resolution), as q.
fn real_volume(w: usize, h: usize, dmax: usize, seed: u64) -> Result<Volume> {
    let s = synthetic::generate(w.max(32), (2 * h).max(32), seed)?;
    let crop = |f: &Frame<[u8; 3]>| {
        let d = dwt_vertical(f);
        Frame::from_fn(w, h, |x, y| d.get(x, y))
    };
    let (l, r) = (crop(&s.left), crop(&s.right));
    let (gl, gr) = (gradient_x(&grey_frame(&l)), gradient_x(&grey_frame(&r)));
    let p = CostParams::from_config(&CoreConfig::paper());
    let lv = ViewSamples { rgb: &l, grad: &gl };
    let rv = ViewSamples { rgb: &r, grad: &gr };
    let q = (0..dmax)
        .map(|d| {
            cost_slice(&p, &lv, &rv, d, false)
                .data
                .iter()
                .map(|&c| c as i16 * 100 - 4000)
                .collect()
        })
        .collect();
    Ok(Volume { w, h, q })
}

fn stimulus(vols: &[Volume]) -> Vec<Vec<u64>> {
    let dmax = vols[0].q.len();
    let words = q_vector_bits(dmax).div_ceil(64);
    let mut v = vec![];
    for f in vols {
        for i in 0..f.w * f.h {
            let mut s = vec![0u64; words];
            for d in 0..dmax {
                s[d / 4] |= (f.q[d][i] as u16 as u64) << (16 * (d % 4));
            }
            s.push(u64::from(i == 0));
            v.push(s);
        }
    }
    v
}

/// Expected beats: both golden maps, packed left | right << 8, sof, eol.
fn expected(vols: &[Volume]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in vols {
        let mut same = Wta::new(f.w, f.h);
        let mut diag = Wta::new(f.w, f.h);
        for (d, s) in f.q.iter().enumerate() {
            same.offer(d, s);
            diag.offer_diagonal(d, s);
        }
        for i in 0..f.w * f.h {
            let x = i % f.w;
            v.push(vec![
                same.best_d[i] as u64 | (diag.best_d[i] as u64) << 8,
                u64::from(i == 0),
                u64::from(x + 1 == f.w),
            ]);
        }
    }
    v
}

fn check(sim: &Simulator, vols: &[Volume], opts: &RunOptions, what: &str) -> Result<u64> {
    let (w, h, dmax) = (vols[0].w, vols[0].h, vols[0].q.len());
    let want = expected(vols);
    let run = sim.run(&stimulus(vols), want.len(), opts)?;
    let per = w * h;
    same_stream(
        &format!("WTA W={w} dmax={dmax} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / per, (i % per) / w, i % w);
            let f = &vols[fr.min(vols.len() - 1)];
            let diag: Vec<i16> = (0..dmax)
                .filter(|d| x + d < w)
                .map(|d| f.q[d][y * w + x + d])
                .collect();
            let same: Vec<i16> = (0..dmax).map(|d| f.q[d][y * w + x]).collect();
            format!(
                "frame {fr}, row {y}, x {x}: dL {} dR {} sof {} eol {} (q(x, d) = {same:?}, q(x+d, d) = {diag:?})",
                v[0] & 0xff,
                v[0] >> 8,
                v[1],
                v[2]
            )
        },
    )?;
    Ok(run.cycles)
}

fn regression(ctx: &Ctx, w: usize, h: usize, dmax: usize, seed: u64) -> Result<()> {
    let sim = simulator(ctx, w, dmax)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let mut vols = volumes(w, h, dmax, &mut rng);
    vols.push(real_volume(w, h, dmax, seed)?);
    // back to back, no gaps: one sample per cycle in, the frame's tail
    // (dmax - 1 outputs) and the pipeline after the last one
    let cycles = check(&sim, &vols, &RunOptions::default(), "streaming")?;
    let n_in = (w * h * vols.len()) as u64;
    let levels = dmax.next_power_of_two().trailing_zeros() as u64;
    let bound = n_in + dmax as u64 + levels + 3 + RunOptions::default().drain_cycles as u64;
    ensure(cycles <= bound, || {
        format!("throughput: {cycles} cycles for {n_in} inputs (bound {bound})")
    })?;
    check(&sim, &vols, &stalls(seed), "with stalls")?;
    // Mostly idle input: row tails are driven by the block's own pushes,
    // then by the next row's samples once it starts.
    let sparse = RunOptions {
        seed: seed + 1,
        idle: 0.85,
        backpressure: 0.2,
        ..RunOptions::default()
    };
    check(&sim, &vols[..3], &sparse, "with sparse input")?;
    for x_seed in [1, 2] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(seed + 10 + x_seed as u64)
        };
        check(&sim, &vols[..2], &o, &format!("x-initial seed {x_seed}"))?;
    }
    Ok(())
}

pub fn dmax4_w4(ctx: &Ctx) -> Result<()> {
    regression(ctx, 4, 4, 4, 1)
}

pub fn dmax4_w37(ctx: &Ctx) -> Result<()> {
    regression(ctx, 37, 3, 4, 2)
}

pub fn dmax2_w2(ctx: &Ctx) -> Result<()> {
    regression(ctx, 2, 3, 2, 3)
}

pub fn dmax16_w16(ctx: &Ctx) -> Result<()> {
    regression(ctx, 16, 3, 16, 5)
}

pub fn dmax16_w50(ctx: &Ctx) -> Result<()> {
    regression(ctx, 50, 2, 16, 6)
}

pub fn dmax20_w20(ctx: &Ctx) -> Result<()> {
    regression(ctx, 20, 3, 20, 7)
}

pub fn dmax20_w45(ctx: &Ctx) -> Result<()> {
    regression(ctx, 45, 2, 20, 8)
}

pub fn dmax64_w64(ctx: &Ctx) -> Result<()> {
    regression(ctx, 64, 2, 64, 9)
}

pub fn dmax64_w200(ctx: &Ctx) -> Result<()> {
    regression(ctx, 200, 2, 64, 10)
}

pub fn resync(ctx: &Ctx) -> Result<()> {
    // A frame cut in its second row, then a full frame: the first row and
    // the cut row's complete positions come out, then the full frame.
    let (w, h, dmax) = (37, 3, 16);
    let sim = simulator(ctx, w, dmax)?;
    let mut rng = StdRng::seed_from_u64(12);
    let part = volumes(w, h, dmax, &mut rng).remove(0);
    let full = volumes(w, h, dmax, &mut rng).remove(2);
    for cut in [w + 5, w + w / 2 + 3] {
        let mut input = stimulus(std::slice::from_ref(&part));
        input.truncate(cut);
        let done = w + (cut - w).saturating_sub(dmax - 1);
        let mut want = expected(std::slice::from_ref(&part))[..done].to_vec();
        want.extend(expected(std::slice::from_ref(&full)));
        input.extend(stimulus(std::slice::from_ref(&full)));
        let run = sim.run(&input, want.len(), &stalls(cut as u64))?;
        same_stream(
            &format!("WTA resync, cut at {cut}"),
            &run.outputs,
            &want,
            |i, v| format!("output #{i}: {:x?}", v),
        )?;
    }
    Ok(())
}

pub fn rust_hdl_model(_: &Ctx) -> Result<()> {
    // rust-hdl's own simulation of the kernel and the custom blocks' Rust
    // models (no stalls), on a small frame: they agree with the golden model
    // as the emitted Verilog does.
    let (w, h, dmax) = (6, 3, 4);
    let mut rng = StdRng::seed_from_u64(13);
    let vols = vec![
        volumes(w, h, dmax, &mut rng).remove(0),
        volumes(w, h, dmax, &mut rng).remove(8),
    ];
    let input = stimulus(&vols);
    let want = expected(&vols);
    let mut m = WinnerTakeAll::<{ q_vector_bits(4) }>::new(w, dmax)?;
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(input.len() + 30) {
        m.clock.next = false.into();
        m.reset_n.next = cycle >= 2;
        m.out_ready.next = true;
        let offer = cycle >= 2 && k < input.len();
        m.in_valid.next = offer;
        if offer {
            m.in_data.next = input[k][0].into();
            m.in_sof.next = input[k][1] == 1;
        }
        settle(&mut m)?;
        if m.out_valid.val() {
            let o = m.out_data.val();
            got.push(vec![
                o.l.to_u64() | o.r.to_u64() << 8,
                m.out_sof.val() as u64,
                m.out_eol.val() as u64,
            ]);
        }
        if offer && m.in_ready.val() {
            k += 1;
        }
        m.clock.next = true.into();
        settle(&mut m)?;
    }
    same_stream("rust-hdl WTA", &got, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    })
}
