//! The box filter block: its regressions against the golden model's window
//! sums (`dwt_stereo::regress::blocks::boxfilter`, also run by
//! `dwt-stereo regress`), emission (lint, determinism) and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::regress::blocks::boxfilter::{self, emit_box};

#[test]
fn box_r3_typical() {
    run(boxfilter::r3_typical);
}

#[test]
fn box_r1() {
    run(boxfilter::r1);
}

#[test]
fn box_r2() {
    run(boxfilter::r2);
}

#[test]
fn box_frame_smaller_than_window() {
    run(boxfilter::smaller_than_window);
}

#[test]
fn box_random_initial_state() {
    run(boxfilter::random_init);
}

#[test]
fn delay_mode_reproduces_its_input_with_the_box_lag() {
    run(boxfilter::delay_mode);
}

#[test]
fn box_is_lint_clean_and_deterministic() {
    let a = emit_box(1280, 360, 3).unwrap();
    assert_lint_clean(&a);
    assert_eq!(
        a.concatenated(),
        emit_box(1280, 360, 3).unwrap().concatenated()
    );
}

#[test]
fn box_line_buffers_map_to_block_ram() {
    let d = emit_box(1280, 360, 3).unwrap();
    let rep = dwt_stereo::sim::yosys_synth_xc7(&d).unwrap();
    let brams = rep.count("RAMB18E1") + 2 * rep.count("RAMB36E1");
    // 6 row buffers of 1280 x 24 bits: at least two RAMB18 each.
    assert!(
        brams >= 12,
        "only {brams} RAMB18 equivalents: {:?}",
        rep.cells
    );
    assert_eq!(rep.count("DSP48E1"), 0);
    eprintln!(
        "box filter 1280x360 r=3, 24 bits: {} LUT, {} FF, {:?}",
        rep.luts(),
        rep.ffs(),
        rep.cells
    );
}
