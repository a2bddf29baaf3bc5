//! The golden model: the RTL's specification, one module per hardware stage in
//! pipeline order, integer arithmetic only.
#![doc = include_str!("FIXED_POINT.md")]

pub mod boxfilter;
pub mod cost;
pub mod dwt;
pub mod frame;
pub mod framing;
pub mod gifu;
pub mod grey;
pub mod guidance;
pub mod lrcheck;
pub mod median;
pub mod pipeline;
pub mod upsample;
pub mod volume;
pub mod wta;

pub use frame::{Frame, Rgb};
pub use pipeline::{run_model, CoreOutput};
