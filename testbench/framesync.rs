//! The core's input frame synchroniser: its regressions against
//! `model::framing::frame_beats` (`dwt_stereo::regress::blocks::framesync`,
//! also run by `dwt-stereo regress`) and lint at 1280x720.

mod common;

use common::*;
use dwt_stereo::regress::blocks::framesync::{self, emit_sync};

#[test]
fn frame_sync_typical_7x5() {
    run(framesync::typical_7x5);
}

#[test]
fn frame_sync_typical_16x3() {
    run(framesync::typical_16x3);
}

#[test]
fn frame_sync_one_column() {
    run(framesync::one_column);
}

#[test]
fn frame_sync_one_pixel_frames() {
    run(framesync::one_pixel);
}

#[test]
fn frame_sync_random_initial_state() {
    run(framesync::random_init);
}

#[test]
fn frame_sync_is_lint_clean() {
    assert_lint_clean(&emit_sync(1280, 720).unwrap());
}
