//! The custom primitives: simple-dual-port block RAM and registered signed
//! multiply. Each is checked three ways: its Verilog in Verilator against an
//! independent reference, its rust-hdl `update()` model against the same
//! reference, and yosys `synth_xilinx` mapping it to the intended cell.

mod common;

use common::*;
use dwt_stereo::hdl::emit;
use dwt_stereo::rtl::{SignedMul, SimpleDualPortRam};
use dwt_stereo::sim::{build, yosys_synth_xc7, Channel, RunOptions, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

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
    let mut mem = vec![0u64; depth];
    let mut rd = 0u64;
    let mut out = vec![];
    for c in 0..cycles {
        out.push(rd);
        let i = ins[c.min(ins.len() - 1)];
        if i.re {
            rd = mem[i.ra as usize];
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

fn check_ram_verilator<const D: usize, const A: usize>(depth: usize, seed: u64) {
    let mut ram = SimpleDualPortRam::<Bits<D>, A>::new(depth);
    let d = emit(&mut ram, "ram", &format!("test: {depth}x{D} RAM")).unwrap();
    assert_lint_clean(&d);
    let sim = build(&d, &ram_spec(), &build_opts()).unwrap();
    let ins = ram_stimulus(depth, D, 3000, seed);
    let opts = RunOptions {
        reset_cycles: 0, // no reset port: random inputs would write the RAM
        drain_cycles: 3,
        ..RunOptions::default()
    };
    let samples: Vec<Vec<u64>> = ins
        .iter()
        .map(|i| vec![i.we as u64, i.wa, i.wd, i.re as u64, i.ra])
        .collect();
    let run = sim.run(&samples, 0, &opts).unwrap();
    let want = ram_reference(depth, &ins, ins.len() + 3);
    let got: Vec<Vec<u64>> = run.outputs;
    let want: Vec<Vec<u64>> = want.into_iter().map(|v| vec![v]).collect();
    assert_same_stream(&format!("RAM {depth}x{D}"), &got, &want, |c, v| {
        let i = ins[c.saturating_sub(1).min(ins.len() - 1)];
        format!("cycle {c}, previous input {i:?}, read_data {:#x}", v[0])
    });
}

#[test]
fn ram_verilator_matches_reference_1000x16() {
    check_ram_verilator::<16, 10>(1000, 11);
}

#[test]
fn ram_verilator_matches_reference_1280x48_wide_address() {
    // 12 address bits for 1280 words: the unused top bit is handled.
    check_ram_verilator::<48, 12>(1280, 12);
}

#[test]
fn ram_rust_model_matches_reference() {
    let depth = 40;
    let mut ram = SimpleDualPortRam::<Bits<8>, 6>::new(depth);
    ram.connect_all();
    let ins = ram_stimulus(depth, 8, 400, 5);
    let want = ram_reference(depth, &ins, ins.len());
    for (c, i) in ins.iter().enumerate() {
        ram.clock.next = false.into();
        ram.write_enable.next = i.we;
        ram.write_address.next = i.wa.into();
        ram.write_data.next = i.wd.into();
        ram.read_enable.next = i.re;
        ram.read_address.next = i.ra.into();
        settle(&mut ram);
        assert_eq!(ram.read_data.val().to_u64(), want[c], "cycle {c}");
        ram.clock.next = true.into();
        settle(&mut ram);
    }
}

#[test]
fn ram_maps_to_block_ram() {
    // The DWT line buffer shape at W=1280, and a shallow one that yosys would
    // put in LUTs without the ram_style attribute.
    let mut big = SimpleDualPortRam::<Bits<48>, 11>::new(1280);
    let r = yosys_synth_xc7(&emit(&mut big, "ram1280x48", "test").unwrap()).unwrap();
    let brams = r.count("RAMB18E1") + r.count("RAMB36E1");
    println!("1280x48: {:?}", r.cells);
    assert!(brams >= 1, "no block RAM: {:?}", r.cells);
    let lutram = |r: &dwt_stereo::sim::SynthReport| {
        r.cells.keys().any(|k| {
            k.starts_with("RAM32")
                || k.starts_with("RAM64")
                || k.starts_with("RAM128")
                || k.starts_with("RAM256")
        })
    };
    assert!(!lutram(&r), "LUTRAM used: {:?}", r.cells);
    // 1280 = 1024 + 256 deep: the banks need one output mux LUT per data bit,
    // nothing more (the 61 Kbit of storage must not end up in LUTs).
    assert!(
        r.luts() <= 48 + 8,
        "more logic than a bank mux: {:?}",
        r.cells
    );
    let mut small = SimpleDualPortRam::<Bits<8>, 8>::new(256);
    let r = yosys_synth_xc7(&emit(&mut small, "ram256x8", "test").unwrap()).unwrap();
    println!("256x8: {:?}", r.cells);
    assert_eq!(
        r.count("RAMB18E1"),
        1,
        "256x8 should be one RAMB18E1: {:?}",
        r.cells
    );
    assert!(!lutram(&r), "LUTRAM used: {:?}", r.cells);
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

fn check_mul_verilator<const A: usize, const B: usize, const P: usize>(seed: u64) {
    let mut m = SignedMul::<A, B, P>::default();
    let d = emit(&mut m, "mul", &format!("test: {A}x{B} multiply")).unwrap();
    assert_lint_clean(&d);
    let spec = StreamSpec {
        clock: "clock".into(),
        reset: None,
        input: Channel::cycle(&["enable", "a", "b"]),
        output: Channel::cycle(&["p"]),
    };
    let sim = build(&d, &spec, &build_opts()).unwrap();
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
    let run = sim.run(&samples, 0, &opts).unwrap();
    let got: Vec<Vec<u64>> = run.outputs;
    let want: Vec<Vec<u64>> = mul_reference(&ins, ins.len() + 2)
        .into_iter()
        .map(|p| vec![to_bits(p, P)])
        .collect();
    assert_same_stream(&format!("{A}x{B} multiply"), &got, &want, |c, v| {
        let i = ins[c.saturating_sub(1).min(ins.len() - 1)];
        format!(
            "cycle {c}, previous input {i:?}, p = {}",
            sign_extend(v[0], P)
        )
    });
}

#[test]
fn mul_verilator_matches_reference_25x18() {
    check_mul_verilator::<25, 18, 43>(21);
}

#[test]
fn mul_verilator_matches_reference_9x13() {
    check_mul_verilator::<9, 13, 22>(22);
}

#[test]
fn mul_verilator_matches_reference_wide_30x27() {
    check_mul_verilator::<30, 27, 57>(23);
}

#[test]
fn mul_rust_model_matches_reference() {
    let mut m = SignedMul::<25, 18, 43>::default();
    m.connect_all();
    let ins = mul_stimulus(25, 18, 300, 9);
    let want = mul_reference(&ins, ins.len());
    for (c, &(en, a, b)) in ins.iter().enumerate() {
        m.clock.next = false.into();
        m.enable.next = en;
        m.a.next = Signed::<25>::from(a);
        m.b.next = Signed::<18>::from(b);
        settle(&mut m);
        assert_eq!(m.p.val().bigint(), want[c].into(), "cycle {c}");
        m.clock.next = true.into();
        settle(&mut m);
    }
}

#[test]
fn mul_maps_to_one_dsp48() {
    let mut m = SignedMul::<25, 18, 43>::default();
    let r = yosys_synth_xc7(&emit(&mut m, "mul25x18", "test").unwrap()).unwrap();
    println!("25x18: {:?}", r.cells);
    assert_eq!(r.count("DSP48E1"), 1, "{:?}", r.cells);
    assert_eq!(
        r.ffs(),
        0,
        "product register should be the DSP's PREG: {:?}",
        r.cells
    );
    assert_eq!(r.luts(), 0, "{:?}", r.cells);
}
