//! Helpers shared by the block regressions.
#![allow(dead_code)]

use std::path::PathBuf;

use dwt_stereo::hdl::Design;
use dwt_stereo::sim::{verilator_lint, BuildOptions};
use rust_hdl::core::block::Block;

/// Built simulators live here, across test runs (rebuilt only on change).
pub fn cache_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("verilator-cache")
}

pub fn build_opts() -> BuildOptions {
    BuildOptions::new(cache_dir())
}

/// Lints with `verilator --lint-only -Wall` and fails on any output at all.
pub fn assert_lint_clean(d: &Design) {
    let log = verilator_lint(d).expect("verilator lint ran");
    assert!(
        log.is_empty(),
        "verilator --lint-only -Wall on `{}` printed:\n{log}",
        d.top()
    );
}

/// Runs rust-hdl's update() until nothing changes (one delta-cycle settle).
pub fn settle<B: Block>(b: &mut B) {
    b.update_all();
    for _ in 0..1000 {
        if !b.has_changed() {
            return;
        }
        b.update_all();
    }
    panic!("rust-hdl model did not settle");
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

/// Compares output streams sample by sample; on the first difference panics
/// with the sample's index and `describe(index, value)` of the RTL's and the
/// model's value (`describe` gives coordinates and decoded fields).
pub fn assert_same_stream(
    what: &str,
    got: &[Vec<u64>],
    want: &[Vec<u64>],
    describe: impl Fn(usize, &[u64]) -> String,
) {
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        if g != w {
            panic!(
                "{what}: first mismatch at output #{i} of {}:\n  RTL:   {}\n  model: {}",
                want.len(),
                describe(i, g),
                describe(i, w)
            );
        }
    }
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: RTL produced {} outputs, the model {}",
        got.len(),
        want.len()
    );
}
