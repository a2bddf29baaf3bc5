//! Regression of the right-guided core's view multiplexer (`rtl::ViewMux`)
//! and demultiplexer (`rtl::ViewDemux`, with and without the grey side
//! channel) in Verilator, output by output against their reference
//! behaviour: several widths, random data, back-to-back frames, with and
//! without random input gaps and output backpressure. (The whole-core
//! regressions check them in the pipeline.)

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::hdl::{emit, Design};
use crate::regress::check::{block_spec, same_stream};
use crate::regress::Ctx;
use crate::rtl::disparity::{pack_pair, unpack_pair};
use crate::rtl::{ViewDemux, ViewMux};
use crate::sim::{build, Channel, Reset, RunOptions, StreamSpec};

cases! {
    mux_forward_reversed_swapped => "views: view mux W=5 and W=33, each row forward then reversed with the views swapped, streaming and stalls",
    demux_pairs_rows => "views: view demux W=4 and W=37, left row paired with the reversed right row, streaming and stalls",
    demux_side_channel => "views: view demux 9x4 with a 4-row grey side channel, 2 frames",
}

/// The multiplexer at width `w`.
pub fn emit_mux(w: usize) -> Result<Design> {
    let mut b = ViewMux::new(w)?;
    Ok(emit(
        &mut b,
        "viewmux",
        &format!("view multiplexer, W={w}"),
    )?)
}

/// The demultiplexer at width `w` with `side_rows` rows of grey side
/// channel (0: none).
pub fn emit_demux(w: usize, side_rows: usize) -> Result<Design> {
    let mut b = ViewDemux::new(w, side_rows)?;
    Ok(emit(
        &mut b,
        "viewdemux",
        &format!("view demultiplexer, W={w}, side rows {side_rows}"),
    )?)
}

/// Every run twice: back to back, and with input gaps and backpressure.
fn stall_opts() -> [(&'static str, RunOptions); 2] {
    [
        ("no stalls", RunOptions::default()),
        (
            "stalls",
            RunOptions {
                seed: 11,
                idle: 0.3,
                backpressure: 0.4,
                ..RunOptions::default()
            },
        ),
    ]
}

/// A GreyGradSample word (82 bits as two u64): 48 bits of pixel, two greys,
/// two 9-bit gradients.
fn random_sample(rng: &mut StdRng) -> [u64; 2] {
    let lo: u64 = rng.gen();
    let hi: u64 = rng.gen::<u64>() & ((1 << 18) - 1);
    [lo, hi]
}

/// The same word with the views exchanged.
fn swapped(w: [u64; 2]) -> [u64; 2] {
    let (lo, hi) = (w[0], w[1]);
    let left = lo & 0xff_ffff;
    let right = (lo >> 24) & 0xff_ffff;
    let gl = (lo >> 48) & 0xff;
    let gr = (lo >> 56) & 0xff;
    let dl = hi & 0x1ff;
    let dr = (hi >> 9) & 0x1ff;
    [right | left << 24 | gr << 48 | gl << 56, dr | dl << 9]
}

pub fn mux_forward_reversed_swapped(ctx: &Ctx) -> Result<()> {
    // Each input row comes out forward, then reversed with the views swapped
    // (the right view's row as the CVC's left view).
    for &(w, h) in &[(5usize, 3usize), (33, 4)] {
        let sim = build(&emit_mux(w)?, &block_spec(), &ctx.build_opts())?;
        let mut rng = StdRng::seed_from_u64(w as u64);
        let frames = 2;
        let mut input = vec![];
        let mut want = vec![];
        for _ in 0..frames {
            let rows: Vec<Vec<[u64; 2]>> = (0..h)
                .map(|_| (0..w).map(|_| random_sample(&mut rng)).collect())
                .collect();
            for (k, row) in rows.iter().enumerate() {
                for (x, s) in row.iter().enumerate() {
                    input.push(vec![s[0], s[1], u64::from(x == 0 && k == 0)]);
                    want.push(vec![
                        s[0],
                        s[1],
                        u64::from(x == 0 && k == 0),
                        u64::from(x + 1 == w),
                    ]);
                }
                for x in (0..w).rev() {
                    let s = swapped(row[x]);
                    want.push(vec![s[0], s[1], 0, u64::from(x == 0)]);
                }
            }
        }
        for (what, opts) in stall_opts() {
            let run = sim.run(&input, want.len(), &opts)?;
            same_stream(
                &format!("view mux W={w} {what}"),
                &run.outputs,
                &want,
                |i, v| {
                    let per = 2 * w * h;
                    let (fr, k, j) = (i / per, (i % per) / (2 * w), i % (2 * w));
                    format!(
                        "frame {fr}, row {k}, {} x {}: {:#x} {:#x} sof {} eol {}",
                        if j < w { "forward" } else { "reversed" },
                        if j < w { j } else { 2 * w - 1 - j },
                        v[0],
                        v[1],
                        v[2],
                        v[3]
                    )
                },
            )?;
        }
    }
    Ok(())
}

pub fn demux_pairs_rows(ctx: &Ctx) -> Result<()> {
    for &(w, h) in &[(4usize, 3usize), (37, 5)] {
        let sim = build(&emit_demux(w, 0)?, &block_spec(), &ctx.build_opts())?;
        let mut rng = StdRng::seed_from_u64(100 + w as u64);
        let mut input = vec![];
        let mut want = vec![];
        for _ in 0..2 {
            for k in 0..h {
                let dl: Vec<u8> = (0..w).map(|_| rng.gen()).collect();
                let dr: Vec<u8> = (0..w).map(|_| rng.gen()).collect();
                for (x, &v) in dl.iter().enumerate() {
                    // The WTA's pair: only `l` is read; `r` is noise here.
                    input.push(vec![pack_pair(v, rng.gen()), u64::from(x == 0 && k == 0)]);
                }
                for x in (0..w).rev() {
                    input.push(vec![pack_pair(dr[x], rng.gen()), 0]);
                }
                for x in 0..w {
                    want.push(vec![
                        pack_pair(dl[x], dr[x]),
                        u64::from(x == 0 && k == 0),
                        u64::from(x + 1 == w),
                    ]);
                }
            }
        }
        for (what, opts) in stall_opts() {
            let run = sim.run(&input, want.len(), &opts)?;
            same_stream(
                &format!("view demux W={w} {what}"),
                &run.outputs,
                &want,
                |i, v| {
                    let (row, x) = (i / w, i % w);
                    format!(
                        "row {row} (frame {}), x {x}: (l, r) = {:?} sof {} eol {}",
                        row / h,
                        unpack_pair(v[0]),
                        v[1],
                        v[2]
                    )
                },
            )?;
        }
    }
    Ok(())
}

pub fn demux_side_channel(ctx: &Ctx) -> Result<()> {
    // The side channel is written in raster order (W per row) and read back
    // with the pairs of the same position, across frames. It has no
    // handshake (the core writes it on the DWT's accepted beats), while the
    // harness holds a beat's fields through idle and not-ready cycles, so
    // this runs without stalls; the whole-core regressions stall it.
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake(
            "in_valid",
            "in_ready",
            &["in_data", "in_sof", "side_valid", "side_sof", "side_data"],
        ),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_greys", "out_sof", "out_eol"],
        ),
    };
    let (w, h, rows) = (9usize, 4usize, 4usize);
    let sim = build(&emit_demux(w, rows)?, &spec, &ctx.build_opts())?;
    let mut rng = StdRng::seed_from_u64(7);
    let (mut input, mut want) = (vec![], vec![]);
    for _ in 0..2 {
        for k in 0..h {
            let dl: Vec<u8> = (0..w).map(|_| rng.gen()).collect();
            let dr: Vec<u8> = (0..w).map(|_| rng.gen()).collect();
            let greys: Vec<u64> = (0..w).map(|_| rng.gen::<u32>() as u64).collect();
            // The side word of a position goes in with the position's left
            // beat (earlier than in the core, where it leads by many rows).
            for x in 0..w {
                let sof = u64::from(x == 0 && k == 0);
                input.push(vec![pack_pair(dl[x], 0), sof, 1, sof, greys[x]]);
            }
            for x in (0..w).rev() {
                input.push(vec![pack_pair(dr[x], 0), 0, 0, 0, 0]);
            }
            for x in 0..w {
                want.push(vec![
                    pack_pair(dl[x], dr[x]),
                    greys[x],
                    u64::from(x == 0 && k == 0),
                    u64::from(x + 1 == w),
                ]);
            }
        }
    }
    let run = sim.run(&input, want.len(), &RunOptions::default())?;
    same_stream(
        "view demux with side channel",
        &run.outputs,
        &want,
        |i, v| {
            format!(
                "row {}, x {}: (l, r) = {:?} greys {:#010x} sof {} eol {}",
                i / w,
                i % w,
                unpack_pair(v[0]),
                v[1],
                v[2],
                v[3]
            )
        },
    )
}
