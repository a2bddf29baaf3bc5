//! The right-guided core's view multiplexer and demultiplexer (with and
//! without the grey side channel): their regressions against the reference
//! behaviour (`dwt_stereo::regress::blocks::views`, also run by `dwt-stereo
//! regress`) and lint at the regressions' parameter points.

mod common;

use common::*;
use dwt_stereo::regress::blocks::views::{self, emit_demux, emit_mux};

#[test]
fn view_mux_forward_then_reversed_and_swapped() {
    run(views::mux_forward_reversed_swapped);
}

#[test]
fn view_demux_pairs_left_row_with_reversed_right_row() {
    run(views::demux_pairs_rows);
}

#[test]
fn view_demux_side_channel_returns_each_positions_greys() {
    run(views::demux_side_channel);
}

#[test]
fn view_mux_and_demux_are_lint_clean() {
    for w in [5, 33] {
        assert_lint_clean(&emit_mux(w).unwrap());
    }
    for (w, side_rows) in [(4, 0), (37, 0), (9, 4)] {
        assert_lint_clean(&emit_demux(w, side_rows).unwrap());
    }
}
