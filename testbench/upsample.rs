//! The IDWT up-sampler blocks (average and edge-aware): their regressions
//! against the golden model (`dwt_stereo::regress::blocks::upsample`, also
//! run by `dwt-stereo regress`), emission (lint, determinism) and block-RAM
//! mapping.

mod common;

use common::*;
use dwt_stereo::config::UpsampleMode::{Average, EdgeAware};
use dwt_stereo::regress::blocks::upsample::{self, emit_up};
use dwt_stereo::rtl::{UpsampleAverage, UpsampleEdgeAware};
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn upsample_64_wide_odd_height() {
    run(upsample::odd_64x33);
}

#[test]
fn upsample_96_wide_even_height() {
    run(upsample::even_96x40);
}

#[test]
fn upsample_single_pixel_edges() {
    run(upsample::single_pixel_edges);
}

#[test]
fn upsample_edge_aware_96x40() {
    run(upsample::edge_aware_96x40);
}

#[test]
fn upsample_edge_aware_2x5() {
    run(upsample::edge_aware_2x5);
}

#[test]
fn upsample_1280_wide() {
    run(upsample::wide_1280);
}

#[test]
fn upsample_resynchronises_on_frame_start() {
    run(upsample::resync);
}

#[test]
fn upsample_random_initial_values_are_reset() {
    run(upsample::random_init);
}

#[test]
fn upsample_rust_hdl_model_matches_golden() {
    run(upsample::rust_hdl_model);
}

#[test]
fn upsample_emission_is_lint_clean_and_deterministic() {
    for mode in [Average, EdgeAware] {
        for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
            let a = emit_up(mode, w, h).unwrap();
            assert_eq!(a, emit_up(mode, w, h).unwrap());
            assert_lint_clean(&a);
        }
    }
    assert!(UpsampleAverage::new(0, 4).is_err());
    assert!(UpsampleAverage::new(4, 4097).is_err());
    assert!(UpsampleEdgeAware::new(4097, 4).is_err());
}

#[test]
fn upsample_1280_ring_is_block_ram() {
    // Three 1280-deep row buffers: 16 bits (average) or 48 bits (edge-aware)
    // wide, so at least 3 RAMB36E1 / 6 RAMB18E1 of storage, and no LUTRAM.
    for (mode, min_bram18) in [(Average, 6), (EdgeAware, 12)] {
        let r = yosys_synth_xc7(&emit_up(mode, 1280, 720).unwrap()).expect("yosys runs");
        println!(
            "up-sampler ({mode:?}) W=1280 H=720 yosys synth_xilinx cells: {:?}",
            r.cells
        );
        println!("LUTs {} FFs {}", r.luts(), r.ffs());
        let bram18 = r.count("RAMB18E1") + 2 * r.count("RAMB36E1");
        assert!(bram18 >= min_bram18, "ring not in block RAM: {:?}", r.cells);
        assert!(
            !r.cells.keys().any(|k| k.starts_with("RAM32")
                || k.starts_with("RAM64")
                || k.starts_with("RAM128")
                || k.starts_with("RAM256")),
            "LUTRAM used: {:?}",
            r.cells
        );
        assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
        assert!(
            !r.cells.keys().any(|k| k.starts_with("LD")),
            "latch inferred: {:?}",
            r.cells
        );
        assert!(r.luts() < 600, "{} LUTs: {:?}", r.luts(), r.cells);
    }
}
