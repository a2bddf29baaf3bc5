//! The cost-volume filter (shared guidance statistics, one guided filter
//! per disparity in time-shared lanes): its regressions against the golden
//! model (`dwt_stereo::regress::blocks::gif`, also run by `dwt-stereo
//! regress`), lint, and the lanes' shared definitions.

mod common;

use common::*;
use dwt_stereo::model::boxfilter::Window;
use dwt_stereo::regress::blocks::gif::{self, emit_cvf, Point, PAPER_FORMAT};
use dwt_stereo::rtl::dsp::Multipliers;

#[test]
fn cvf_paper_shared_lanes() {
    run(gif::paper_shared);
}

#[test]
fn cvf_paper_with_18x18_multipliers() {
    run(gif::paper_mult18);
}

#[test]
fn cvf_paper_single_lanes_with_18x18_multipliers() {
    run(gif::paper_single_mult18);
}

#[test]
fn cvf_paper_single_lanes() {
    run(gif::paper_single);
}

#[test]
fn cvf_odd_dmax_r1() {
    run(gif::odd_dmax_r1);
}

#[test]
fn cvf_r4_eps65535() {
    run(gif::r4_eps65535);
}

#[test]
fn cvf_r4_eps1_dual_path() {
    run(gif::r4_eps1_dual);
}

#[test]
fn cvf_wide_window_two_views() {
    run(gif::wide_views);
}

#[test]
fn cvf_tall_window() {
    run(gif::tall_3x7);
}

#[test]
fn cvf_tall_window_with_18x18_multipliers() {
    run(gif::tall_3x7_mult18);
}

#[test]
fn cvf_random_initial_state() {
    run(gif::random_init);
}

#[test]
fn cvf_is_lint_clean_and_shares_one_lane_definition() {
    let d = emit_cvf(Point {
        w: 64,
        h: 16,
        dmax: 16,
        win: Window::square(3),
        eps: 1,
        fmt: PAPER_FORMAT,
        cost_max: 85,
        views: 1,
        t: 2,
        mul: Multipliers::Dsp48e1,
    })
    .unwrap();
    assert_lint_clean(&d);
    // Every lane block is defined once and instanced per lane (8 lanes).
    for unit in ["coef", "col2", "outs", "col", "row1"] {
        let m = d
            .modules()
            .iter()
            .find(|m| m.name == format!("cost_volume_filter_{unit}"))
            .unwrap_or_else(|| {
                panic!(
                    "no module for {unit}: {:?}",
                    d.modules().iter().map(|m| &m.name).collect::<Vec<_>>()
                )
            });
        assert!(m.instances >= 8, "{} has {} instances", m.name, m.instances);
    }
}

/// On 18 x 18 multipliers every product is an instantiated MULT18X18D with
/// its input and output registers on (`vendor::lattice::mult18`), two for an
/// `a` wider than 18 bits (`mult18_mul_add_split`), one for the others; no
/// product is left to inference, and the design is lint-clean with the
/// primitive's simulation model.
#[test]
fn cvf_on_18x18_multipliers_splits_the_wide_products() {
    let point = |mul| Point {
        w: 32,
        h: 12,
        dmax: 4,
        win: Window::square(3),
        eps: 1,
        fmt: PAPER_FORMAT,
        cost_max: 85,
        views: 1,
        t: 2,
        mul,
    };
    let module = |d: &dwt_stereo::hdl::Design, name: &str| {
        d.modules()
            .iter()
            .find(|m| m.name == format!("cost_volume_filter_{name}"))
            .map(|m| (m.instances, m.text.clone()))
    };
    let count = |d: &dwt_stereo::hdl::Design, name: &str| module(d, name).map_or(0, |m| m.0);
    let wide = emit_cvf(point(Multipliers::Dsp48e1)).unwrap();
    let narrow = emit_cvf(point(Multipliers::Mult18x18)).unwrap();
    assert_lint_clean(&narrow);
    assert_eq!(count(&wide, "dsp_mul_add_split"), 0);
    assert_eq!(count(&wide, "mult18_mul_add"), 0);
    assert_eq!(
        count(&narrow, "dsp_mul_add") + count(&narrow, "dsp_mul_add_split"),
        0
    );
    let (split, whole) = (
        count(&narrow, "mult18_mul_add_split"),
        count(&narrow, "mult18_mul_add"),
    );
    assert!(split > 0 && whole > 0, "split {split}, whole {whole}");
    assert_eq!(split + whole, count(&wide, "dsp_mul_add"));
    for (name, blocks) in [("mult18_mul_add_split", 2), ("mult18_mul_add", 1)] {
        let text = module(&narrow, name).unwrap().1;
        assert_eq!(text.matches("MULT18X18D #(").count(), blocks, "{name}");
        for reg in ["REG_INPUTA_CLK", "REG_INPUTB_CLK", "REG_OUTPUT_CLK"] {
            assert_eq!(
                text.matches(&format!(".{reg}(\"CLK0\")")).count(),
                blocks,
                "{name} {reg}"
            );
        }
        let code = text.lines().filter(|l| !l.trim_start().starts_with("//"));
        assert!(
            code.clone().all(|l| !l.contains(" * ")),
            "{name} infers a product"
        );
    }
}

/// The enables' copies (`rtl::stall`): one per four lanes on a Xilinx part,
/// one per lane on an ECP5, plus the controller's and the row buffers'. On
/// an ECP5 the a, bs row buffers have an output register, and the row
/// buffers that are never read where written say so (`no_rw_check`).
#[test]
fn cvf_enable_copies_per_family() {
    let copies = |mul| {
        let d = emit_cvf(Point {
            w: 32,
            h: 12,
            dmax: 16,
            win: Window::square(3),
            eps: 1,
            fmt: PAPER_FORMAT,
            cost_max: 85,
            views: 1,
            t: 2,
            mul,
        })
        .unwrap();
        let stall = d
            .modules()
            .iter()
            .find(|m| m.name.ends_with("_stall"))
            .unwrap();
        let registered_rows = d
            .modules()
            .iter()
            .filter(|m| m.name.contains("lane_ram_sdp_reg_"))
            .map(|m| m.instances)
            .sum::<usize>();
        let disjoint = d
            .modules()
            .iter()
            .filter(|m| m.text.contains("no_rw_check"))
            .map(|m| m.instances)
            .sum::<usize>();
        (
            stall.instances,
            stall.text.contains("c_spare_0"),
            registered_rows,
            disjoint,
        )
    };
    // dmax 16 on 2-way lanes: 8 lanes; the C-D spare, the registered a, bs
    // rows (2 ry = 6 of them) and the row buffers mapped without read-first
    // emulation (those 6, the column sums, both centre rows and the p
    // history with its spare slot) only where each lane has its own copy
    // (`rtl::stall::spare_before_d`).
    assert_eq!(copies(Multipliers::Dsp48e1), (8 / 4 + 2, false, 0, 0));
    assert_eq!(copies(Multipliers::Mult18x18), (8 + 2, true, 6, 10));
}
