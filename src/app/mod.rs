//! What the subcommands run: emit and simulate a core, the stereo engines
//! (model, float reference, RTL), evaluation against ground truth,
//! benchmarks, synthetic scenes, image I/O and plots.

pub mod bench;
pub mod corerun;
pub mod engine;
pub mod eval;
pub mod imageio;
pub mod plot;
pub mod synthetic;
