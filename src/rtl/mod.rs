//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod boxfilter;
pub mod bram;
pub mod cvc;
pub mod dwt;
pub mod framesync;
pub mod gif;
pub mod grey_grad;
pub mod mul;
pub mod pack;
pub mod pixel;
pub mod recip_rom;
pub mod reg;
pub mod skew;
pub mod wta;

pub use boxfilter::BoxFilter;
pub use bram::SimpleDualPortRam;
pub use cvc::{cost_vector_bits, Ccu, Cvc};
pub use dwt::VerticalDwt;
pub use framesync::FrameSync;
pub use gif::CostVolumeFilter;
pub use grey_grad::{GreyGrad, GreyGradSample};
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
pub use wta::{q_vector_bits, DisparityPair, WinnerTakeAll};
