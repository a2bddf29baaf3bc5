//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod bram;
pub mod mul;
pub mod reg;

pub use bram::SimpleDualPortRam;
pub use mul::SignedMul;
pub use reg::Reg;
