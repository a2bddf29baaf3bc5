//! Hardware tool flows: yosys synthesis and resource estimates, cell-delay
//! timing, formal checks, and the sweep and report that gather their
//! figures with accuracy and cycles per frame.

pub mod formal;
pub mod report;
pub mod sweep;
pub mod synth;
pub mod timing;
