//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod bram;
pub mod disparity;
pub mod dwt;
pub mod lrcheck;
pub mod median;
pub mod mul;
pub mod pixel;
pub mod reg;
pub mod upsample;

pub use bram::SimpleDualPortRam;
pub use dwt::VerticalDwt;
pub use lrcheck::LrCheckFill;
pub use median::Median3;
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
pub use upsample::{UpsampleAverage, UpsampleEdgeAware};
