//! The cost-volume unit (CVC): its regressions against the golden model
//! (`dwt_stereo::regress::blocks::cvc`, also run by `dwt-stereo regress`),
//! emission (one CCU module for all dmax units, lint), parameter checks and
//! synthesis.

mod common;

use common::*;
use dwt_stereo::regress::blocks::cvc::{self, emit_cvc, other_params, paper};
use dwt_stereo::rtl::cvc::CvcParamError;
use dwt_stereo::rtl::{cost_vector_bits, Cvc};
use dwt_stereo::sim::yosys_synth_xc7;

#[test]
fn cvc_dmax4_row_of_3() {
    run(cvc::dmax4_w3);
}

#[test]
fn cvc_dmax4_row_of_4() {
    run(cvc::dmax4_w4);
}

#[test]
fn cvc_dmax16_row_of_16() {
    run(cvc::dmax16_w16);
}

#[test]
fn cvc_dmax16_row_of_50() {
    run(cvc::dmax16_w50);
}

#[test]
fn cvc_dmax20_not_a_power_of_two() {
    run(cvc::dmax20_w20);
}

#[test]
fn cvc_dmax20_other_cost_constants() {
    run(cvc::dmax20_w45_other_params);
}

#[test]
fn cvc_dmax64_row_of_64() {
    run(cvc::dmax64_w64);
}

#[test]
fn cvc_dmax64_row_of_1280() {
    run(cvc::dmax64_w1280);
}

#[test]
fn cvc_random_initial_values_are_reset() {
    run(cvc::random_init);
}

#[test]
fn cvc_resynchronises_on_frame_start() {
    run(cvc::resync);
}

#[test]
fn cvc_emits_one_ccu_module_and_is_lint_clean() {
    let d = emit_cvc(1280, 64, &paper()).unwrap();
    assert_eq!(d, emit_cvc(1280, 64, &paper()).unwrap());
    assert_lint_clean(&d);
    let ccus: Vec<_> = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("module cvc_ccu ") || m.name.contains("ccu"))
        .filter(|m| m.name == "cvc_ccu")
        .collect();
    assert_eq!(
        ccus.len(),
        1,
        "modules: {:?}",
        d.modules().iter().map(|m| &m.name).collect::<Vec<_>>()
    );
    assert_eq!(ccus[0].instances, 64);
    // No other module is a CCU under another name.
    let bodies_with_abs: usize = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("t_col"))
        .count();
    assert_eq!(bodies_with_abs, 1);
    assert_eq!(d.port("out_data").map(|p| p.width), Some(512));
    assert_eq!(d.port("in_data").map(|p| p.width), Some(82));
    for (w, dmax) in [(4, 4), (45, 20)] {
        assert_lint_clean(&emit_cvc(w, dmax, &other_params()).unwrap());
    }
}

#[test]
fn cvc_rejects_bad_parameters() {
    let p = paper();
    assert_eq!(
        Cvc::<{ cost_vector_bits(16) }>::new(100, 8, &p).err(),
        Some(CvcParamError::VectorWidth { v: 128, dmax: 8 })
    );
    assert!(matches!(
        Cvc::<{ cost_vector_bits(1) }>::new(100, 1, &p),
        Err(CvcParamError::Dmax { .. })
    ));
    assert!(matches!(
        Cvc::<{ cost_vector_bits(4) }>::new(0, 4, &p),
        Err(CvcParamError::Width { .. })
    ));
    let mut big = p;
    big.grad_shift = 7; // (4 << 7) > 255
    assert!(matches!(
        Cvc::<{ cost_vector_bits(4) }>::new(10, 4, &big),
        Err(CvcParamError::CostRange { .. })
    ));
    big.grad_shift = 40; // no overflow panic either
    assert!(Cvc::<{ cost_vector_bits(4) }>::new(10, 4, &big).is_err());
}

fn synthesis_check(w: usize, dmax: usize) {
    let r = yosys_synth_xc7(&emit_cvc(w, dmax, &paper()).unwrap()).unwrap();
    println!(
        "CVC W={w} dmax={dmax} yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
    // every CCU keeps its two register stages (42 bits): nothing was
    // optimised away by accident
    assert!(r.ffs() >= 42 * dmax as u64, "{:?}", r.cells);
}

#[test]
fn cvc_dmax8_synthesises_without_latches_or_dsps() {
    synthesis_check(1280, 8);
}

/// The dmax = 64 cell counts for the report (about a minute of yosys):
/// `cargo test --release --test cvc -- --ignored --nocapture`.
#[test]
#[ignore = "about a minute of yosys; run with --ignored for the dmax=64 numbers"]
fn cvc_dmax64_synthesis_report() {
    synthesis_check(1280, 64);
}
