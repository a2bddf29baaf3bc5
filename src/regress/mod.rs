//! Regressions against the golden model, shared by `cargo test` (the thin
//! wrappers in `testbench/`) and `dwt-stereo regress`, so that both run the
//! same code.
//!
//! - [`blocks`]: every RTL block (DWT, stream FIFO, grey + gradient, CVC,
//!   cost-volume filter, WTA, view mux + demux, up-sampler, LR check + fill,
//!   median, frame sync, block RAM and multiplier) in Verilator at several
//!   parameter points (the cost-volume filter also at non-square windows,
//!   with shared lanes and two views), on random, extreme and real rows,
//!   with and without stalls,
//!   compared output by output with the golden model (or, for the
//!   primitives and the view mux/demux, an independent reference).
//! - [`core`]: whole cores streamed through Verilator, every pixel compared
//!   with the golden model: stream-level cases (back to back, stalls, random
//!   initial registers, a cut frame, the right-guided + edge-aware core, a
//!   15 x 5 window), synthetic frames and, with data, the four Middlebury
//!   pairs.
//! - [`four_state`]: the core from power-on in Icarus Verilog (every
//!   register X), first frame included, and the same stimulus in Verilator
//!   under random initial values.
//!
//! A case returns `Err` with the first mismatching sample (its index,
//! coordinates, and the RTL's and the model's values; see
//! [`check::same_stream`]).

/// Declares a module's `CASES`: `fn_name => "display name"`, in run order.
macro_rules! cases {
    ($($f:ident => $name:expr),* $(,)?) => {
        /// This module's cases, in the order `dwt-stereo regress` runs them.
        pub const CASES: &[$crate::regress::BlockCase] = &[$(
            $crate::regress::BlockCase {
                name: $name,
                path: concat!(module_path!(), "::", stringify!($f)),
                run: $f,
            },
        )*];
    };
}

pub mod blocks;
pub mod check;
pub mod core;
pub mod four_state;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::time::Instant;

use crate::sim::BuildOptions;

pub use self::core::{data_cases, run_case, synthetic_cases, Case, Outcome};

/// What a case needs from its runner.
#[derive(Clone, Debug)]
pub struct Ctx {
    /// Verilator builds are cached here, keyed by a hash of the design.
    pub cache_dir: PathBuf,
}

impl Ctx {
    pub fn new(cache_dir: impl Into<PathBuf>) -> Ctx {
        Ctx {
            cache_dir: cache_dir.into(),
        }
    }

    pub fn build_opts(&self) -> BuildOptions {
        BuildOptions::new(&self.cache_dir)
    }

    /// A build with `--x-initial unique`: the same binary runs with zeroed
    /// registers (no `x_seed`) and with random ones, so one build per
    /// parameter point serves both.
    pub fn build_opts_x(&self) -> BuildOptions {
        BuildOptions {
            x_unique: true,
            ..self.build_opts()
        }
    }
}

/// A case's signature: `Err` carries the whole failure message.
pub type CaseFn = fn(&Ctx) -> anyhow::Result<()>;

/// A named regression case.
#[derive(Clone, Copy)]
pub struct BlockCase {
    /// Shown by `dwt-stereo regress` and matched by `--filter`.
    pub name: &'static str,
    /// The function's module path (e.g. `...::blocks::dwt::even_37x10`): the
    /// cargo test wrapper calls `dwt::even_37x10`, and a unit test checks
    /// that one does.
    pub path: &'static str,
    pub run: CaseFn,
}

impl std::fmt::Debug for BlockCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ({})", self.name, self.path)
    }
}

/// Every block regression, in pipeline order.
pub fn block_cases() -> Vec<BlockCase> {
    blocks::cases()
}

/// The whole-core cases that need no data and drive the core's stream
/// directly (a cut frame, random initial registers, ...), and the core from
/// power-on in the four-state simulator.
pub fn core_stream_cases() -> Vec<BlockCase> {
    self::core::CASES
        .iter()
        .chain(four_state::CASES)
        .copied()
        .collect()
}

/// Runs one case, turning an `Err` or a panic into a failed outcome.
pub fn run_block_case(c: &BlockCase, ctx: &Ctx) -> Outcome {
    let t = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| (c.run)(ctx)));
    let seconds = t.elapsed().as_secs_f64();
    let (passed, detail) = match r {
        Ok(Ok(())) => (true, String::new()),
        Ok(Err(e)) => (false, format!("{e:#}")),
        Err(p) => (false, format!("panicked: {}", panic_message(&p))),
    };
    Outcome {
        name: c.name.to_string(),
        passed,
        detail,
        seconds,
    }
}

fn panic_message(p: &Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".into()
    }
}

/// For `cargo test`: runs `f` and panics with its error message.
pub fn run_or_panic(ctx: &Ctx, f: CaseFn) {
    if let Err(e) = f(ctx) {
        panic!("{e:#}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn names_are_unique_and_every_case_has_a_cargo_test() {
        let all: Vec<BlockCase> = block_cases()
            .into_iter()
            .chain(core_stream_cases())
            .collect();
        let mut names = HashSet::new();
        for c in &all {
            assert!(names.insert(c.name), "duplicate case name {:?}", c.name);
        }
        // testbench/<module>.rs must call `<module>::<fn>` for each case.
        let tb = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("testbench");
        for c in &all {
            let mut segs: Vec<&str> = c.path.rsplit("::").take(2).collect();
            segs.reverse();
            let file = tb.join(format!("{}.rs", segs[0]));
            let text = std::fs::read_to_string(&file)
                .unwrap_or_else(|e| panic!("{}: {e} (case {c:?})", file.display()));
            let call = format!("{}::{}", segs[0], segs[1]);
            assert!(
                text.contains(&format!("{call})")),
                "{} has no test that runs {call} ({})",
                file.display(),
                c.name
            );
        }
    }

    #[test]
    fn the_runner_reports_errors_and_panics_as_failures() {
        fn ok(_: &Ctx) -> anyhow::Result<()> {
            Ok(())
        }
        fn mismatch(_: &Ctx) -> anyhow::Result<()> {
            anyhow::bail!("x: first mismatch at output #3 of 9")
        }
        fn boom(_: &Ctx) -> anyhow::Result<()> {
            panic!("index out of bounds")
        }
        let ctx = Ctx::new("unused");
        let case = |run: CaseFn| BlockCase {
            name: "t",
            path: "t",
            run,
        };
        let o = run_block_case(&case(ok), &ctx);
        assert!(o.passed && o.detail.is_empty());
        let o = run_block_case(&case(mismatch), &ctx);
        assert!(!o.passed && o.detail.contains("first mismatch at output #3"));
        let o = run_block_case(&case(boom), &ctx);
        assert!(
            !o.passed && o.detail == "panicked: index out of bounds",
            "{}",
            o.detail
        );
    }
}
