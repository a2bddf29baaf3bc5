//! dwt-stereo: FPGA stereo-vision cores (Haar DWT + guided-image-filter cost
//! volume filtering) described in rust-hdl, with a bit-exact golden model.
//!
//! The layers, bottom up:
//! - [`config`]: a core's parameters, their limits and validation;
//! - [`model`]: the bit-exact golden model, block by block, and
//!   [`float_ref`], the floating-point reference it is measured against;
//! - [`rtl`]: the hardware in rust-hdl, block by block, mirroring the model;
//! - [`hdl`]: the Verilog backend that prints `rtl`'s blocks;
//! - [`vendor`]: what each FPGA family needs (Xilinx XDC, Vivado Tcl and the
//!   VC707 board; Lattice LPF, the yosys + nextpnr script and routing);
//! - [`sim`]: Verilator and Icarus, driving the emitted Verilog;
//! - [`regress`]: block and core regressions (RTL against the model);
//! - [`flows`]: hardware tool flows (yosys synthesis, timing, formal) and the
//!   sweep and report that gather their figures;
//! - [`app`]: what the subcommands run (emit and simulate a core, evaluate,
//!   benchmark, synthetic scenes, images and plots);
//! - [`atomic`]: outputs written to a temporary path and renamed.

pub mod app;
pub mod atomic;
pub mod config;
pub mod float_ref;
pub mod flows;
pub mod hdl;
pub mod model;
pub mod regress;
pub mod rtl;
pub mod sim;
pub mod vendor;
