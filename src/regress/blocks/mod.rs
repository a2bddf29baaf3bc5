//! Block regressions, one module per RTL block (as `testbench/<block>.rs`,
//! whose tests call these cases), plus [`views`] (the right-guided core's
//! view multiplexer and demultiplexer). Each module
//! also exports the emit function and stream spec its block's lint and
//! synthesis tests use.

pub mod cvc;
pub mod dwt;
pub mod fifo;
pub mod framesync;
pub mod gif;
pub mod grey_grad;
pub mod lrcheck;
pub mod median;
pub mod primitives;
pub mod upsample;
pub mod views;
pub mod wta;

use super::BlockCase;

/// Every block case: primitives first, then the blocks in pipeline order
/// (the non-square-window cases after the filter's, the view mux and demux
/// after the WTA).
pub fn cases() -> Vec<BlockCase> {
    [
        primitives::CASES,
        framesync::CASES,
        dwt::CASES,
        fifo::CASES,
        grey_grad::CASES,
        cvc::CASES,
        gif::CASES,
        wta::CASES,
        views::CASES,
        upsample::CASES,
        lrcheck::CASES,
        median::CASES,
    ]
    .concat()
}
