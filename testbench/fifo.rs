//! The stream FIFO: its regressions (`dwt_stereo::regress::blocks::fifo`,
//! also run by `dwt-stereo regress`), emission (lint, determinism, parameter
//! checks) and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::regress::blocks::fifo::{self, emit_fifo};
use dwt_stereo::rtl::fifo::{pacer_depth, MAX_DEPTH};
use dwt_stereo::rtl::StreamFifo;
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn fifo_depth_2_stream() {
    run(fifo::depth2_stream);
}

#[test]
fn fifo_depth_640_stream() {
    run(fifo::depth640_stream);
}

#[test]
fn fifo_depth_2_cycle_patterns() {
    run(fifo::depth2_patterns);
}

#[test]
fn fifo_depth_640_fills_and_empties() {
    run(fifo::depth640_patterns);
}

#[test]
fn fifo_one_beat_per_cycle() {
    run(fifo::throughput);
}

#[test]
fn fifo_pacer_depth_absorbs_dwt_bursts() {
    run(fifo::pacer);
}

#[test]
fn fifo_random_initial_values_are_reset() {
    run(fifo::random_init);
}

#[test]
fn fifo_rust_hdl_model_keeps_the_sequence() {
    run(fifo::rust_hdl_model);
}

#[test]
fn fifo_emission_is_lint_clean_and_deterministic() {
    for depth in [2, 3, 640, pacer_depth(1280), MAX_DEPTH] {
        let a = emit_fifo(depth).unwrap();
        assert_eq!(a, emit_fifo(depth).unwrap());
        assert_lint_clean(&a);
    }
    assert!(StreamFifo::new(1).is_err());
    assert!(StreamFifo::new(MAX_DEPTH + 1).is_err());
}

#[test]
fn fifo_640_synthesises_to_block_ram() {
    let r = yosys_synth_xc7(&emit_fifo(640).unwrap()).unwrap();
    println!("FIFO depth 640 yosys synth_xilinx cells: {:?}", r.cells);
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    let brams = r.count("RAMB18E1") + r.count("RAMB36E1");
    assert!(brams >= 1, "storage not in block RAM: {:?}", r.cells);
    assert!(
        !r.cells
            .keys()
            .any(|k| k.starts_with("RAM32") || k.starts_with("RAM64") || k.starts_with("RAM128")),
        "LUTRAM used: {:?}",
        r.cells
    );
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}
