//! Four-state cases: the whole core from power-on in a second simulator.
//!
//! Icarus Verilog (`sim::icarus`) starts every register and memory word at
//! X, as Vivado's xsim, Questa, VCS and Xcelium do, and its testbench drives
//! X on the data inputs whenever `valid` is low. Each case streams two
//! different pairs from power-on with idle cycles and backpressure; both
//! frames, the first one included, must equal the golden model pixel for
//! pixel. The same stimulus then runs in Verilator with random initial
//! values (`--x-assign unique --x-initial unique`) under several seeds:
//! equal outputs, and the same cycle count as Icarus (the two testbenches
//! draw one random sequence), so the core depends on no initial value.
//!
//! Two structures: the paper's (shifted-left right map, average up-sampler,
//! two-way shared lanes) and `best`'s (right-guided volume through the view
//! multiplexer, edge-aware up-sampler, 15 x 5 window).

use super::check::{ensure, same_stream};
use super::core::{core_simulator, expected, pairs, right_guided_edge_aware, stream_cfg, Pair};
use super::Ctx;
use crate::app::corerun::{core_spec, emit_core, frame_beats};
use crate::config::CoreConfig;
use crate::sim::{build_icarus, RunOptions};
use anyhow::{Context, Result};

cases! {
    paper_from_power_on => "four-state: core 64x32 dmax 8 in Icarus from power-on, 2 frames with stalls; Verilator random init, 3 seeds",
    best_from_power_on => "four-state: preset best (right-guided, edge-aware, 15x5) 64x32 dmax 8 in Icarus from power-on, 2 frames with stalls; Verilator random init, 3 seeds",
    ecp5_from_power_on => "four-state: preset ecp5's core (MULT18X18D, per-lane enables, registered a, bs rows) 64x32 dmax 8 in Icarus from power-on, 2 frames with stalls; Verilator random init, 3 seeds",
}

/// Seeds of the Verilator random-initial-value runs.
const X_SEEDS: [u32; 3] = [21, 22, 23];

fn from_power_on(ctx: &Ctx, c: &CoreConfig, stalls: RunOptions) -> Result<()> {
    let all = pairs(c.width, c.height)?;
    // The synthetic planes first (power-on), then random pixels.
    let frames: Vec<Pair> = vec![all[0].clone(), all[1].clone()];
    let input: Vec<Vec<u64>> = frames.iter().flat_map(|(l, r)| frame_beats(l, r)).collect();
    let want = expected(c, &frames)?;
    let n = c.width * c.height;
    let describe = |i: usize, v: &[u64]| {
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
    };
    let d = emit_core(c)?;
    let icarus = build_icarus(&d, &core_spec()).with_context(|| format!("Icarus: {}", c.name))?;
    ensure(icarus.warnings.is_empty(), || {
        format!("iverilog -Wall warns:\n{}", icarus.warnings.join("\n"))
    })?;
    let ran = icarus
        .run(&input, want.len(), &stalls)
        .with_context(|| format!("Icarus: core {}", c.name))?;
    same_stream(
        &format!("core {} in Icarus from power-on", c.name),
        &ran.outputs,
        &want,
        describe,
    )?;
    let sim = core_simulator(c, &ctx.build_opts_x())?;
    for x_seed in X_SEEDS {
        let v = sim.run(
            &input,
            want.len(),
            &RunOptions {
                x_seed: Some(x_seed),
                ..stalls.clone()
            },
        )?;
        let what = format!("core {} in Verilator, random init seed {x_seed}", c.name);
        same_stream(&what, &v.outputs, &want, describe)?;
        ensure(v.cycles == ran.cycles, || {
            format!(
                "{what}: {} cycles, Icarus {} for the same stimulus",
                v.cycles, ran.cycles
            )
        })?;
    }
    Ok(())
}

pub fn paper_from_power_on(ctx: &Ctx) -> Result<()> {
    from_power_on(
        ctx,
        &stream_cfg(64, 32, 8),
        RunOptions {
            seed: 31,
            idle: 0.15,
            backpressure: 0.25,
            ..RunOptions::default()
        },
    )
}

pub fn best_from_power_on(ctx: &Ctx) -> Result<()> {
    from_power_on(
        ctx,
        &right_guided_edge_aware(64, 32, 8),
        RunOptions {
            seed: 32,
            idle: 0.15,
            backpressure: 0.25,
            ..RunOptions::default()
        },
    )
}

pub fn ecp5_from_power_on(ctx: &Ctx) -> Result<()> {
    from_power_on(
        ctx,
        &CoreConfig {
            name: "ecp5_small".into(),
            dmax: 8,
            ..CoreConfig::ecp5().with_size(64, 32)
        },
        RunOptions {
            seed: 33,
            idle: 0.15,
            backpressure: 0.25,
            ..RunOptions::default()
        },
    )
}
