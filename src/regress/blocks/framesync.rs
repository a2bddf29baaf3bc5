//! Regression of the core's input frame synchroniser (`rtl::FrameSync`)
//! against `model::framing::frame_beats`: clean frames back to back, frames
//! cut short by an early `tuser`, frames too long, beats before the first
//! `tuser`, misplaced `tlast`s, 1-pixel frames; with and without random input
//! gaps and output backpressure, and with random initial register values.

use anyhow::{Context, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::hdl::{emit, Design};
use crate::model::framing::{frame_beats, Beat};
use crate::regress::check::{ensure, same_stream};
use crate::regress::Ctx;
use crate::rtl::FrameSync;
use crate::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};

cases! {
    typical_7x5 => "frame sync: 7x5 clean, cut, long and junk frames, streaming and stalls",
    typical_16x3 => "frame sync: 16x3 clean, cut, long and junk frames, streaming and stalls",
    one_column => "frame sync: 1x4 (one column)",
    one_pixel => "frame sync: 1x1 (one-pixel frames)",
    random_init => "frame sync: 9x4 random initial values",
}

fn spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("s_tvalid", "s_tready", &["s_tdata", "s_tuser", "s_tlast"]),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_sof", "tlast_errors"],
        ),
    }
}

pub fn emit_sync(w: usize, h: usize) -> Result<Design> {
    let mut b = FrameSync::new(w, h)?;
    Ok(emit(
        &mut b,
        "frame_sync",
        &format!("frame sync, W={w} H={h}"),
    )?)
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Result<Simulator> {
    Ok(build(&emit_sync(w, h)?, &spec(), opts)?)
}

/// A stream mixing clean, short and long frames and junk, with exact tlast
/// except where `bad_tlast` flips it.
fn stream(w: usize, h: usize, rng: &mut StdRng) -> Vec<Beat> {
    let n = w * h;
    let mut v = vec![];
    let push_frame = |v: &mut Vec<Beat>, len: usize, rng: &mut StdRng, bad_tlast: bool| {
        for k in 0..len {
            let mut eol = k % w == w - 1;
            if bad_tlast && rng.gen_bool(0.2) {
                eol = !eol;
            }
            v.push(Beat {
                data: rng.gen::<u64>() & ((1 << 48) - 1),
                sof: k == 0,
                eol,
            });
        }
    };
    // junk before the first tuser
    for _ in 0..3 {
        v.push(Beat {
            data: 7,
            sof: false,
            eol: false,
        });
    }
    push_frame(&mut v, n, rng, false);
    push_frame(&mut v, n, rng, false);
    push_frame(&mut v, n / 2 + 1, rng, false); // cut short
    push_frame(&mut v, n + 5, rng, true); // too long, bad tlasts
    push_frame(&mut v, 1, rng, false); // cut right after its first beat
    push_frame(&mut v, n, rng, true);
    v
}

fn check(
    sim: &Simulator,
    w: usize,
    h: usize,
    beats: &[Beat],
    opts: &RunOptions,
    what: &str,
) -> Result<()> {
    let f = frame_beats(beats, w, h);
    let want: Vec<Vec<u64>> = f
        .frames
        .iter()
        .flat_map(|fr| {
            fr.iter()
                .enumerate()
                .map(|(k, &d)| vec![d, u64::from(k == 0)])
        })
        .collect();
    let input: Vec<Vec<u64>> = beats
        .iter()
        .map(|b| vec![b.data, u64::from(b.sof), u64::from(b.eol)])
        .collect();
    let run = sim.run(&input, want.len(), opts)?;
    let got: Vec<Vec<u64>> = run.outputs.iter().map(|o| o[..2].to_vec()).collect();
    same_stream(
        &format!("frame sync {w}x{h} {what}"),
        &got,
        &want,
        |i, v| {
            format!(
                "frame {}, pixel {}: data {:#x} sof {}",
                i / (w * h),
                i % (w * h),
                v[0],
                v[1]
            )
        },
    )?;
    let last = run.outputs.last().context("no output at all")?;
    ensure(last[2] == f.tlast_errors, || {
        format!(
            "{what}: tlast error count: RTL {} model {}",
            last[2], f.tlast_errors
        )
    })?;
    if w * h >= 8 {
        ensure(f.tlast_errors > 0, || {
            "the stream has misplaced tlasts".into()
        })?;
    }
    Ok(())
}

fn regression(ctx: &Ctx, w: usize, h: usize, seed: u64) -> Result<()> {
    let sim = simulator(w, h, &ctx.build_opts())?;
    let mut rng = StdRng::seed_from_u64(seed);
    let beats = stream(w, h, &mut rng);
    check(&sim, w, h, &beats, &RunOptions::default(), "streaming")?;
    check(
        &sim,
        w,
        h,
        &beats,
        &RunOptions {
            seed,
            idle: 0.3,
            backpressure: 0.4,
            ..RunOptions::default()
        },
        "with stalls",
    )
}

pub fn typical_7x5(ctx: &Ctx) -> Result<()> {
    regression(ctx, 7, 5, 1)
}

pub fn typical_16x3(ctx: &Ctx) -> Result<()> {
    regression(ctx, 16, 3, 2)
}

pub fn one_column(ctx: &Ctx) -> Result<()> {
    regression(ctx, 1, 4, 3)
}

pub fn one_pixel(ctx: &Ctx) -> Result<()> {
    regression(ctx, 1, 1, 4)
}

pub fn random_init(ctx: &Ctx) -> Result<()> {
    let sim = simulator(9, 4, &ctx.build_opts_x())?;
    let mut rng = StdRng::seed_from_u64(5);
    let beats = stream(9, 4, &mut rng);
    check(
        &sim,
        9,
        4,
        &beats,
        &RunOptions {
            x_seed: Some(3),
            seed: 3,
            idle: 0.2,
            backpressure: 0.2,
            ..RunOptions::default()
        },
        "random init",
    )
}
