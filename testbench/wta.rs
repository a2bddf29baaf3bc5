//! The winner-take-all block: its regressions against the golden model
//! (`dwt_stereo::regress::blocks::wta`, also run by `dwt-stereo regress`),
//! emission (lint, port widths), parameter checks and synthesis.

mod common;

use common::*;
use dwt_stereo::regress::blocks::wta::{self, emit_wta};
use dwt_stereo::rtl::wta::WtaParamError;
use dwt_stereo::rtl::{q_vector_bits, WinnerTakeAll};
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn wta_dmax4_row_of_4() {
    run(wta::dmax4_w4);
}

#[test]
fn wta_dmax4_row_of_37() {
    run(wta::dmax4_w37);
}

#[test]
fn wta_dmax2_smallest_tree() {
    run(wta::dmax2_w2);
}

#[test]
fn wta_dmax16_row_of_16() {
    run(wta::dmax16_w16);
}

#[test]
fn wta_dmax16_row_of_50() {
    run(wta::dmax16_w50);
}

#[test]
fn wta_dmax20_not_a_power_of_two() {
    run(wta::dmax20_w20);
}

#[test]
fn wta_dmax20_row_of_45() {
    run(wta::dmax20_w45);
}

#[test]
fn wta_dmax64_row_of_64() {
    run(wta::dmax64_w64);
}

#[test]
fn wta_dmax64_row_of_200() {
    run(wta::dmax64_w200);
}

#[test]
fn wta_resynchronises_on_frame_start() {
    run(wta::resync);
}

#[test]
fn wta_rust_hdl_model_matches_golden() {
    run(wta::rust_hdl_model);
}

#[test]
fn wta_emission_is_lint_clean() {
    for (w, dmax) in [(1280, 64), (45, 20), (4, 4), (2, 2)] {
        let d = emit_wta(w, dmax).unwrap();
        assert_eq!(d, emit_wta(w, dmax).unwrap());
        assert_lint_clean(&d);
        assert_eq!(d.port("in_data").map(|p| p.width), Some(16 * dmax));
        assert_eq!(d.port("out_data").map(|p| p.width), Some(16));
    }
}

#[test]
fn wta_rejects_bad_parameters() {
    assert_eq!(
        WinnerTakeAll::<{ q_vector_bits(16) }>::new(100, 8).err(),
        Some(WtaParamError::VectorWidth { v: 256, dmax: 8 })
    );
    assert!(matches!(
        WinnerTakeAll::<{ q_vector_bits(1) }>::new(100, 1),
        Err(WtaParamError::Dmax { .. })
    ));
    // rows narrower than dmax: the config forbids them, and so does the block
    assert!(matches!(
        WinnerTakeAll::<{ q_vector_bits(16) }>::new(15, 16),
        Err(WtaParamError::Width { .. })
    ));
    assert!(WinnerTakeAll::<{ q_vector_bits(16) }>::new(4097, 16).is_err());
    let b = WinnerTakeAll::<{ q_vector_bits(20) }>::new(45, 20).unwrap();
    assert_eq!((b.lag(), b.tree_levels()), (19, 5));
}

fn synthesis_check(w: usize, dmax: usize) {
    let r = yosys_synth_xc7(&emit_wta(w, dmax).unwrap()).unwrap();
    println!(
        "WTA W={w} dmax={dmax} yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}

#[test]
fn wta_dmax8_synthesises_without_latches_or_dsps() {
    synthesis_check(1280, 8);
}

/// The dmax = 64 cell counts for the report:
/// `cargo test --release --test wta -- --ignored --nocapture`.
#[test]
#[ignore = "minutes of yosys; run with --ignored for the dmax=64 numbers"]
fn wta_dmax64_synthesis_report() {
    synthesis_check(1280, 64);
}
