//! Helpers shared by the tests: the cache directory, and panicking wrappers
//! around the library's regression helpers (`dwt_stereo::regress`).
#![allow(dead_code, unused_imports)]

use std::path::PathBuf;

use dwt_stereo::hdl::Design;
use dwt_stereo::regress::{check, CaseFn, Ctx};
use dwt_stereo::sim::BuildOptions;
use rust_hdl::core::block::Block;

pub use dwt_stereo::regress::check::{sign_extend, to_bits};

/// Built simulators live here, across test runs (rebuilt only on change).
pub fn cache_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("verilator-cache")
}

pub fn ctx() -> Ctx {
    Ctx::new(cache_dir())
}

pub fn build_opts() -> BuildOptions {
    ctx().build_opts()
}

/// Runs a regression case (`dwt_stereo::regress::blocks::*`); its error
/// message (the first mismatch, with coordinates and both values) becomes the
/// test's panic.
pub fn run(case: CaseFn) {
    dwt_stereo::regress::run_or_panic(&ctx(), case);
}

/// Lints with `verilator --lint-only -Wall` and fails on any output at all.
pub fn assert_lint_clean(d: &Design) {
    if let Err(e) = check::lint_clean(d) {
        panic!("{e:#}");
    }
}

/// Runs rust-hdl's update() until nothing changes (one delta-cycle settle).
pub fn settle<B: Block>(b: &mut B) {
    if let Err(e) = check::settle(b) {
        panic!("{e:#}");
    }
}

/// `regress::check::same_stream`, panicking with its message.
pub fn assert_same_stream(
    what: &str,
    got: &[Vec<u64>],
    want: &[Vec<u64>],
    describe: impl Fn(usize, &[u64]) -> String,
) {
    if let Err(e) = check::same_stream(what, got, want, describe) {
        panic!("{e:#}");
    }
}
