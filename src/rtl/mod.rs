//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod bram;
pub mod cvc;
pub mod dwt;
pub mod grey_grad;
pub mod mul;
pub mod pack;
pub mod pixel;
pub mod reg;
pub mod skew;
pub mod wta;

pub use bram::SimpleDualPortRam;
pub use cvc::{cost_vector_bits, Ccu, Cvc};
pub use dwt::VerticalDwt;
pub use grey_grad::{GreyGrad, GreyGradSample};
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
pub use wta::{q_vector_bits, DisparityPair, WinnerTakeAll};
