//! The custom primitives: simple-dual-port block RAM and registered signed
//! multiply, each in Verilator (after a lint) and as its rust-hdl `update()`
//! model, against an independent reference. (Their yosys mapping is checked
//! in `testbench/primitives.rs`.)

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::hdl::{emit, Design};
use crate::regress::check::{ensure, lint_clean, same_stream, settle, sign_extend, to_bits};
use crate::regress::Ctx;
use crate::rtl::lane_ram::{PackedRam, PackedTdpRam};
use crate::rtl::{SignedMul, SimpleDualPortRam};
use crate::sim::{build, Channel, RunOptions, StreamSpec};

cases! {
    ram_1000x16 => "primitives: RAM 1000x16 in Verilator",
    ram_1280x48 => "primitives: RAM 1280x48 (12 address bits) in Verilator",
    ram_rust_model => "primitives: RAM rust-hdl model 40x8",
    lane_ram_disjoint => "primitives: disjoint lane RAM (no_rw_check) 40x8 in Verilator and its model: a collision reads inverted",
    lane_ram_tdp_disjoint => "primitives: disjoint dual-port lane RAM 40x8 in Verilator and its model: a read of port A's write reads inverted",
    mul_25x18 => "primitives: multiply 25x18 in Verilator",
    mul_9x13 => "primitives: multiply 9x13 in Verilator",
    mul_30x27 => "primitives: multiply 30x27 (wide) in Verilator",
    mul_rust_model => "primitives: multiply rust-hdl model 25x18",
}

// ---------------------------------------------------------------- RAM -----

/// One cycle of RAM stimulus.
#[derive(Clone, Copy, Debug)]
struct RamIn {
    we: bool,
    wa: u64,
    wd: u64,
    re: bool,
    ra: u64,
}

/// Reference: read-first, registered read with enable; memory starts at 0.
/// Returns read_data as seen in each cycle (before that cycle's edge).
fn ram_reference(depth: usize, ins: &[RamIn], cycles: usize) -> Vec<u64> {
    ram_reference_with(depth, ins, cycles, None)
}

/// The same, and with `collision` (the word's bit mask) a read of the word
/// written in the same cycle gives it inverted ([`PackedRam::disjoint`]).
fn ram_reference_with(
    depth: usize,
    ins: &[RamIn],
    cycles: usize,
    collision: Option<u64>,
) -> Vec<u64> {
    let mut mem = vec![0u64; depth];
    let mut rd = 0u64;
    let mut out = vec![];
    for c in 0..cycles {
        out.push(rd);
        let i = ins[c.min(ins.len() - 1)];
        if i.re {
            rd = mem[i.ra as usize];
            if let Some(mask) = collision.filter(|_| i.we && i.wa == i.ra) {
                rd = !rd & mask;
            }
        }
        if i.we {
            mem[i.wa as usize] = i.wd;
        }
    }
    out
}

fn ram_stimulus(depth: usize, dbits: usize, n: usize, seed: u64) -> Vec<RamIn> {
    let mut rng = StdRng::seed_from_u64(seed);
    let dmask = if dbits == 64 {
        u64::MAX
    } else {
        (1u64 << dbits) - 1
    };
    let hot = [0u64, 1, depth as u64 - 1, depth as u64 / 2];
    (0..n)
        .map(|k| {
            let pick = |rng: &mut StdRng| {
                if rng.gen_bool(0.3) {
                    hot[rng.gen_range(0..hot.len())]
                } else {
                    rng.gen_range(0..depth as u64)
                }
            };
            let wa = pick(&mut rng);
            // Some reads hit the address being written in the same cycle.
            let ra = if rng.gen_bool(0.1) {
                wa
            } else {
                pick(&mut rng)
            };
            let wd = match k % 7 {
                0 => 0,
                1 => dmask,
                _ => rng.gen::<u64>() & dmask,
            };
            RamIn {
                we: rng.gen_bool(0.6),
                wa,
                wd,
                re: rng.gen_bool(0.7),
                ra,
            }
        })
        .collect()
}

fn ram_spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&[
            "write_enable",
            "write_address",
            "write_data",
            "read_enable",
            "read_address",
        ]),
        output: Channel::cycle(&["read_data"]),
    }
}

/// Runs a RAM design with [`ram_spec`]'s ports in Verilator on `ins` and
/// compares `read_data` with `want` (one value per cycle).
fn ram_in_verilator(ctx: &Ctx, d: &Design, ins: &[RamIn], want: &[u64], what: &str) -> Result<()> {
    lint_clean(d)?;
    let sim = build(d, &ram_spec(), &ctx.build_opts())?;
    let opts = RunOptions {
        reset_cycles: 0, // no reset port: random inputs would write the RAM
        drain_cycles: 3,
        ..RunOptions::default()
    };
    let samples: Vec<Vec<u64>> = ins
        .iter()
        .map(|i| vec![i.we as u64, i.wa, i.wd, i.re as u64, i.ra])
        .collect();
    let run = sim.run(&samples, 0, &opts)?;
    let want: Vec<Vec<u64>> = want.iter().map(|&v| vec![v]).collect();
    same_stream(what, &run.outputs, &want, |c, v| {
        let i = ins[c.saturating_sub(1).min(ins.len() - 1)];
        format!("cycle {c}, previous input {i:?}, read_data {:#x}", v[0])
    })
}

/// Steps a RAM block's rust-hdl model (ports as [`ram_spec`]'s) through
/// `ins` and compares its `read_data` with `want` before each edge.
macro_rules! check_ram_model {
    ($ram:expr, $ins:expr, $want:expr, $what:expr) => {{
        let ram = &mut $ram;
        ram.connect_all();
        for (c, i) in $ins.iter().enumerate() {
            ram.clock.next = false.into();
            ram.write_enable.next = i.we;
            ram.write_address.next = i.wa.into();
            ram.write_data.next = i.wd.into();
            ram.read_enable.next = i.re;
            ram.read_address.next = i.ra.into();
            settle(ram)?;
            let got = ram.read_data.val().to_u64();
            ensure(got == $want[c], || {
                format!(
                    "{} rust-hdl model, cycle {c}: read_data {got:#x}, reference {:#x}",
                    $what, $want[c]
                )
            })?;
            ram.clock.next = true.into();
            settle(ram)?;
        }
    }};
}

fn check_ram_verilator<const D: usize, const A: usize>(
    ctx: &Ctx,
    depth: usize,
    seed: u64,
) -> Result<()> {
    let mut ram = SimpleDualPortRam::<Bits<D>, A>::new(depth);
    let d = emit(&mut ram, "ram", &format!("test: {depth}x{D} RAM"))?;
    let ins = ram_stimulus(depth, D, 3000, seed);
    let want = ram_reference(depth, &ins, ins.len() + 3);
    ram_in_verilator(ctx, &d, &ins, &want, &format!("RAM {depth}x{D}"))
}

pub fn ram_1000x16(ctx: &Ctx) -> Result<()> {
    check_ram_verilator::<16, 10>(ctx, 1000, 11)
}

pub fn ram_1280x48(ctx: &Ctx) -> Result<()> {
    // 12 address bits for 1280 words: the unused top bit is handled.
    check_ram_verilator::<48, 12>(ctx, 1280, 12)
}

pub fn ram_rust_model(_: &Ctx) -> Result<()> {
    let depth = 40;
    let mut ram = SimpleDualPortRam::<Bits<8>, 6>::new(depth);
    let ins = ram_stimulus(depth, 8, 400, 5);
    let want = ram_reference(depth, &ins, ins.len());
    check_ram_model!(ram, ins, want, "RAM");
    Ok(())
}

/// A one-lane lane RAM with plain ports, for the stream harness.
#[derive(LogicBlock)]
pub struct OneLaneRam {
    pub clock: Signal<In, Clock>,
    pub write_enable: Signal<In, Bit>,
    pub write_address: Signal<In, Bits<16>>,
    pub write_data: Signal<In, Bits<32>>,
    pub read_enable: Signal<In, Bit>,
    pub read_address: Signal<In, Bits<16>>,
    pub read_data: Signal<Out, Bits<32>>,
    ram: PackedRam,
}

impl Logic for OneLaneRam {
    #[hdl_gen]
    fn update(&mut self) {
        self.ram.clock.next = self.clock.val();
        self.ram.write_enable.next = self.write_enable.val();
        self.ram.write_address.next = self.write_address.val();
        self.ram.wd[0].next = self.write_data.val();
        self.ram.read_enable.next = self.read_enable.val();
        self.ram.read_address.next = self.read_address.val();
        self.read_data.next = self.ram.rd[0].val();
    }
}

/// A one-lane [`PackedRam`] marked disjoint (two banks, 32 + 8 words): in
/// Verilator and in its rust-hdl model, a read of the word being written
/// gives that word inverted, every other read the read-first value.
pub fn lane_ram_disjoint(ctx: &Ctx) -> Result<()> {
    let depth = 40;
    let ins = ram_stimulus(depth, 8, 3000, 13);
    ensure(ins.iter().any(|i| i.re && i.we && i.ra == i.wa), || {
        "the stimulus has no collision".to_string()
    })?;
    let want = ram_reference_with(depth, &ins, ins.len() + 3, Some(0xff));
    let new_ram = || OneLaneRam {
        clock: Default::default(),
        write_enable: Default::default(),
        write_address: Default::default(),
        write_data: Default::default(),
        read_enable: Default::default(),
        read_address: Default::default(),
        read_data: Default::default(),
        ram: PackedRam::new(depth, &[8], true).disjoint(),
    };

    let mut ram = new_ram();
    let d = emit(&mut ram, "lane_ram", "test: disjoint lane RAM 40x8")?;
    ram_in_verilator(ctx, &d, &ins, &want, "disjoint lane RAM 40x8")?;
    let mut ram = new_ram();
    check_ram_model!(ram, ins, want, "disjoint lane RAM");
    Ok(())
}

/// One cycle of dual-port RAM stimulus: port A reads and may write, port B
/// reads; both output registers move on `ce`.
#[derive(Clone, Copy, Debug)]
struct TdpIn {
    ae: bool,
    aw: bool,
    aa: u64,
    wd: u64,
    be: bool,
    ba: u64,
    ce: bool,
}

/// Reference of a disjoint [`PackedTdpRam`]: read-first latches, the output
/// registers after them; a read of the word port A writes in that cycle (by
/// A itself or by B) gives it inverted (`mask`). Returns (a_rd, b_rd) as
/// seen in each cycle.
fn tdp_reference(depth: usize, ins: &[TdpIn], cycles: usize, mask: u64) -> Vec<(u64, u64)> {
    let mut mem = vec![0u64; depth];
    let (mut la, mut lb, mut ra, mut rb) = (0, 0, 0, 0);
    let mut out = vec![];
    for c in 0..cycles {
        out.push((ra, rb));
        let i = ins[c.min(ins.len() - 1)];
        if i.ce {
            (ra, rb) = (la, lb);
        }
        let writes = i.ae && i.aw;
        if i.ae {
            la = mem[i.aa as usize];
            if writes {
                la = !la & mask;
            }
        }
        if i.be {
            lb = mem[i.ba as usize];
            if writes && i.ba == i.aa {
                lb = !lb & mask;
            }
        }
        if writes {
            mem[i.aa as usize] = i.wd;
        }
    }
    out
}

/// A one-lane [`PackedTdpRam`] with plain ports, for the stream harness.
#[derive(LogicBlock)]
pub struct OneLaneTdpRam {
    pub clock: Signal<In, Clock>,
    pub a_enable: Signal<In, Bit>,
    pub a_write: Signal<In, Bit>,
    pub a_address: Signal<In, Bits<16>>,
    pub write_data: Signal<In, Bits<32>>,
    pub b_enable: Signal<In, Bit>,
    pub b_address: Signal<In, Bits<16>>,
    pub read_ce: Signal<In, Bit>,
    pub a_data: Signal<Out, Bits<32>>,
    pub b_data: Signal<Out, Bits<32>>,
    ram: PackedTdpRam,
}

impl Logic for OneLaneTdpRam {
    #[hdl_gen]
    fn update(&mut self) {
        self.ram.clock.next = self.clock.val();
        self.ram.a_enable.next = self.a_enable.val();
        self.ram.a_write.next = self.a_write.val();
        self.ram.a_address.next = self.a_address.val();
        self.ram.wd[0].next = self.write_data.val();
        self.ram.b_enable.next = self.b_enable.val();
        self.ram.b_address.next = self.b_address.val();
        self.ram.read_ce.next = self.read_ce.val();
        self.a_data.next = self.ram.a_rd[0].val();
        self.b_data.next = self.ram.b_rd[0].val();
    }
}

/// A one-lane [`PackedTdpRam`] marked disjoint (two banks, 32 + 8 words): in
/// Verilator and in its rust-hdl model, port A's read while it writes and
/// port B's read of the word A writes give that word inverted.
pub fn lane_ram_tdp_disjoint(ctx: &Ctx) -> Result<()> {
    let depth = 40;
    let mut rng = StdRng::seed_from_u64(17);
    let ins: Vec<TdpIn> = (0..3000)
        .map(|_| {
            let aa = rng.gen_range(0..depth as u64);
            TdpIn {
                ae: rng.gen_bool(0.7),
                aw: rng.gen_bool(0.6),
                aa,
                wd: rng.gen::<u64>() & 0xff,
                be: rng.gen_bool(0.7),
                ba: if rng.gen_bool(0.15) {
                    aa
                } else {
                    rng.gen_range(0..depth as u64)
                },
                ce: rng.gen_bool(0.8),
            }
        })
        .collect();
    ensure(
        ins.iter().any(|i| i.ae && i.aw && i.be && i.ba == i.aa),
        || "the stimulus has no collision".to_string(),
    )?;
    let want = tdp_reference(depth, &ins, ins.len() + 3, 0xff);
    let new_ram = || OneLaneTdpRam {
        clock: Default::default(),
        a_enable: Default::default(),
        a_write: Default::default(),
        a_address: Default::default(),
        write_data: Default::default(),
        b_enable: Default::default(),
        b_address: Default::default(),
        read_ce: Default::default(),
        a_data: Default::default(),
        b_data: Default::default(),
        ram: PackedTdpRam::new(depth, &[8], true).disjoint(),
    };
    let what = "disjoint dual-port lane RAM 40x8";

    let mut ram = new_ram();
    let d = emit(
        &mut ram,
        "lane_ram_tdp",
        "test: disjoint dual-port lane RAM 40x8",
    )?;
    lint_clean(&d)?;
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&[
            "a_enable",
            "a_write",
            "a_address",
            "write_data",
            "b_enable",
            "b_address",
            "read_ce",
        ]),
        output: Channel::cycle(&["a_data", "b_data"]),
    };
    let sim = build(&d, &spec, &ctx.build_opts())?;
    let opts = RunOptions {
        reset_cycles: 0,
        drain_cycles: 3,
        ..RunOptions::default()
    };
    let samples: Vec<Vec<u64>> = ins
        .iter()
        .map(|i| {
            let b = |x: bool| x as u64;
            vec![b(i.ae), b(i.aw), i.aa, i.wd, b(i.be), i.ba, b(i.ce)]
        })
        .collect();
    let run = sim.run(&samples, 0, &opts)?;
    let want_rows: Vec<Vec<u64>> = want.iter().map(|&(a, b)| vec![a, b]).collect();
    same_stream(what, &run.outputs, &want_rows, |c, v| {
        let i = ins[c.saturating_sub(1).min(ins.len() - 1)];
        format!(
            "cycle {c}, previous input {i:?}, a_data {:#x}, b_data {:#x}",
            v[0], v[1]
        )
    })?;

    let mut ram = new_ram();
    ram.connect_all();
    for (c, i) in ins.iter().enumerate() {
        ram.clock.next = false.into();
        ram.a_enable.next = i.ae;
        ram.a_write.next = i.aw;
        ram.a_address.next = i.aa.into();
        ram.write_data.next = i.wd.into();
        ram.b_enable.next = i.be;
        ram.b_address.next = i.ba.into();
        ram.read_ce.next = i.ce;
        settle(&mut ram)?;
        let got = (ram.a_data.val().to_u64(), ram.b_data.val().to_u64());
        ensure(got == want[c], || {
            format!(
                "{what} rust-hdl model, cycle {c}: (a, b) {got:#x?}, reference {:#x?}",
                want[c]
            )
        })?;
        ram.clock.next = true.into();
        settle(&mut ram)?;
    }
    Ok(())
}

// ---------------------------------------------------------------- MUL -----

fn mul_reference(ins: &[(bool, i64, i64)], cycles: usize) -> Vec<i64> {
    let mut p = 0i64;
    let mut out = vec![];
    for c in 0..cycles {
        out.push(p);
        let (en, a, b) = ins[c.min(ins.len() - 1)];
        if en {
            p = a * b;
        }
    }
    out
}

fn mul_stimulus(aw: usize, bw: usize, n: usize, seed: u64) -> Vec<(bool, i64, i64)> {
    let mut rng = StdRng::seed_from_u64(seed);
    let ext = |w: usize| [-(1i64 << (w - 1)), (1i64 << (w - 1)) - 1, 0, -1, 1];
    let (ea, eb) = (ext(aw), ext(bw));
    let mut v = vec![];
    // every pair of extremes first, then random
    for &a in &ea {
        for &b in &eb {
            v.push((true, a, b));
        }
    }
    while v.len() < n {
        let a = rng.gen_range(-(1i64 << (aw - 1))..(1i64 << (aw - 1)));
        let b = rng.gen_range(-(1i64 << (bw - 1))..(1i64 << (bw - 1)));
        v.push((rng.gen_bool(0.8), a, b));
    }
    v
}

fn check_mul_verilator<const A: usize, const B: usize, const P: usize>(
    ctx: &Ctx,
    seed: u64,
) -> Result<()> {
    let mut m = SignedMul::<A, B, P>::default();
    let d = emit(&mut m, "mul", &format!("test: {A}x{B} multiply"))?;
    lint_clean(&d)?;
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["enable", "a", "b"]),
        output: Channel::cycle(&["p"]),
    };
    let sim = build(&d, &spec, &ctx.build_opts())?;
    let ins = mul_stimulus(A, B, 2000, seed);
    let samples: Vec<Vec<u64>> = ins
        .iter()
        .map(|&(e, a, b)| vec![e as u64, to_bits(a, A), to_bits(b, B)])
        .collect();
    let opts = RunOptions {
        reset_cycles: 0,
        drain_cycles: 2,
        ..RunOptions::default()
    };
    let run = sim.run(&samples, 0, &opts)?;
    let got: Vec<Vec<u64>> = run.outputs;
    let want: Vec<Vec<u64>> = mul_reference(&ins, ins.len() + 2)
        .into_iter()
        .map(|p| vec![to_bits(p, P)])
        .collect();
    same_stream(&format!("{A}x{B} multiply"), &got, &want, |c, v| {
        let i = ins[c.saturating_sub(1).min(ins.len() - 1)];
        format!(
            "cycle {c}, previous input {i:?}, p = {}",
            sign_extend(v[0], P)
        )
    })
}

pub fn mul_25x18(ctx: &Ctx) -> Result<()> {
    check_mul_verilator::<25, 18, 43>(ctx, 21)
}

pub fn mul_9x13(ctx: &Ctx) -> Result<()> {
    check_mul_verilator::<9, 13, 22>(ctx, 22)
}

pub fn mul_30x27(ctx: &Ctx) -> Result<()> {
    check_mul_verilator::<30, 27, 57>(ctx, 23)
}

pub fn mul_rust_model(_: &Ctx) -> Result<()> {
    let mut m = SignedMul::<25, 18, 43>::default();
    m.connect_all();
    let ins = mul_stimulus(25, 18, 300, 9);
    let want = mul_reference(&ins, ins.len());
    for (c, &(en, a, b)) in ins.iter().enumerate() {
        m.clock.next = false.into();
        m.enable.next = en;
        m.a.next = Signed::<25>::from(a);
        m.b.next = Signed::<18>::from(b);
        settle(&mut m)?;
        let got = m.p.val().bigint();
        ensure(got == num_bigint::BigInt::from(want[c]), || {
            format!(
                "multiply rust-hdl model, cycle {c}: p {got}, reference {}",
                want[c]
            )
        })?;
        m.clock.next = true.into();
        settle(&mut m)?;
    }
    Ok(())
}
