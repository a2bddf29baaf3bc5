//! The Verilator harness and its driver: random initial values really are
//! random, stalls really happen, builds are cached, traces are written, and
//! tool problems come back as clear errors.

mod common;

use common::*;
use dwt_stereo::hdl::emit;
use dwt_stereo::rtl::Reg;
use dwt_stereo::sim::{build, find_tool, BuildOptions, Channel, RunOptions, SimError, StreamSpec};
use rust_hdl::prelude::*;

/// A register straight to the output, a pass-through stream stage.
#[derive(LogicBlock, Default)]
struct Probe {
    pub clock: Signal<In, Clock>,
    pub d: Signal<In, Bits<16>>,
    pub q: Signal<Out, Bits<16>>,
    r: Reg<Bits<16>>,
}

impl Logic for Probe {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, r);
        self.r.d.next = self.d.val();
        self.q.next = self.r.q.val();
    }
}

fn probe_spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["d"]),
        output: Channel::cycle(&["q"]),
    }
}

#[test]
fn x_seed_gives_random_initial_values() {
    let d = emit(&mut Probe::default(), "probe", "test").unwrap();
    let mut o = build_opts();
    o.x_unique = true;
    let sim = build(&d, &probe_spec(), &o).unwrap();
    let first = |x_seed| {
        let opts = RunOptions {
            x_seed,
            reset_cycles: 0,
            drain_cycles: 0,
            ..RunOptions::default()
        };
        sim.run(&[vec![5], vec![6]], 0, &opts).unwrap().outputs
    };
    // Without a seed registers start at 0; then the pipeline delay shows.
    assert_eq!(first(None), [vec![0], vec![5]]);
    let seeded: Vec<u64> = (1..=4).map(|s| first(Some(s))[0][0]).collect();
    assert!(seeded.iter().any(|&v| v != 0), "{seeded:?}");
    assert!(seeded.windows(2).any(|w| w[0] != w[1]), "{seeded:?}");
    // same seed, same values
    assert_eq!(first(Some(3)), first(Some(3)));
    assert!(matches!(
        build(&d, &probe_spec(), &build_opts()).unwrap().run(
            &[vec![1]],
            0,
            &RunOptions {
                x_seed: Some(1),
                ..RunOptions::default()
            }
        ),
        Err(SimError::Ports(_))
    ));
}

#[test]
fn builds_are_cached_and_keyed_by_the_design() {
    let d = emit(&mut Probe::default(), "probe", "cache test A").unwrap();
    let a = build(&d, &probe_spec(), &build_opts()).unwrap();
    let again = build(&d, &probe_spec(), &build_opts()).unwrap();
    assert!(
        !again.freshly_built,
        "second build of the same design recompiled"
    );
    assert_eq!(a.dir(), again.dir());
    // A different header is different Verilog: a different cache entry.
    let d2 = emit(&mut Probe::default(), "probe", "cache test B").unwrap();
    let b = build(&d2, &probe_spec(), &build_opts()).unwrap();
    assert_ne!(a.dir(), b.dir());
}

#[test]
fn trace_writes_an_fst() {
    let d = emit(&mut Probe::default(), "probe", "trace test").unwrap();
    let mut o = build_opts();
    o.trace = true;
    let sim = build(&d, &probe_spec(), &o).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("wave.fst");
    let opts = RunOptions {
        trace: Some(f.clone()),
        reset_cycles: 0,
        ..RunOptions::default()
    };
    sim.run(&[vec![1], vec![2], vec![3]], 0, &opts).unwrap();
    assert!(std::fs::metadata(&f).unwrap().len() > 0);
}

/// Valid/ready register slice (one entry), for the stream-mode harness.
#[derive(LogicBlock, Default)]
struct Slice {
    pub clock: Signal<In, Clock>,
    pub reset: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_data: Signal<In, Bits<16>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_data: Signal<Out, Bits<16>>,
    full: Reg<Bit>,
    data: Reg<Bits<16>>,
}

impl Logic for Slice {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, full, data);
        self.in_ready.next = !self.full.q.val() || self.out_ready.val();
        if self.in_ready.val() {
            self.full.d.next = self.in_valid.val();
            self.data.d.next = self.in_data.val();
        }
        if self.reset.val() {
            self.full.d.next = false;
        }
        self.out_valid.next = self.full.q.val();
        self.out_data.next = self.data.q.val();
    }
}

#[test]
fn stream_mode_stalls_and_keeps_order() {
    let d = emit(&mut Slice::default(), "slice", "test").unwrap();
    assert_lint_clean(&d);
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: Some(dwt_stereo::sim::Reset {
            port: "reset".into(),
            active_high: true,
        }),
        input: Channel::handshake("in_valid", "in_ready", &["in_data"]),
        output: Channel::handshake("out_valid", "out_ready", &["out_data"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let ins: Vec<Vec<u64>> = (0..500).map(|k| vec![(k * 7919) % 65536]).collect();
    let free = sim.run(&ins, ins.len(), &RunOptions::default()).unwrap();
    assert_eq!(free.outputs, ins);
    let opts = RunOptions {
        seed: 5,
        idle: 0.4,
        backpressure: 0.4,
        ..RunOptions::default()
    };
    let stalled = sim.run(&ins, ins.len(), &opts).unwrap();
    assert_eq!(stalled.outputs, ins);
    assert!(
        stalled.cycles > free.cycles + 200,
        "stalls did not slow the run: {} vs {}",
        stalled.cycles,
        free.cycles
    );
    // Asking for more outputs than the design gives is a timeout error.
    let short = RunOptions {
        max_cycles: 2000,
        ..RunOptions::default()
    };
    match sim.run(&ins, ins.len() + 1, &short) {
        Err(SimError::Run { log, .. }) => assert!(log.contains("timeout"), "{log}"),
        other => panic!("expected a timeout, got {other:?}"),
    }
    // And a wrong port name is caught before Verilator runs.
    let mut bad = spec.clone();
    bad.output.fields = vec!["nope".into()];
    assert!(matches!(
        build(&d, &bad, &build_opts()),
        Err(SimError::Ports(_))
    ));
}

/// Custom Verilog with a syntax error: Verilator's own message must come back.
#[derive(LogicBlock, Default)]
struct Broken {
    pub clock: Signal<In, Clock>,
    pub q: Signal<Out, Bit>,
}

impl Logic for Broken {
    fn update(&mut self) {}
    fn connect(&mut self) {
        self.q.connect();
    }
    fn hdl(&self) -> Verilog {
        Verilog::Custom("always @(posedge clock) q <= ;\n".into())
    }
}

#[test]
fn verilator_errors_are_reported() {
    let d = emit(&mut Broken::default(), "broken", "test").unwrap();
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&[]),
        output: Channel::cycle(&["q"]),
    };
    match build(&d, &spec, &build_opts()) {
        Err(e @ SimError::ToolFailed { .. }) => {
            let msg = e.to_string();
            assert!(
                msg.contains("verilator failed") && msg.contains("%Error"),
                "{msg}"
            );
            assert!(msg.contains("broken.v"), "{msg}");
        }
        other => panic!("expected a Verilator failure, got {other:?}"),
    }
}

#[test]
fn missing_tools_name_their_package() {
    let e = find_tool("dwt-stereo-no-such-tool", "no-such-package").unwrap_err();
    assert!(matches!(e, SimError::ToolMissing { .. }));
    assert!(
        e.to_string().contains("apt-get install no-such-package"),
        "{e}"
    );
    // the real ones are installed on this machine (CI installs them too)
    find_tool("verilator", "verilator").unwrap();
    find_tool("yosys", "yosys").unwrap();
    let _ = BuildOptions::new("x");
}
