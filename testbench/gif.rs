//! The cost-volume filter (shared guidance statistics, one GIFU per
//! disparity): its regressions against the golden model
//! (`dwt_stereo::regress::blocks::gif`, also run by `dwt-stereo regress`),
//! and lint with one shared GIFU definition.

mod common;

use common::*;
use dwt_stereo::regress::blocks::gif::{self, emit_cvf, Point};

#[test]
fn cvf_paper_point() {
    run(gif::paper_point);
}

#[test]
fn cvf_r1_eps64_fa8() {
    run(gif::r1_eps64_fa8);
}

#[test]
fn cvf_r4_eps65535_fa12() {
    run(gif::r4_eps65535_fa12);
}

#[test]
fn cvf_random_initial_state() {
    run(gif::random_init);
}

#[test]
fn cvf_is_lint_clean_and_shares_one_gifu_definition() {
    let d = emit_cvf(Point {
        w: 64,
        h: 16,
        dmax: 16,
        r: 3,
        eps: 1,
        fa: 10,
    })
    .unwrap();
    assert_lint_clean(&d);
    let coef = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("a * b") && m.name.contains("mul"))
        .count();
    assert!(coef <= 8, "multiplier definitions: {coef}");
    for m in d.modules() {
        assert!(m.instances >= 1);
    }
    let per_d = d
        .modules()
        .iter()
        .filter(|m| m.instances >= 16)
        .map(|m| m.name.clone())
        .collect::<Vec<_>>();
    assert!(!per_d.is_empty(), "no module shared by the 16 disparities");
}
