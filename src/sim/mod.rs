//! External tools: Verilator lint and simulation, Icarus Verilog (the
//! four-state second simulator), yosys synthesis.

mod error;
pub mod icarus;
pub mod tools;
pub mod verilator;

pub use error::SimError;
pub use icarus::{build_icarus, icarus_lint_dir, IcarusSim};
pub use tools::{
    find_tool, verilator_lint, verilator_lint_dir, verilator_version, yosys_synth_xc7, SynthReport,
};
pub use verilator::{
    build, default_cache_dir, BuildOptions, Channel, Reset, RunOptions, SimRun, Simulator,
    StreamSpec,
};
