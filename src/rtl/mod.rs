//! RTL blocks: primitives rust-hdl lacks, and the pipeline stages.

pub mod boxfilter;
pub mod bram;
pub mod dwt;
pub mod framesync;
pub mod gif;
pub mod mul;
pub mod pixel;
pub mod recip_rom;
pub mod reg;

pub use boxfilter::BoxFilter;
pub use bram::SimpleDualPortRam;
pub use dwt::VerticalDwt;
pub use framesync::FrameSync;
pub use gif::CostVolumeFilter;
pub use mul::SignedMul;
pub use pixel::StereoPixel;
pub use reg::Reg;
