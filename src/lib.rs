//! dwt-stereo: FPGA stereo-vision cores (Haar DWT + guided-image-filter cost
//! volume filtering) described in rust-hdl, with a bit-exact golden model.

pub mod atomic;
pub mod bench;
pub mod config;
pub mod corerun;
pub mod engine;
pub mod eval;
pub mod float_ref;
pub mod formal;
pub mod hdl;
pub mod imageio;
pub mod model;
pub mod plot;
pub mod regress;
pub mod report;
pub mod rtl;
pub mod sim;
pub mod sweep;
pub mod synth;
pub mod synthetic;
pub mod timing;
pub mod vendor;
