//! The core in a four-state simulator (Icarus Verilog) from power-on: every
//! register and memory starts at X, as in xsim, Questa, VCS and Xcelium, and
//! the first frame must still equal the golden model pixel for pixel, under
//! idle cycles and backpressure; the same stimulus in Verilator under random
//! initial values gives the same outputs in the same number of cycles. The
//! cases are `dwt_stereo::regress::four_state`'s (`dwt-stereo regress`).
//! A missing `iverilog` fails these tests; it is never a skip.

mod common;

use common::*;
use dwt_stereo::regress;

#[test]
fn paper_core_from_power_on_in_icarus_equals_the_model() {
    run(regress::four_state::paper_from_power_on);
}

#[test]
fn best_core_from_power_on_in_icarus_equals_the_model() {
    run(regress::four_state::best_from_power_on);
}

#[test]
fn ecp5_core_from_power_on_in_icarus_equals_the_model() {
    run(regress::four_state::ecp5_from_power_on);
}
