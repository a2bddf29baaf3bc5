//! The AXI4-Stream rules, proven with yosys-smtbmc (bounded model checking,
//! Yices 2; see `dwt_stereo::flows::formal`): (a) valid and payload hold until the
//! handshake on every block's output, (b) the register slice and the pacer
//! FIFO (through its RAM) lose, duplicate and reorder no beat, (c) the frame
//! sync never emits more than W*H beats a frame. Proofs that must fail (a
//! 1-beat frame bound on a slice, a FIFO read back in the wrong bit order)
//! check that failures are caught and give a VCD.

use std::path::PathBuf;

use dwt_stereo::flows::formal::{proofs, slice_design, Conservation, Proof, Solver, StreamPorts};

/// Cycles each proof checks from reset (reset cycle included).
const DEPTH: usize = 20;

fn work_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dwt-stereo-formal-{}", std::process::id()));
    d.join(name.replace(|c: char| !c.is_ascii_alphanumeric(), "_"))
}

#[test]
fn formal_stream_rules_hold_on_every_block() {
    let mut failed = vec![];
    for p in proofs(DEPTH).expect("proof catalogue") {
        let o = p
            .run(&work_dir(&p.name), Solver::Yices)
            .unwrap_or_else(|e| panic!("{}: {e}", p.name));
        println!(
            "{:32} depth {:3} {:6.1} s {}",
            o.name,
            o.depth,
            o.seconds,
            if o.passed { "PASSED" } else { "FAILED" }
        );
        if !o.passed {
            failed.push(format!(
                "{} (trace: {:?})\n{}",
                o.name,
                o.vcd,
                o.log.lines().rev().take(8).collect::<Vec<_>>().join("\n")
            ));
        }
    }
    assert!(failed.is_empty(), "proofs failed:\n{}", failed.join("\n\n"));
}

#[test]
fn formal_a_false_property_fails_with_a_counterexample_vcd() {
    // A slice passes frames of any length, so a bound of one beat a frame
    // must be violated by the second beat without sof.
    let mut input = StreamPorts::block_input(&["in_eol", "in_data"]);
    input.sof = Some("in_sof".into());
    let p = Proof {
        name: "slice, wrong 1-beat frame bound".into(),
        design: slice_design(8).expect("slice emits"),
        clock: "clock".into(),
        reset_n: "reset_n".into(),
        inputs: vec![input],
        outputs: vec![StreamPorts::block_output(&["out_data"])],
        conservation: Some(Conservation::Slice),
        frame_beats: Some(1),
        depth: 12,
        timeout: std::time::Duration::from_secs(300),
    };
    let o = p.run(&work_dir(&p.name), Solver::Yices).expect("runs");
    assert!(!o.passed, "a false property passed:\n{}", o.log);
    let vcd = o.vcd.expect("a failing proof gives a VCD");
    let text = std::fs::read_to_string(&vcd).expect("VCD readable");
    assert!(
        text.contains("$var") && text.contains("out_valid"),
        "VCD: {text:.400}"
    );
}

#[test]
fn formal_fifo_conservation_catches_a_wrong_beat() {
    // The FIFO's output read with sof and data swapped is a FIFO that
    // scrambles its beats: the tracked beat must differ from what left.
    let mut p = proofs(12)
        .expect("catalogue")
        .into_iter()
        .find(|p| p.name.starts_with("pacer FIFO"))
        .expect("the FIFO proof");
    assert!(matches!(p.conservation, Some(Conservation::Fifo { .. })));
    p.name = "fifo, scrambled output".into();
    p.outputs[0].payload.reverse();
    let o = p.run(&work_dir(&p.name), Solver::Yices).expect("runs");
    assert!(!o.passed, "a scrambled FIFO passed (b):\n{}", o.log);
    assert!(o.vcd.is_some(), "a failing proof gives a VCD");
}

#[test]
fn formal_the_wrapper_names_every_rule() {
    let p = &proofs(DEPTH).expect("catalogue")[0];
    let w = p.wrapper().expect("wrapper");
    assert!(w.contains("assume (!reset_n)"));
    assert!(w.contains(".ASSUME(1)") && w.contains(".ASSUME(0)"));
    assert!(w.contains("assert (out_valid == (inside != 8'd0))"));
    let mut bad = p.clone();
    bad.outputs[0].valid = "no_such_port".into();
    let e = bad.wrapper().expect_err("unknown port");
    assert!(e.to_string().contains("no_such_port"), "{e}");
}
