//! Whole-core regressions: the generated core, simulated in Verilator, must
//! give exactly the golden model's disparity for every pixel: synthetic
//! pairs (textured planes at known depths, constant, ramps, random, stripes),
//! frames back to back with no gap, random input gaps with random output
//! backpressure, random initial register values, an odd frame height, and
//! input framing errors (a cut frame is padded with zeros, then the core is
//! back in sync), the right-guided + edge-aware core, and a non-square
//! 15 x 5 guided-filter window. The cases are `dwt_stereo::regress::core`'s,
//! which `dwt-stereo regress` runs too. Small frames keep the suite fast;
//! full-size cores are exercised by `dwt-stereo simulate` / `eval --engine
//! rtl` / `regress --data` on real data.

mod common;

use common::*;
use dwt_stereo::app::corerun::emit_core;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::regress;

#[test]
fn core_frames_back_to_back_and_with_stalls() {
    run(regress::core::back_to_back_and_stalls);
}

#[test]
fn core_odd_height_and_random_initial_state() {
    run(regress::core::odd_height_random_init);
}

#[test]
fn core_resynchronises_after_a_cut_frame() {
    run(regress::core::cut_frame_resync);
}

#[test]
fn core_right_guided_edge_aware_back_to_back_and_with_stalls() {
    run(regress::core::right_guided_edge_aware_stalls);
}

#[test]
fn core_right_guided_edge_aware_odd_height_and_random_initial_state() {
    run(regress::core::right_guided_edge_aware_random_init);
}

#[test]
fn core_with_a_15x5_window_equals_the_model() {
    run(regress::core::window_15x5);
}

#[test]
fn core_is_lint_clean_deterministic_and_deduplicated() {
    let c = CoreConfig {
        name: "core64_1280x720".into(),
        dmax: 64,
        width: 1280,
        height: 720,
        ..CoreConfig::paper()
    };
    let a = emit_core(&c).unwrap();
    assert_lint_clean(&a);
    assert_eq!(a.concatenated(), emit_core(&c).unwrap().concatenated());
    // 64 disparities in 32 two-way lanes: one definition of the lane units.
    let coef = a
        .modules()
        .iter()
        .filter(|m| m.instances == 32 && m.name.ends_with("_coef_unit"))
        .count();
    assert_eq!(
        coef,
        1,
        "{:?}",
        a.modules().iter().map(|m| &m.name).collect::<Vec<_>>()
    );
    // One module per block type, whatever dmax is, and no module
    // is a bare register: registers are written in their parents.
    let small = emit_core(&CoreConfig {
        name: "core16_1280x720".into(),
        dmax: 16,
        ..c.clone()
    })
    .unwrap();
    assert_eq!(a.modules().len(), small.modules().len());
    assert!(a.modules().len() <= 45, "{} modules", a.modules().len());
    for m in a.modules() {
        let body = m.text.split_once("\n);\n").map_or("", |(_, b)| b);
        let logic: Vec<&str> = body
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with("//"))
            .collect();
        assert_ne!(
            logic,
            [
                "always @(posedge clock) begin",
                "q <= d;",
                "end",
                "endmodule"
            ],
            "{} is a bare register",
            m.name
        );
    }
}
