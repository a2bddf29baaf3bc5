//! The custom primitives: simple-dual-port block RAM, registered signed
//! multiply and the DSP48E1 multiply-add. Each is checked three ways: its Verilog in Verilator against an
//! independent reference and its rust-hdl `update()` model against the same
//! reference (`dwt_stereo::regress::blocks::primitives`, also run by
//! `dwt-stereo regress`), and yosys `synth_xilinx` mapping it to the
//! intended cell (here).

mod common;

use dwt_stereo::hdl::emit;
use dwt_stereo::regress::blocks::primitives;
use dwt_stereo::rtl::dsp::{AddMode, MulAdd};
use dwt_stereo::rtl::lane_ram::{PackedRam, PackedTdpRam};
use dwt_stereo::rtl::{SignedMul, SimpleDualPortRam};
use dwt_stereo::sim::{yosys_synth_ecp5, yosys_synth_xc7};
use rust_hdl::prelude::*;

use common::run;

#[test]
fn ram_verilator_matches_reference_1000x16() {
    run(primitives::ram_1000x16);
}

#[test]
fn ram_verilator_matches_reference_1280x48_wide_address() {
    run(primitives::ram_1280x48);
}

#[test]
fn ram_rust_model_matches_reference() {
    run(primitives::ram_rust_model);
}

#[test]
fn disjoint_lane_ram_reads_a_collision_inverted_in_verilator_and_model() {
    run(primitives::lane_ram_disjoint);
}

#[test]
fn disjoint_dual_port_lane_ram_reads_port_a_writes_inverted_in_verilator_and_model() {
    run(primitives::lane_ram_tdp_disjoint);
}

/// On an ECP5 yosys keeps a lane RAM's read-first collision with fabric
/// logic after the DP16KDs (a delayed write, a compare, a multiplexer); a
/// disjoint one (`no_rw_check`) is the DP16KDs and the bank select alone.
#[test]
fn disjoint_lane_ram_maps_to_dp16kd_without_collision_logic() {
    let synth = |disjoint: bool| {
        let ram = PackedRam::new(1280, &[8], true);
        let mut ram = if disjoint { ram.disjoint() } else { ram };
        let r = yosys_synth_ecp5(&emit(&mut ram, "lane_ram", "test").unwrap()).unwrap();
        (r.count("DP16KD"), r.count("TRELLIS_FF"), r.count("LUT4"))
    };
    let (ebr, ff, lut) = synth(false);
    let (ebr_d, ff_d, lut_d) = synth(true);
    // 1,280 words: banks of 1,024 and 256, one DP16KD each.
    assert_eq!((ebr, ebr_d), (2, 2));
    // With the emulation: the delayed write's 8 data, 16 address bits and
    // enable, and the collision flag.
    assert!(ff >= 8 + 16, "read-first lane RAM: {ff} FF");
    // Disjoint: the registered bank index only, and the banks' address
    // decode and the 8-bit bank select in LUTs.
    assert!(
        ff_d <= 1 && lut_d <= 24 && lut > lut_d,
        "disjoint lane RAM: {ff_d} FF, {lut_d} LUT4; read-first: {ff} FF, {lut} LUT4"
    );
}

/// The p history's memory (port A writes, B reads): disjoint on an ECP5,
/// both ports map to the DP16KDs without the delayed write, the compares
/// and the multiplexers that keep its read-first collisions.
#[test]
fn disjoint_dual_port_lane_ram_maps_without_collision_logic() {
    let synth = |disjoint: bool| {
        let ram = PackedTdpRam::new(1280, &[8], true);
        let mut ram = if disjoint { ram.disjoint() } else { ram };
        let r = yosys_synth_ecp5(&emit(&mut ram, "lane_ram_tdp", "test").unwrap()).unwrap();
        (r.count("DP16KD"), r.count("TRELLIS_FF"), r.count("LUT4"))
    };
    let (ebr, ff, lut) = synth(false);
    let (ebr_d, ff_d, lut_d) = synth(true);
    println!("read-first: {ebr} DP16KD, {ff} FF, {lut} LUT4; disjoint: {ebr_d}, {ff_d}, {lut_d}");
    // 1,280 words: banks of 1,024 and 256, one DP16KD each. Yosys keeps the
    // read-first one's second read port with a copy of each bank.
    assert_eq!((ebr, ebr_d), (4, 2));
    // Both variants keep the two ports' output registers (8 bits a bank)
    // and bank indices; the read-first one also the delayed write (8 data
    // and 16 address bits at least).
    assert!(
        ff >= ff_d + 8 + 16 && lut > lut_d,
        "disjoint: {ff_d} FF, {lut_d} LUT4; read-first: {ff} FF, {lut} LUT4"
    );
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

#[test]
fn mul_verilator_matches_reference_25x18() {
    run(primitives::mul_25x18);
}

#[test]
fn mul_verilator_matches_reference_9x13() {
    run(primitives::mul_9x13);
}

#[test]
fn mul_verilator_matches_reference_wide_30x27() {
    run(primitives::mul_30x27);
}

#[test]
fn mul_rust_model_matches_reference() {
    run(primitives::mul_rust_model);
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

/// One mode of the multiply-add, alone: its cells after `synth_xilinx`.
fn mul_add_cells<const A: usize, const B: usize, const C: usize, const P: usize>(
    mode: AddMode,
    a_regs: usize,
) -> dwt_stereo::sim::SynthReport {
    let mut m = MulAdd::<A, B, C, P>::with_a_delay(mode, a_regs);
    let name = format!("mul_add_{mode:?}_{a_regs}").to_lowercase();
    yosys_synth_xc7(&emit(&mut m, &name, "test").unwrap()).unwrap()
}

/// Two multiply-adds as the column sums chain them: the second adds the
/// first's p through the cascade.
#[derive(LogicBlock)]
struct CascadePair {
    clock: Signal<In, Clock>,
    enable: Signal<In, Bit>,
    a: Signal<In, Signed<25>>,
    b: Signal<In, Signed<9>>,
    // The second product's operands (equal ones would be one product).
    a2: Signal<In, Signed<25>>,
    b2: Signal<In, Signed<9>>,
    c: Signal<In, Signed<40>>,
    p: Signal<Out, Signed<40>>,
    first: MulAdd<25, 9, 40, 40>,
    second: MulAdd<25, 9, 40, 40>,
}

impl Logic for CascadePair {
    #[hdl_gen]
    fn update(&mut self) {
        self.first.clock.next = self.clock.val();
        self.second.clock.next = self.clock.val();
        self.first.enable.next = self.enable.val();
        self.second.enable.next = self.enable.val();
        self.first.a.next = self.a.val();
        self.first.b.next = self.b.val();
        self.first.c.next = self.c.val();
        self.second.a.next = self.a2.val();
        self.second.b.next = self.b2.val();
        self.second.c.next = self.first.p.val();
        self.p.next = self.second.p.val();
    }
}

#[test]
fn mul_add_is_one_dsp48_with_its_registers_inside_in_every_mode() {
    // The shapes the guided filter uses: every mode, AREG 1 and 2, c as
    // wide as p and narrower (sign-extended), all from one module text.
    let runs = [
        ("None", mul_add_cells::<25, 9, 34, 34>(AddMode::None, 1)),
        (
            "None, AREG 2",
            mul_add_cells::<25, 18, 43, 43>(AddMode::None, 2),
        ),
        (
            "Registered",
            mul_add_cells::<25, 9, 40, 40>(AddMode::Registered, 1),
        ),
        (
            "Registered, narrow c",
            mul_add_cells::<17, 17, 32, 34>(AddMode::Registered, 1),
        ),
        (
            "Cascade",
            mul_add_cells::<16, 16, 34, 34>(AddMode::Cascade, 1),
        ),
        // A p of 48 bits, the slice's full width (the output unit's).
        (
            "Registered, 48 bits",
            mul_add_cells::<25, 16, 48, 48>(AddMode::Registered, 1),
        ),
    ];
    for (what, r) in &runs {
        println!("{what}: {:?}", r.cells);
        assert_eq!(r.count("DSP48E1"), 1, "{what}: {:?}", r.cells);
        assert_eq!(
            r.luts(),
            0,
            "{what}: logic outside the slice: {:?}",
            r.cells
        );
        assert_eq!(
            r.ffs(),
            0,
            "{what}: registers outside the slice: {:?}",
            r.cells
        );
    }
    let mut pair = CascadePair {
        clock: Default::default(),
        enable: Default::default(),
        a: Default::default(),
        b: Default::default(),
        a2: Default::default(),
        b2: Default::default(),
        c: Default::default(),
        p: Default::default(),
        first: MulAdd::new(AddMode::Registered),
        second: MulAdd::new(AddMode::Cascade),
    };
    let r = yosys_synth_xc7(&emit(&mut pair, "mul_add_pair", "test").unwrap()).unwrap();
    println!("cascade pair: {:?}", r.cells);
    assert_eq!(r.count("DSP48E1"), 2, "{:?}", r.cells);
    assert_eq!(
        r.luts() + r.ffs(),
        0,
        "the chain left its slices: {:?}",
        r.cells
    );
    assert_eq!(
        r.count("CARRY4"),
        0,
        "an adder outside the slices: {:?}",
        r.cells
    );
}
