//! The LR check + fill block: its regressions against the golden model
//! (`dwt_stereo::regress::blocks::lrcheck`, also run by `dwt-stereo
//! regress`), emission (lint, determinism) and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::regress::blocks::lrcheck::{self, emit_lr};
use dwt_stereo::rtl::LrCheckFill;
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn lrcheck_64_wide_odd_height() {
    run(lrcheck::odd_64x33);
}

#[test]
fn lrcheck_96_wide_even_height() {
    run(lrcheck::even_96x40);
}

#[test]
fn lrcheck_single_pixel_edges() {
    run(lrcheck::single_pixel_edges);
}

#[test]
fn lrcheck_1280_wide() {
    run(lrcheck::wide_1280);
}

#[test]
fn lrcheck_resynchronises_on_frame_start() {
    run(lrcheck::resync);
}

#[test]
fn lrcheck_random_initial_values_are_reset() {
    run(lrcheck::random_init);
}

#[test]
fn lrcheck_rust_hdl_model_matches_golden() {
    run(lrcheck::rust_hdl_model);
}

#[test]
fn lrcheck_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        let a = emit_lr(w, h).unwrap();
        assert_eq!(a, emit_lr(w, h).unwrap());
        assert_lint_clean(&a);
    }
    assert!(LrCheckFill::new(0, 4).is_err());
    assert!(LrCheckFill::new(4097, 4).is_err());
}

#[test]
fn lrcheck_1280_row_buffers_are_block_ram() {
    let r = yosys_synth_xc7(&emit_lr(1280, 720).unwrap()).expect("yosys runs");
    println!(
        "LR check W=1280 H=720 yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    // dR row (1280x8) and three 1280x9 ring slots: one RAMB18E1 each
    let bram18 = r.count("RAMB18E1") + 2 * r.count("RAMB36E1");
    assert!(bram18 >= 4, "row buffers not in block RAM: {:?}", r.cells);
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
}
