//! External tools: Verilator lint and simulation, Icarus Verilog (the
//! four-state second simulator), yosys synthesis.

mod error;
pub mod icarus;
pub mod tools;
pub mod verilator;

pub use error::SimError;

use std::path::Path;

/// Simulation models (file name, text) of the vendor primitives a design's
/// Verilog instantiates: what Verilator and Icarus read beside it. (The
/// ECP5 core instantiates MULT18X18D; yosys has no model of it.)
pub fn primitive_models(verilog: &str) -> Vec<(&'static str, &'static str)> {
    use crate::vendor::lattice::mult18;
    let mut models = vec![];
    if mult18::instantiated_in(verilog) {
        models.push((mult18::SIM_MODEL_FILE, mult18::SIM_MODEL));
    }
    models
}

/// The models of [`primitive_models`] that a written design directory
/// holds beside its `files.f` (`generate` writes them there).
pub(crate) fn models_in_dir(dir: &Path) -> Vec<String> {
    let mut names = vec![];
    let mult18 = crate::vendor::lattice::mult18::SIM_MODEL_FILE;
    if dir.join(mult18).is_file() {
        names.push(mult18.to_string());
    }
    names
}

/// Writes `design`'s primitive models into `dir`; their file names.
pub(crate) fn write_models(design_text: &str, dir: &Path) -> Result<Vec<String>, SimError> {
    let mut names = vec![];
    for (name, text) in primitive_models(design_text) {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| SimError::io(&p, e))?;
        names.push(name.to_string());
    }
    Ok(names)
}
pub use icarus::{build_icarus, icarus_lint_dir, IcarusSim};
pub use tools::{
    find_tool, verilator_lint, verilator_lint_dir, verilator_version, yosys_synth_ecp5,
    yosys_synth_xc7, SynthReport,
};
pub use verilator::{
    build, default_cache_dir, BuildOptions, Channel, Reset, RunOptions, SimRun, Simulator,
    StreamSpec,
};
