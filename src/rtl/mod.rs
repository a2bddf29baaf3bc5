//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.
//! `ARCHITECTURE.md` is the stream contract they share.

pub mod boxfilter;
pub mod bram;
pub mod core;
pub mod cvc;
pub mod disparity;
pub mod dwt;
pub mod fifo;
pub mod framesync;
pub mod gif;
pub mod grey;
pub mod grey_grad;
pub mod greyring;
pub mod lrcheck;
pub mod median;
pub mod mul;
pub mod pack;
pub mod pixel;
pub mod recip_rom;
pub mod reg;
pub mod skew;
pub mod upsample;
pub mod viewdemux;
pub mod viewmux;
pub mod wta;

pub use boxfilter::{BoxFilter, Window};
pub use bram::SimpleDualPortRam;
pub use core::StereoCore;
pub use cvc::{cost_vector_bits, Ccu, Cvc};
pub use disparity::DisparityPair;
pub use dwt::VerticalDwt;
pub use fifo::StreamFifo;
pub use framesync::FrameSync;
pub use gif::CostVolumeFilter;
pub use grey_grad::{GreyGrad, GreyGradSample};
pub use lrcheck::LrCheckFill;
pub use median::Median3;
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
pub use upsample::{UpsampleAverage, UpsampleEdgeAware};
pub use viewdemux::ViewDemux;
pub use viewmux::ViewMux;
pub use wta::{q_vector_bits, WinnerTakeAll};
