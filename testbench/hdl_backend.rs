//! The Verilog backend: the emitted Verilog behaves like rust-hdl's own
//! simulation of the same kernel (the precedence, width and part-select traps
//! included), is lint-clean, deduplicated, deterministic, and failures come
//! back as typed errors.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, HdlError};
use dwt_stereo::rtl::Reg;
use dwt_stereo::sim::{build, Channel, RunOptions, Simulator, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

#[derive(Copy, Clone, Debug, PartialEq, LogicState)]
enum Phase {
    Idle,
    Run,
    Drain,
}

/// A kernel that walks into every trap in the field notes.
#[derive(LogicBlock)]
struct Traps {
    pub clock: Signal<In, Clock>,
    pub a: Signal<In, Bits<8>>,
    pub b: Signal<In, Bits<8>>,
    pub sel: Signal<In, Bits<3>>,
    pub s: Signal<In, Signed<8>>,
    pub t: Signal<In, Signed<8>>,
    pub y: Signal<Out, Bits<8>>,
    pub z: Signal<Out, Bits<4>>,
    pub z2: Signal<Out, Bits<4>>,
    pub n4: Signal<Out, Bits<4>>,
    pub wide: Signal<Out, Bits<16>>,
    pub flag: Signal<Out, Bit>,
    pub prec: Signal<Out, Bit>,
    pub sw: Signal<Out, Signed<12>>,
    pub ssum: Signal<Out, Signed<8>>,
    pub slt: Signal<Out, Bit>,
    pub rep: Signal<Out, Bits<8>>,
    pub rep2: Signal<Out, Bits<8>>,
    pub cased: Signal<Out, Bits<8>>,
    pub st: Signal<Out, Bits<2>>,
    pub taps: Vec<Signal<Out, Bits<8>>>,
    sum: Signal<Local, Bits<8>>,
    state: Reg<Phase>,
    acc: Reg<Bits<8>>,
    limit: Constant<Bits<8>>,
}

impl Default for Traps {
    fn default() -> Self {
        Self {
            clock: Default::default(),
            a: Default::default(),
            b: Default::default(),
            sel: Default::default(),
            s: Default::default(),
            t: Default::default(),
            y: Default::default(),
            z: Default::default(),
            z2: Default::default(),
            n4: Default::default(),
            wide: Default::default(),
            flag: Default::default(),
            prec: Default::default(),
            sw: Default::default(),
            ssum: Default::default(),
            slt: Default::default(),
            rep: Default::default(),
            rep2: Default::default(),
            cased: Default::default(),
            st: Default::default(),
            taps: (0..4).map(|_| Default::default()).collect(),
            sum: Default::default(),
            state: Default::default(),
            acc: Default::default(),
            limit: Constant::new(200.into()),
        }
    }
}

impl Logic for Traps {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, state, acc);
        self.sum.next = self.a.val() + self.b.val();
        self.y.next = self.sum.val() + 1;
        self.z.next = self.sum.val().get_bits::<4>(2);
        // part-select of an expression (a syntax error in rust-hdl's output)
        self.z2.next = (self.a.val() ^ self.b.val()).get_bits::<4>(3);
        // truncating cast of an expression
        self.n4.next = bit_cast::<4, 8>(self.a.val() + self.b.val());
        self.wide.next = bit_cast::<16, 8>(self.acc.q.val()) << 4;
        self.flag.next =
            (self.a.val() & self.b.val()) == 3 && self.a.val().get_bit(self.sel.val().index());
        // Rust reads `a & b == c` as `(a & b) == c`; Verilog would not.
        self.prec.next = self.a.val() & self.b.val() == self.sum.val();
        self.sw.next = signed_bit_cast::<12, 8>(self.s.val());
        self.ssum.next = self.s.val() + self.t.val();
        self.slt.next = self.s.val() < self.t.val();
        self.rep.next = self.a.val().replace_bit(3, self.b.val().get_bit(0));
        self.rep2.next = self.a.val().replace_bit(self.sel.val().index(), true);
        for i in 0..4 {
            self.taps[i].next = self.a.val() + self.b.val().get_bit(i);
        }
        match self.sel.val().index() {
            0 => self.cased.next = self.a.val(),
            5 => self.cased.next = self.b.val(),
            _ => self.cased.next = 0x5a.into(),
        }
        self.st.next = 0.into();
        match self.state.q.val() {
            Phase::Idle => {
                if self.a.val() > self.limit.val() {
                    self.state.d.next = Phase::Run;
                }
            }
            Phase::Run => {
                self.st.next = 1.into();
                self.acc.d.next = self.acc.q.val() + self.a.val();
                if self.acc.q.val() == 0 {
                    self.state.d.next = Phase::Drain;
                } else if self.b.val() == 7 {
                    self.state.d.next = Phase::Idle;
                }
            }
            Phase::Drain => {
                self.st.next = 2.into();
                self.state.d.next = Phase::Idle;
            }
        }
    }
}

const TRAP_OUTS: &[&str] = &[
    "y", "z", "z2", "n4", "wide", "flag", "prec", "sw", "ssum", "slt", "rep", "rep2", "cased",
    "st", "taps_0", "taps_1", "taps_2", "taps_3",
];

fn trap_outputs(t: &Traps) -> Vec<u64> {
    let s = |v: Signed<8>| to_bits(i64::try_from(v.bigint()).unwrap(), 8);
    let mut v = vec![
        t.y.val().to_u64(),
        t.z.val().to_u64(),
        t.z2.val().to_u64(),
        t.n4.val().to_u64(),
        t.wide.val().to_u64(),
        t.flag.val() as u64,
        t.prec.val() as u64,
        to_bits(i64::try_from(t.sw.val().bigint()).unwrap(), 12),
        s(t.ssum.val()),
        t.slt.val() as u64,
        t.rep.val().to_u64(),
        t.rep2.val().to_u64(),
        t.cased.val().to_u64(),
        t.st.val().to_u64(),
    ];
    v.extend(t.taps.iter().map(|x| x.val().to_u64()));
    v
}

#[test]
fn emitted_verilog_behaves_like_rust_hdl() {
    let mut t = Traps::default();
    let d = emit(&mut t, "traps", "test: traps").unwrap();
    assert_lint_clean(&d);
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["a", "b", "sel", "s", "t"]),
        output: Channel::cycle(TRAP_OUTS),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let mut rng = StdRng::seed_from_u64(3);
    let ins: Vec<Vec<u64>> = (0..2000)
        .map(|k| {
            let ext = [0u64, 255, 3, 7, 200, 201];
            let byte = |rng: &mut StdRng| {
                if k % 5 == 0 {
                    ext[rng.gen_range(0..ext.len())]
                } else {
                    rng.gen_range(0..256)
                }
            };
            // rust-hdl 0.46's own signed_bit_cast recurses forever on the
            // minimum value (-128 = 0x80), so the reference cannot take it.
            let s = match byte(&mut rng) {
                0x80 => 0x81,
                v => v,
            };
            vec![
                byte(&mut rng),
                byte(&mut rng),
                rng.gen_range(0..8),
                s,
                byte(&mut rng),
            ]
        })
        .collect();
    let got = verilated_outputs(&sim, &ins);

    // The same stimulus through rust-hdl's own simulation of the kernel.
    let want = rust_hdl_outputs(
        Traps::default(),
        &ins,
        |m| &mut m.clock,
        |m, i| {
            m.a.next = i[0].into();
            m.b.next = i[1].into();
            m.sel.next = i[2].into();
            m.s.next = Signed::<8>::from(sign_extend(i[3], 8));
            m.t.next = Signed::<8>::from(sign_extend(i[4], 8));
        },
        trap_outputs,
    );
    assert_same_stream("traps", &got, &want, |c, v| {
        let named: Vec<String> = TRAP_OUTS
            .iter()
            .zip(v)
            .map(|(n, x)| format!("{n}={x:#x}"))
            .collect();
        format!("cycle {c}, inputs {:?}: {}", ins[c], named.join(" "))
    });
}

#[test]
fn names_and_literals_are_clean() {
    let mut t = Traps::default();
    let d = emit(&mut t, "traps", "cfg").unwrap();
    for m in d.modules() {
        let body = m.text.replace("$signed(", "").replace("$unsigned(", "");
        assert!(!body.contains('$'), "`$` in {}:\n{}", m.name, m.text);
        assert!(!body.contains("__"), "`__` in {}:\n{}", m.name, m.text);
        assert!(
            !m.text.contains("32'h"),
            "32-bit literal in {}:\n{}",
            m.name,
            m.text
        );
    }
    let top = d.module("traps").unwrap();
    // literals at the operand's width, binary expressions parenthesised
    assert!(top.text.contains("y = sum + 8'd1;"), "{}", top.text);
    assert!(top.text.contains("prec = (a & b) == sum;"), "{}", top.text);
    assert!(
        top.text.contains("flag = ((a & b) == 8'd3) && a[sel];"),
        "{}",
        top.text
    );
    // sign extension, not a bare $signed
    assert!(
        top.text.contains("sw = $signed({{4{s[7]}}, s});"),
        "{}",
        top.text
    );
    // zero extension, not a mask
    assert!(
        top.text.contains("wide = {8'd0, acc_q} << 16'd4;"),
        "{}",
        top.text
    );
    // part-select of an expression through a temporary
    assert!(top.text.contains("tmp_0 = a ^ b;"), "{}", top.text);
    assert!(top.text.contains("z2 = tmp_0[6:3];"), "{}", top.text);
    assert!(top.text.contains("Phase_Drain"), "{}", top.text);
    // the header names the generator and the configuration
    assert!(top.text.starts_with(&format!(
        "// Generated by dwt-stereo {}",
        env!("CARGO_PKG_VERSION")
    )));
    assert!(top.text.contains("// cfg\n"));
}

// ------------------------------------------------------------- dedup -------

#[derive(LogicBlock, Default)]
struct Unit {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
    r: Reg<Bits<8>>,
}

impl Logic for Unit {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, r);
        self.r.d.next = self.r.q.val() + self.x.val();
        self.y.next = self.r.q.val();
    }
}

#[derive(LogicBlock)]
struct Array {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
    pub w: Signal<Out, Bits<16>>,
    units: Vec<Unit>,
    wide: Reg<Bits<16>>,
}

impl Array {
    fn new(n: usize) -> Self {
        Array {
            clock: Default::default(),
            x: Default::default(),
            y: Default::default(),
            w: Default::default(),
            units: (0..n).map(|_| Unit::default()).collect(),
            wide: Default::default(),
        }
    }
}

impl Logic for Array {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, wide);
        for i in 0..self.units.len() {
            self.units[i].clock.next = self.clock.val();
        }
        self.units[0].x.next = self.x.val();
        for i in 1..self.units.len() {
            self.units[i].x.next = self.units[i - 1].y.val();
        }
        for i in (self.units.len() - 1)..self.units.len() {
            self.y.next = self.units[i].y.val();
        }
        self.wide.d.next = bit_cast::<16, 8>(self.x.val());
        self.w.next = self.wide.q.val();
    }
}

#[test]
fn sixty_four_identical_units_give_one_definition() {
    let mut a = Array::new(64);
    let d = emit(&mut a, "array", "test").unwrap();
    let names: Vec<&str> = d.modules().iter().map(|m| m.name.as_str()).collect();
    // Unit and the top: 2 definitions for 65 instances. The registers are
    // written in place (no module is a bare `q <= d`).
    assert_eq!(names, ["array_units", "array"], "{names:?}");
    assert_eq!(d.module("array_units").unwrap().instances, 64);
    let unit = &d.module("array_units").unwrap().text;
    assert!(
        unit.contains("    reg [7:0] r_d, r_q;\n")
            && unit.contains("    always @(posedge clock) begin\n        r_q <= r_d;\n    end\n"),
        "{unit}"
    );
    let top = &d.module("array").unwrap().text;
    // The 64 units are one generate loop over packed buses, and the kernel's
    // chain one `for` loop.
    assert_eq!(top.matches("array_units units (").count(), 1, "{top}");
    assert!(
        top.contains("    reg [511:0] units_x;\n") && top.contains("    wire [511:0] units_y;\n"),
        "{top}"
    );
    assert!(
        top.contains("for (g = 0; g < 64; g = g + 1) begin : g_units")
            && top.contains(".x(units_x[g * 8 +: 8]),"),
        "{top}"
    );
    assert!(
        top.contains("for (i = 1; i < 64; i = i + 1) begin\n")
            && top.contains("units_x[i * 8 +: 8] = units_y[i * 8 - 8 +: 8];"),
        "{top}"
    );
    assert!(top.contains("y = units_y[504 +: 8];"), "{top}");
    assert!(top.contains("        wide_q <= wide_d;\n"), "{top}");
    for m in d.modules() {
        assert!(
            !m.text.contains("    q <= d;"),
            "{} is a bare register",
            m.name
        );
    }
    assert_eq!(d.modules().last().unwrap().name, "array", "top comes last");
    assert_lint_clean(&d);
}

/// Two rows of units, the second reading the first's outputs in transposed
/// pairs, and kernel-local lanes and registers.
#[derive(LogicBlock)]
struct Rows {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
    a: Vec<Unit>,
    b: Vec<Pair>,
    t: Vec<Signal<Local, Bits<8>>>,
    acc: Vec<Reg<Bits<8>>>,
}

#[derive(LogicBlock, Default)]
struct Pair {
    pub lo: Signal<In, Bits<8>>,
    pub hi: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
}

impl Logic for Pair {
    #[hdl_gen]
    fn update(&mut self) {
        self.y.next = self.lo.val() ^ self.hi.val();
    }
}

impl Logic for Rows {
    #[hdl_gen]
    fn update(&mut self) {
        for i in 0..4 {
            self.a[i].clock.next = self.clock.val();
            self.a[i].x.next = self.x.val();
            self.acc[i].clock.next = self.clock.val();
        }
        // b[i] reads a[i] and a[i + 2]: copies the units connect to directly.
        for i in 0..2 {
            self.b[i].lo.next = self.a[i].y.val();
            self.b[i].hi.next = self.a[i + 2].y.val();
        }
        for i in 0..4 {
            self.t[i].next = self.a[i].y.val() + self.x.val();
            self.acc[i].d.next = self.acc[i].q.val() + self.t[i].val();
        }
        self.y.next = self.b[0].y.val() ^ self.b[1].y.val() ^ self.acc[3].q.val();
    }
}

#[test]
fn local_lanes_are_arrays_and_copied_lanes_connect_directly() {
    let mut r = Rows {
        clock: Default::default(),
        x: Default::default(),
        y: Default::default(),
        a: (0..4).map(|_| Unit::default()).collect(),
        b: (0..2).map(|_| Pair::default()).collect(),
        t: (0..4).map(|_| Default::default()).collect(),
        acc: (0..4).map(|_| Default::default()).collect(),
    };
    let d = emit(&mut r, "rows", "test").unwrap();
    let top = &d.module("rows").unwrap().text;
    // Locals and in-place registers that no port connects are arrays.
    assert!(top.contains("    reg [7:0] t [0:3];\n"), "{top}");
    assert!(
        top.contains("    reg [7:0] acc_d [0:3], acc_q [0:3];\n"),
        "{top}"
    );
    let edge = &top[top.find("always @(posedge clock)").unwrap()..];
    let edge = &edge[..edge.find("    end\n").unwrap()];
    assert!(
        edge.contains("; i_2 < 4; ") && edge.contains("acc_q[i_2] <= acc_d[i_2];"),
        "{top}"
    );
    assert!(top.contains("t[i] = a_y[i * 8 +: 8] + x;"), "{top}");
    assert!(top.contains("acc_d[i] = acc_q[i] + t[i];"), "{top}");
    // b's inputs are only copies of a's outputs: no b_lo / b_hi bus, and
    // the generate loop connects the slices.
    assert!(!top.contains("b_lo") && !top.contains("b_hi"), "{top}");
    assert!(
        top.contains(".lo(a_y[g * 8 +: 8]),") && top.contains(".hi(a_y[g * 8 + 16 +: 8]),"),
        "{top}"
    );
    assert_eq!(top.matches("rows_b b (").count(), 1, "{top}");
    assert_lint_clean(&d);
}

/// Single sub-blocks fed by copies: of a local, a literal, an input and
/// another sub-block's output, and one of a local the kernel rewrites later.
#[derive(LogicBlock, Default)]
struct Feeds {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
    m: Signal<Local, Bits<8>>,
    n: Signal<Local, Bits<8>>,
    p: Unit,
    q: Unit,
    s: Unit,
    t: Unit,
    r: Unit,
    u: Unit,
}

impl Logic for Feeds {
    #[hdl_gen]
    fn update(&mut self) {
        self.p.clock.next = self.clock.val();
        self.q.clock.next = self.clock.val();
        self.s.clock.next = self.clock.val();
        self.t.clock.next = self.clock.val();
        self.r.clock.next = self.clock.val();
        self.u.clock.next = self.clock.val();
        self.m.next = self.x.val() + 1;
        self.p.x.next = self.m.val();
        self.q.x.next = 3.into();
        self.s.x.next = self.x.val();
        self.t.x.next = self.p.y.val();
        self.n.next = self.x.val();
        self.r.x.next = self.n.val();
        self.u.x.next = self.x.val() ^ 5;
        self.n.next = self.x.val() + 7;
        self.y.next = self.q.y.val()
            ^ self.r.y.val()
            ^ self.s.y.val()
            ^ self.t.y.val()
            ^ self.u.y.val()
            ^ self.n.val();
    }
}

#[test]
fn a_single_sub_blocks_copied_inputs_connect_to_their_values() {
    let d = emit(&mut Feeds::default(), "feeds", "test").unwrap();
    let top = &d.module("feeds").unwrap().text;
    // Copies of a local, a literal, an input and an output: connected to.
    for port in [".x(m)", ".x(8'd3)", ".x(x)", ".x(p_y)"] {
        assert!(top.contains(port), "{port} in\n{top}");
    }
    for gone in ["p_x", "q_x", "s_x", "t_x"] {
        assert!(!top.contains(gone), "{gone} in\n{top}");
    }
    // n changes after the copy, and an expression is no copy: both stay.
    assert!(top.contains("r_x = n;") && top.contains(".x(r_x)"), "{top}");
    assert!(top.contains(".x(u_x)"), "{top}");
    assert_lint_clean(&d);
}

/// Two shift registers, one of bytes (an array) and one of flags (a packed
/// bus), shifted by loops of one header, and a local with a dead default.
#[derive(LogicBlock)]
struct Pipes {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub f: Signal<In, Bit>,
    pub y: Signal<Out, Bits<8>>,
    t: Signal<Local, Bits<8>>,
    a: Vec<Reg<Bits<8>>>,
    b: Vec<Reg<Bit>>,
}

impl Pipes {
    fn new() -> Self {
        Pipes {
            clock: Default::default(),
            x: Default::default(),
            f: Default::default(),
            y: Default::default(),
            t: Default::default(),
            a: (0..4).map(|_| Default::default()).collect(),
            b: (0..4).map(|_| Default::default()).collect(),
        }
    }
}

impl Logic for Pipes {
    #[hdl_gen]
    fn update(&mut self) {
        for i in 0..4 {
            self.a[i].clock.next = self.clock.val();
            self.b[i].clock.next = self.clock.val();
        }
        self.t.next = 0.into();
        self.a[0].d.next = self.x.val();
        for i in 1..4 {
            self.a[i].d.next = self.a[i - 1].q.val();
        }
        self.b[0].d.next = self.f.val();
        for i in 1..4 {
            self.b[i].d.next = self.b[i - 1].q.val();
        }
        self.t.next = self.a[3].q.val();
        if self.b[3].q.val() {
            self.t.next = !self.a[3].q.val();
        }
        self.y.next = self.t.val();
    }
}

#[test]
fn loops_of_one_header_merge_and_dead_defaults_go() {
    let d = emit(&mut Pipes::new(), "pipes", "test").unwrap();
    let top = &d.module("pipes").unwrap().text;
    assert!(
        top.contains("    reg [7:0] a_d [0:3], a_q [0:3];\n"),
        "{top}"
    );
    assert!(top.contains("    reg [3:0] b_d, b_q;\n"), "{top}");
    let shift = "        b_d[0] = f;\n        for (i = 1; i < 4; i = i + 1) begin\n            a_d[i] = a_q[i - 1];\n            b_d[i] = b_q[i - 1];\n        end\n";
    assert!(top.contains(shift), "{top}");
    assert!(!top.contains("t = 8'd0;"), "{top}");
    assert_lint_clean(&d);
    // The same stimulus in Verilator and in rust-hdl's simulation.
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["x", "f"]),
        output: Channel::cycle(&["y"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let ins: Vec<Vec<u64>> = (0..500)
        .map(|_| vec![rng.gen_range(0..256), rng.gen_range(0..2)])
        .collect();
    let got = verilated_outputs(&sim, &ins);
    let want = rust_hdl_outputs(
        Pipes::new(),
        &ins,
        |m| &mut m.clock,
        |m, i| {
            m.x.next = i[0].into();
            m.f.next = i[1] != 0;
        },
        |m| vec![m.y.val().to_u64()],
    );
    // Cycles before the pipeline fills depend on the registers' start.
    assert_same_stream("pipes", &got[4..], &want[4..], |c, v| {
        format!("cycle {c}: {v:?}")
    });
}

/// Loops over constant vectors: one that is the lane index (`id`), one
/// that counts down from 9 (`down`) and one of any values (`mask`), and a
/// literal default of a lane that the same iteration replaces.
#[derive(LogicBlock)]
struct Consts {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub s: Signal<In, Bits<3>>,
    pub y: Signal<Out, Bits<8>>,
    pub f: Signal<Out, Bit>,
    id: Vec<Constant<Bits<3>>>,
    down: Vec<Constant<Bits<4>>>,
    mask: Vec<Constant<Bits<8>>>,
    t: Vec<Signal<Local, Bits<8>>>,
    u: Vec<Signal<Local, Bits<8>>>,
    m: Vec<Signal<Local, Bit>>,
    ry: Reg<Bits<8>>,
    rf: Reg<Bit>,
}

impl Consts {
    fn new() -> Self {
        Consts {
            clock: Default::default(),
            x: Default::default(),
            s: Default::default(),
            y: Default::default(),
            f: Default::default(),
            id: (0..4).map(|k| Constant::new((k as u64).into())).collect(),
            down: (0..4)
                .map(|k| Constant::new((9 - k as u64).into()))
                .collect(),
            mask: [0x0f, 0xf0, 0x3c, 0xff]
                .iter()
                .map(|&v: &u64| Constant::new(v.into()))
                .collect(),
            t: (0..4).map(|_| Default::default()).collect(),
            u: (0..4).map(|_| Default::default()).collect(),
            m: (0..4).map(|_| Default::default()).collect(),
            ry: Default::default(),
            rf: Default::default(),
        }
    }
}

impl Logic for Consts {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, ry, rf);
        self.t[0].next = self.x.val() & self.mask[0].val();
        for k in 1..4 {
            self.t[k].next =
                self.t[k - 1].val() + ((self.x.val() << self.id[k].val()) & self.mask[k].val());
        }
        for k in 0..4 {
            self.m[k].next = false;
            self.m[k].next = self.s.val() == self.id[k].val();
            self.u[k].next = self.x.val() >> self.down[k].val();
        }
        self.ry.d.next = self.t[3].val() ^ self.u[0].val() ^ self.u[3].val();
        self.rf.d.next = self.m[0].val() ^ self.m[1].val() ^ self.m[2].val() ^ self.m[3].val();
        self.y.next = self.ry.q.val();
        self.f.next = self.rf.q.val();
    }
}

#[test]
fn constant_vectors_roll_the_loops_that_read_them() {
    let d = emit(&mut Consts::new(), "consts", "test").unwrap();
    let top = &d.module("consts").unwrap().text;
    // A vector that follows the lane index is the loop index; its
    // localparams go, as nothing reads them any more.
    for gone in ["id_", "down_", "localparam [2:0]", "localparam [3:0]"] {
        assert!(!top.contains(gone), "{gone} in\n{top}");
    }
    // Any other vector is one packed localparam, lane k at [k * 8 +: 8].
    assert!(
        top.contains("    localparam [31:0] mask = {8'd255, 8'd60, 8'd240, 8'd15};\n"),
        "{top}"
    );
    assert!(top.contains("t[0] = x & mask[0 +: 8];"), "{top}");
    let chain = "for (k = 1; k < 4; k = k + 1) begin\n            t[k] = t[k - 1] + ((x << k[2:0]) & mask[k * 8 +: 8]);\n        end\n";
    assert!(top.contains(chain), "{top}");
    // One loop for the flags and the count-down shifts; the flags' literal
    // default, replaced in the same iteration, goes.
    let lanes = "for (k = 0; k < 4; k = k + 1) begin\n            m[k] = s == k[2:0];\n            u[k] = x >> (4'd9 - k[3:0]);\n        end\n";
    assert!(top.contains(lanes), "{top}");
    assert!(
        !top.contains("m[k] = 1'b0;") && !top.contains("{4{(1'b0)}}"),
        "{top}"
    );
    assert_lint_clean(&d);
    // The same stimulus in Verilator and in rust-hdl's simulation.
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["x", "s"]),
        output: Channel::cycle(&["y", "f"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let mut rng = StdRng::seed_from_u64(11);
    let ins: Vec<Vec<u64>> = (0..500)
        .map(|_| vec![rng.gen_range(0..256), rng.gen_range(0..8)])
        .collect();
    let got = verilated_outputs(&sim, &ins);
    let want = rust_hdl_outputs(
        Consts::new(),
        &ins,
        |c| &mut c.clock,
        |c, i| {
            c.x.next = i[0].into();
            c.s.next = i[1].into();
        },
        |c| vec![c.y.val().to_u64(), u64::from(c.f.val())],
    );
    // The first cycle shows the registers' start.
    assert_same_stream("consts", &got[1..], &want[1..], |c, v| {
        format!("cycle {c}: {v:?}")
    });
}

#[test]
fn emission_is_deterministic() {
    let one = emit(&mut Array::new(8), "array", "cfg").unwrap();
    let two = emit(&mut Array::new(8), "array", "cfg").unwrap();
    assert_eq!(one, two);
    let three = emit(&mut Traps::default(), "traps", "cfg").unwrap();
    let four = emit(&mut Traps::default(), "traps", "cfg").unwrap();
    assert_eq!(three, four);
    // and on disk, byte for byte
    let tmp = tempfile::tempdir().unwrap();
    let (p1, p2) = (tmp.path().join("a"), tmp.path().join("b"));
    three.write_to(&p1).unwrap();
    four.write_to(&p2).unwrap();
    for m in three.modules() {
        let f = format!("{}.v", m.name);
        assert_eq!(
            std::fs::read(p1.join(&f)).unwrap(),
            std::fs::read(p2.join(&f)).unwrap()
        );
    }
}

#[test]
fn write_to_replaces_the_directory_whole() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("out").join("verilog");
    let a = emit(&mut Traps::default(), "traps", "first").unwrap();
    a.write_to(&dir).unwrap();
    std::fs::write(dir.join("stale.v"), "old").unwrap();
    let b = emit(&mut Array::new(3), "array", "second").unwrap();
    b.write_to(&dir).unwrap();
    let mut files: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    files.sort();
    assert_eq!(files, ["array.v", "array_units.v", "files.f"]);
    let list = std::fs::read_to_string(dir.join("files.f")).unwrap();
    assert_eq!(list, "array_units.v\narray.v\n");
    // no temporary directories left behind
    let left: Vec<_> = std::fs::read_dir(dir.parent().unwrap()).unwrap().collect();
    assert_eq!(left.len(), 1);
}

// --------------------------------------- interfaces, combinational children

#[derive(LogicBlock, Default)]
struct Min2 {
    pub a: Signal<In, Bits<8>>,
    pub b: Signal<In, Bits<8>>,
    pub m: Signal<Out, Bits<8>>,
}

impl Logic for Min2 {
    #[hdl_gen]
    fn update(&mut self) {
        self.m.next = self.a.val();
        if self.b.val() < self.a.val() {
            self.m.next = self.b.val();
        }
    }
}

#[derive(LogicInterface, Default)]
struct Bus {
    pub valid: Signal<In, Bit>,
    pub data: Signal<In, Bits<8>>,
}

/// A comparator chain of combinational sub-blocks fed from an interface:
/// one always block drives the children's inputs and reads their outputs.
#[derive(LogicBlock, Default)]
struct Tree {
    pub clock: Signal<In, Clock>,
    pub bus: Bus,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<In, Bits<8>>,
    pub z: Signal<Out, Bits<8>>,
    l0: Min2,
    l1: Min2,
    r: Reg<Bits<8>>,
}

impl Logic for Tree {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, r);
        self.l0.a.next = self.x.val();
        self.l0.b.next = self.y.val();
        self.l1.a.next = self.l0.m.val();
        self.l1.b.next = self.bus.data.val();
        if self.bus.valid.val() {
            self.r.d.next = self.l1.m.val();
        }
        self.z.next = self.r.q.val();
    }
}

#[test]
fn interface_ports_and_combinational_children() {
    let d = emit(&mut Tree::default(), "tree", "test").unwrap();
    let ports: Vec<&str> = d.ports().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(ports, ["clock", "bus_valid", "bus_data", "x", "y", "z"]);
    assert_eq!(d.module("tree_l0").unwrap().instances, 2);
    assert_lint_clean(&d);
    // Verilator must order the shared always block without UNOPTFLAT (a
    // warning, fatal in the build), and the chain must compute min(x, y, bus).
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["bus_valid", "bus_data", "x", "y"]),
        output: Channel::cycle(&["z"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
    let ins = vec![
        vec![1, 9, 4, 7],
        vec![1, 3, 4, 7],
        vec![0, 1, 1, 1],
        vec![1, 200, 100, 150],
    ];
    let opts = RunOptions {
        reset_cycles: 0,
        drain_cycles: 1,
        ..RunOptions::default()
    };
    let got: Vec<u64> = sim
        .run(&ins, 0, &opts)
        .unwrap()
        .outputs
        .iter()
        .map(|v| v[0])
        .collect();
    assert_eq!(got, [0, 4, 3, 3, 100]);
}

// ------------------------------------------------------------- errors ------

#[derive(LogicBlock, Default)]
struct Undriven {
    pub clock: Signal<In, Clock>,
    pub y: Signal<Out, Bits<8>>,
    r: Reg<Bits<8>>,
}

impl Logic for Undriven {
    #[hdl_gen]
    fn update(&mut self) {
        // r.d and r.clock are never driven
        self.y.next = self.r.q.val();
    }
}

#[derive(LogicBlock, Default)]
struct Unknown {
    pub a: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
}

impl Logic for Unknown {
    fn update(&mut self) {}
    fn connect(&mut self) {
        self.y.connect();
    }
    fn hdl(&self) -> Verilog {
        use rust_hdl::core::ast::{VerilogExpression as E, VerilogStatement as S};
        Verilog::Combinatorial(vec![S::Assignment(
            E::Signal("y$next".into()),
            E::Signal("no_such$thing".into()),
        )])
    }
}

#[derive(LogicBlock, Default)]
struct Panicky {
    pub a: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
}

impl Logic for Panicky {
    fn update(&mut self) {}
    fn connect(&mut self) {
        self.y.connect();
    }
    fn hdl(&self) -> Verilog {
        panic!("no HDL for this block")
    }
}

#[test]
fn failures_are_typed_errors() {
    match emit(&mut Undriven::default(), "undriven", "") {
        Err(HdlError::Check(m)) => assert!(m.contains("top.r.d"), "{m}"),
        other => panic!("expected a check error, got {other:?}"),
    }
    match emit(&mut Unknown::default(), "unknown", "") {
        Err(HdlError::Emit { message, .. }) => {
            assert!(message.contains("no_such$thing"), "{message}")
        }
        other => panic!("expected an emit error, got {other:?}"),
    }
    match emit(&mut Panicky::default(), "panicky", "") {
        Err(HdlError::Panic { message, .. }) => assert!(message.contains("no HDL"), "{message}"),
        other => panic!("expected a panic error, got {other:?}"),
    }
    assert!(matches!(
        emit(&mut Array::new(2), "bad name", ""),
        Err(HdlError::BadTopName(_))
    ));
    assert!(matches!(
        emit(&mut Array::new(2), "a__b", ""),
        Err(HdlError::BadTopName(_))
    ));
}

#[derive(LogicBlock, Default)]
struct NoKernel {
    pub a: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<8>>,
}

impl Logic for NoKernel {
    // no #[hdl_gen]: hdl() is Verilog::Empty
    fn update(&mut self) {
        self.y.next = self.a.val();
    }
    fn connect(&mut self) {
        self.y.connect();
    }
}

#[test]
fn a_block_without_hdl_is_an_error() {
    match emit(&mut NoKernel::default(), "nokernel", "") {
        Err(HdlError::Emit { message, .. }) => assert!(message.contains("hdl_gen"), "{message}"),
        other => panic!("expected an emit error, got {other:?}"),
    }
}

#[test]
fn shared_modules_say_so_in_their_header() {
    let d = emit(&mut Array::new(5), "array", "cfg").unwrap();
    let u = d.module("array_units").unwrap();
    assert!(
        u.text
            .contains("// Module array_units: 5 instances, the first is top.units[0]\n"),
        "{}",
        u.text
    );
}

#[derive(LogicBlock, Default)]
struct Acc<const N: usize> {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<N>>,
    pub y: Signal<Out, Bits<N>>,
    r: Reg<Bits<N>>,
}

impl<const N: usize> Logic for Acc<N> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, r);
        self.r.d.next = self.r.q.val() + self.x.val();
        self.y.next = self.r.q.val();
    }
}

#[derive(LogicBlock, Default)]
struct TwoWidths {
    pub clock: Signal<In, Clock>,
    pub x: Signal<In, Bits<8>>,
    pub y: Signal<Out, Bits<12>>,
    narrow: Acc<8>,
    wide: Acc<12>,
}

impl Logic for TwoWidths {
    #[hdl_gen]
    fn update(&mut self) {
        self.narrow.clock.next = self.clock.val();
        self.wide.clock.next = self.clock.val();
        self.narrow.x.next = self.x.val();
        self.wide.x.next = bit_cast::<12, 8>(self.narrow.y.val());
        self.y.next = self.wide.y.val();
    }
}

#[test]
fn bodies_that_differ_in_widths_only_are_one_parameterised_module() {
    let d = emit(&mut TwoWidths::default(), "two", "cfg").unwrap();
    let names: Vec<&str> = d.modules().iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["two_narrow", "two"], "{names:?}");
    let acc = d.module("two_narrow").unwrap();
    assert_eq!(acc.instances, 2);
    assert!(
        acc.text
            .contains("module two_narrow #(\n    parameter integer X_W = 8\n) (\n"),
        "{}",
        acc.text
    );
    assert!(
        acc.text.contains("    input wire [X_W-1:0] x,\n"),
        "{}",
        acc.text
    );
    assert!(acc
        .text
        .contains("// Parameters used in this core: X_W in {8, 12}\n"));
    let top = &d.module("two").unwrap().text;
    assert!(
        top.contains("    two_narrow #(.X_W(8)) narrow (\n"),
        "{top}"
    );
    assert!(top.contains("    two_narrow #(.X_W(12)) wide (\n"), "{top}");
    assert_lint_clean(&d);
}

/// The Verilated kernel's outputs, one vector a cycle, without reset or
/// drain cycles (the kernels' tests compare from their first cycle).
fn verilated_outputs(sim: &Simulator, ins: &[Vec<u64>]) -> Vec<Vec<u64>> {
    let opts = RunOptions {
        reset_cycles: 0,
        drain_cycles: 0,
        ..RunOptions::default()
    };
    sim.run(ins, 0, &opts).unwrap().outputs
}

/// The same stimulus through rust-hdl's own simulation of `m`: each cycle
/// `set` drives the inputs with the clock low, `get` reads the outputs
/// before the rising edge.
fn rust_hdl_outputs<B: Block>(
    mut m: B,
    ins: &[Vec<u64>],
    clock: impl Fn(&mut B) -> &mut Signal<In, Clock>,
    set: impl Fn(&mut B, &[u64]),
    get: impl Fn(&B) -> Vec<u64>,
) -> Vec<Vec<u64>> {
    m.connect_all();
    let mut want = vec![];
    for i in ins {
        clock(&mut m).next = false.into();
        set(&mut m, i);
        settle(&mut m);
        want.push(get(&m));
        clock(&mut m).next = true.into();
        settle(&mut m);
    }
    want
}
