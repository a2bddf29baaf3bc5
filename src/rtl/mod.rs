//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod bram;
pub mod dwt;
pub mod grey_grad;
pub mod mul;
pub mod pixel;
pub mod reg;

pub use bram::SimpleDualPortRam;
pub use dwt::VerticalDwt;
pub use grey_grad::{GreyGrad, GreyGradSample};
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
