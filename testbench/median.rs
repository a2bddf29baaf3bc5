//! The 3x3 median block: its regressions against the golden model
//! (`dwt_stereo::regress::blocks::median`, also run by `dwt-stereo
//! regress`), emission (lint, determinism) and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::regress::blocks::median::{self, emit_median, emit_median_of};
use dwt_stereo::rtl::Median3;
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn median_64_wide_odd_height() {
    run(median::odd_64x33);
}

#[test]
fn median_96_wide_even_height() {
    run(median::even_96x40);
}

#[test]
fn median_single_pixel_edges() {
    run(median::single_pixel_edges);
}

#[test]
fn median_with_one_compare_level_64_wide_odd_height() {
    run(median::one_level_64x33);
}

#[test]
fn median_with_one_compare_level_single_pixel_edges() {
    run(median::one_level_edges);
}

#[test]
fn median_1280_wide() {
    run(median::wide_1280);
}

#[test]
fn median_resynchronises_on_frame_start() {
    run(median::resync);
}

#[test]
fn median_random_initial_values_are_reset() {
    run(median::random_init);
}

#[test]
fn median_rust_hdl_model_matches_golden() {
    run(median::rust_hdl_model);
}

#[test]
fn median_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        for one_level in [false, true] {
            let a = emit_median_of(w, h, one_level).unwrap();
            assert_eq!(a, emit_median_of(w, h, one_level).unwrap());
            assert_lint_clean(&a);
        }
    }
    assert!(Median3::new(0, 4).is_err());
    assert!(Median3::new(4, 4097).is_err());
}

#[test]
fn median_1280_line_buffers_are_block_ram() {
    let r = yosys_synth_xc7(&emit_median(1280, 720).unwrap()).expect("yosys runs");
    println!(
        "median W=1280 H=720 yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    // two 1280x8 line buffers: one RAMB18E1 each (or one shared RAMB36E1)
    let bram18 = r.count("RAMB18E1") + 2 * r.count("RAMB36E1");
    assert!(bram18 >= 2, "line buffers not in block RAM: {:?}", r.cells);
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
    // the network is 19 8-bit compare-and-select units plus counters: a few
    // hundred LUTs, far from the 20 Kbit of line buffer in LUTs
    assert!(r.luts() < 1000, "{} LUTs: {:?}", r.luts(), r.cells);
}
