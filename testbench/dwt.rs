//! The vertical Haar DWT block: its regressions against the golden model
//! (`dwt_stereo::regress::blocks::dwt`, also run by `dwt-stereo regress`),
//! emission (lint, determinism, parameter checks) and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::regress::blocks::dwt::{self, emit_dwt};
use dwt_stereo::rtl::VerticalDwt;
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn dwt_37_wide_even_height() {
    run(dwt::even_37x10);
}

#[test]
fn dwt_37_wide_odd_height() {
    run(dwt::odd_37x9);
}

#[test]
fn dwt_160_wide_even_height() {
    run(dwt::even_160x6);
}

#[test]
fn dwt_160_wide_odd_height() {
    run(dwt::odd_160x5);
}

#[test]
fn dwt_single_pixel_edges() {
    run(dwt::single_pixel_edges);
}

#[test]
fn dwt_1280_wide() {
    run(dwt::wide_1280);
}

#[test]
fn dwt_resynchronises_on_frame_start() {
    run(dwt::resync);
}

#[test]
fn dwt_random_initial_values_are_reset() {
    run(dwt::random_init);
}

#[test]
fn dwt_rust_hdl_model_matches_golden() {
    run(dwt::rust_hdl_model);
}

#[test]
fn dwt_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        let a = emit_dwt(w, h).unwrap();
        assert_eq!(a, emit_dwt(w, h).unwrap());
        assert_lint_clean(&a);
    }
    assert!(VerticalDwt::new(0, 4).is_err());
    assert!(VerticalDwt::new(4097, 4).is_err());
}

#[test]
fn dwt_1280_synthesises_to_block_ram() {
    let r = yosys_synth_xc7(&emit_dwt(1280, 720).unwrap()).unwrap();
    println!("DWT W=1280 H=720 yosys synth_xilinx cells: {:?}", r.cells);
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    let brams = r.count("RAMB18E1") + r.count("RAMB36E1");
    assert!(brams >= 1, "line buffer not in block RAM: {:?}", r.cells);
    assert!(
        !r.cells
            .keys()
            .any(|k| k.starts_with("RAM32") || k.starts_with("RAM64") || k.starts_with("RAM128")),
        "LUTRAM used: {:?}",
        r.cells
    );
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
}
