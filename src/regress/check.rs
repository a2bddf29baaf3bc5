//! Helpers shared by the regression cases: stream comparison with a
//! first-mismatch report, two's-complement packing, lint, the common block
//! stream interface and stall patterns.

use anyhow::{bail, Context, Result};
use rust_hdl::core::block::Block;

use crate::hdl::Design;
use crate::sim::{verilator_lint, Channel, Reset, RunOptions, StreamSpec};

/// Compares output streams sample by sample; the error names the first
/// differing sample's index and `describe(index, value)` of the RTL's and
/// the model's value (`describe` gives coordinates and decoded fields).
pub fn same_stream(
    what: &str,
    got: &[Vec<u64>],
    want: &[Vec<u64>],
    describe: impl Fn(usize, &[u64]) -> String,
) -> Result<()> {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if g != w {
            bail!(
                "{what}: first mismatch at output #{i} of {}:\n  RTL:   {}\n  model: {}",
                want.len(),
                describe(i, g),
                describe(i, w)
            );
        }
    }
    if got.len() != want.len() {
        bail!(
            "{what}: RTL produced {} outputs, the model {}",
            got.len(),
            want.len()
        );
    }
    Ok(())
}

/// `Err(msg())` unless `cond` (an assertion that reports instead of panicking).
pub fn ensure(cond: bool, msg: impl FnOnce() -> String) -> Result<()> {
    if cond {
        Ok(())
    } else {
        bail!("{}", msg())
    }
}

/// `v` (the low `w` bits) as a signed number.
pub fn sign_extend(v: u64, w: usize) -> i64 {
    let s = 64 - w as u32;
    ((v << s) as i64) >> s
}

/// The low `w` bits of `v` (two's complement).
pub fn to_bits(v: i64, w: usize) -> u64 {
    if w >= 64 {
        v as u64
    } else {
        (v as u64) & ((1u64 << w) - 1)
    }
}

/// `verilator --lint-only -Wall` must print nothing at all.
pub fn lint_clean(d: &Design) -> Result<()> {
    let log = verilator_lint(d).context("verilator lint")?;
    ensure(log.is_empty(), || {
        format!(
            "verilator --lint-only -Wall on `{}` printed:\n{log}",
            d.top()
        )
    })
}

/// Runs rust-hdl's update() until nothing changes (one delta-cycle settle).
pub fn settle<B: Block>(b: &mut B) -> Result<()> {
    b.update_all();
    for _ in 0..1000 {
        if !b.has_changed() {
            return Ok(());
        }
        b.update_all();
    }
    bail!("rust-hdl model did not settle")
}

/// The stream interface of most blocks (see `src/rtl/ARCHITECTURE.md`).
pub fn block_spec() -> StreamSpec {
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
            &["out_data", "out_sof", "out_eol"],
        ),
    }
}

/// Random input gaps and output backpressure, 30% each.
pub fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}
