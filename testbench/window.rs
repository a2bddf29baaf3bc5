//! Non-square guided-filter windows ((2rx+1) x (2ry+1), `radius_x` !=
//! `radius`): the box filter, its delay line and the cost-volume filter
//! against the golden model (`dwt_stereo::regress::blocks::window`, also run
//! by `dwt-stereo regress`), lint of the non-square box filter, and the
//! cost-volume filter's window limit. The whole core with a 15 x 5 window is
//! `regress::core::window_15x5` (testbench/core.rs).

mod common;

use common::*;
use dwt_stereo::model::boxfilter::Window;
use dwt_stereo::regress::blocks::window::{self, emit_box};
use dwt_stereo::rtl::CostVolumeFilter;

#[test]
fn box_wide_15x5() {
    run(window::box_wide_15x5);
}

#[test]
fn box_wide_7x3() {
    run(window::box_wide_7x3);
}

#[test]
fn box_tall_3x7() {
    run(window::box_tall_3x7);
}

#[test]
fn box_delay_line_has_the_non_square_lag() {
    run(window::delay_line);
}

#[test]
fn box_non_square_is_lint_clean() {
    assert_lint_clean(&emit_box(1280, 360, Window::new(7, 2), false).unwrap());
    assert_lint_clean(&emit_box(1280, 360, Window::new(7, 2), true).unwrap());
}

#[test]
fn cvf_wide_15x5() {
    run(window::cvf_wide_15x5);
}

#[test]
fn cvf_refuses_windows_past_its_widths() {
    // 15 x 7 = 105 > 81; 9 x 9 = 81 and 15 x 5 = 75 are built.
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(7, 3), 1, 10).is_err());
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(4, 4), 1, 10).is_ok());
    assert!(CostVolumeFilter::new(32, 16, 2, Window::new(7, 2), 1, 10).is_ok());
}
