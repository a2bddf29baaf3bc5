//! gen/ holds core-16, core-32 and core-64 at 1280x720 as the product ships
//! them, and constraints/ their XDC files: this fails when they are stale
//! (regenerate with `dwt-stereo generate --preset coreNN`), and checks that
//! the Verilog, the file list, the XDC, build.tcl, the .core and the VC707
//! wrapper agree on the top module, the part and the files. A small core's
//! VC707 wrapper is linted (Verilator, with stand-ins for the Xilinx
//! primitives) and checked against Xilinx's own cell library (yosys). The
//! shipped cores and `best` compile in Icarus (`iverilog -g2012 -Wall`)
//! without warnings.

use dwt_stereo::app::corerun::{constraint_files, emit_core, product_files, CoreRunError};
use dwt_stereo::config::CoreConfig;
use dwt_stereo::hdl::{Design, PortDir};
use dwt_stereo::vendor::xilinx::vc707::{self, MmcmSettings, MMCM_SPEED_2, VC707_PART};
use dwt_stereo::vendor::Family;
use std::path::Path;
use std::process::Command;

fn check_preset(preset: &str) {
    let cfg = CoreConfig::preset(preset).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("gen")
        .join(&cfg.name);
    let d = emit_core(&cfg).unwrap();
    let stale = |what: &str| {
        format!(
            "gen/{} is stale ({what}): run `dwt-stereo generate --preset {preset}`",
            cfg.name
        )
    };
    let mut expected: Vec<(String, String)> = d
        .modules()
        .iter()
        .map(|m| (Design::file_name(&m.name), m.text.clone()))
        .collect();
    expected.push(("files.f".into(), d.file_list()));
    expected.extend(product_files(&cfg, &d).unwrap());
    for (name, text) in &expected {
        let on_disk = std::fs::read_to_string(dir.join(name))
            .unwrap_or_else(|_| panic!("{}", stale(&format!("{name} missing"))));
        assert!(on_disk == *text, "{}", stale(&format!("{name} differs")));
    }
    let n_files = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(n_files, expected.len(), "{}", stale("extra files"));

    // The pieces agree with each other.
    let top = &cfg.name;
    let list: Vec<String> = d
        .file_list()
        .lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(
        list.last().unwrap(),
        &format!("{top}.v"),
        "top module file last"
    );
    let core = std::fs::read_to_string(dir.join(format!("{top}.core"))).unwrap();
    for f in &list {
        assert!(dir.join(f).is_file(), "{f} listed but missing");
        assert!(core.contains(&format!("      - {f}\n")), ".core lacks {f}");
    }
    assert!(core.contains(&format!("toplevel: {top}\n")));
    check_capi2_layout(&core);
    let top_v = std::fs::read_to_string(dir.join(format!("{top}.v"))).unwrap();
    assert!(top_v.contains(&format!("module {top}")), "top module name");
    assert!(
        top_v.contains("aclk") && top_v.contains("aresetn") && top_v.contains("s_axis_video_tdata")
    );
    match cfg.family().unwrap() {
        Family::Xilinx7 => {
            let tcl = std::fs::read_to_string(dir.join("build.tcl")).unwrap();
            let xdc = std::fs::read_to_string(dir.join(format!("{top}.xdc"))).unwrap();
            for f in &list {
                assert!(
                    tcl.contains(&format!("read_verilog [file join $here {f}]")),
                    "build.tcl lacks {f}"
                );
            }
            assert!(tcl.contains(&format!("set top {top}\n")));
            assert!(tcl.contains(&format!("set part {}\n", cfg.part)));
            assert!(core.contains(&format!("part: {}\n", cfg.part)));
            assert!(xdc.contains("[get_ports aclk]"));
            check_board_files(&cfg, &d, &dir);
        }
        Family::Ecp5(p) => {
            let sh = std::fs::read_to_string(dir.join("build.sh")).unwrap();
            let lpf = std::fs::read_to_string(dir.join(format!("{top}.lpf"))).unwrap();
            // The top is the placement harness, its file after the core's.
            assert!(sh.contains(&format!(
                "read_verilog {} {top}_route_harness.v; synth_ecp5 -top {top}_route_harness ",
                list.join(" ")
            )));
            let np = p.nextpnr_args().join(" ");
            assert!(sh.contains(&format!("{np} --json reports/{top}.json --lpf {top}.lpf")));
            assert!(lpf.contains(&format!(
                "FREQUENCY PORT \"aclk\" {:.6} MHZ;",
                cfg.clock_mhz
            )));
            assert!(core.contains("flow: trellis") && core.contains("file_type: LPF"));
            assert!(core.contains(&format!(
                "\"{}\", \"--package\", \"{}\"",
                p.nextpnr_args()[0],
                p.package
            )));
        }
    }
    assert_icarus_clean(&dir, top);

    // constraints/<name>/ holds exactly the XDC files, equal to gen/'s.
    let cdir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("constraints")
        .join(&cfg.name);
    let want = constraint_files(&cfg, &d).unwrap();
    for (name, text) in &want {
        let on_disk = std::fs::read_to_string(cdir.join(name)).unwrap_or_else(|_| {
            panic!(
                "{}",
                stale(&format!("constraints/{}/{name} missing", cfg.name))
            )
        });
        assert!(
            on_disk == *text,
            "{}",
            stale(&format!("constraints/{}/{name} differs", cfg.name))
        );
        assert_eq!(
            std::fs::read_to_string(dir.join(name)).unwrap(),
            on_disk,
            "gen/ and constraints/ disagree on {name}"
        );
    }
    assert_eq!(
        std::fs::read_dir(&cdir).unwrap().count(),
        want.len(),
        "{}",
        stale("extra files in constraints/")
    );
}

/// The .core file's YAML structure, by its indentation (the shape FuseSoC
/// parses): the five top-level keys, filesets and targets at two spaces,
/// every target's filesets defined, and no key deeper than its parent's
/// children allow.
fn check_capi2_layout(core: &str) {
    let keyed: Vec<(usize, &str)> = core
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| (l.len() - l.trim_start().len(), l.trim()))
        .collect();
    let top: Vec<&str> = keyed
        .iter()
        .filter(|(i, _)| *i == 0)
        .map(|(_, t)| t.split(':').next().unwrap())
        .collect();
    assert_eq!(
        top,
        ["CAPI=2", "name", "description", "filesets", "targets"],
        ".core top-level keys"
    );
    // A line is at most two spaces deeper than the key line above it.
    for w in keyed.windows(2) {
        let (above, line) = (w[0], w[1]);
        assert!(
            line.0 <= above.0 + 2 || line.1.starts_with("- ") && line.0 <= above.0 + 4,
            ".core: {:?} is too deep under {:?}",
            line.1,
            above.1
        );
        assert!(line.0 % 2 == 0, ".core: odd indent at {:?}", line.1);
    }
    let section = |name: &str| -> Vec<&str> {
        let at = keyed
            .iter()
            .position(|(i, t)| *i == 0 && t.starts_with(name))
            .unwrap();
        keyed[at + 1..]
            .iter()
            .take_while(|(i, _)| *i > 0)
            .filter(|(i, _)| *i == 2)
            .map(|(_, t)| t.split(':').next().unwrap())
            .collect()
    };
    let filesets = section("filesets:");
    let targets = section("targets:");
    assert!(
        filesets.contains(&"rtl") && targets.contains(&"lint"),
        "{filesets:?} {targets:?}"
    );
    for (_, t) in &keyed {
        if let Some(list) = t.strip_prefix("filesets: [") {
            for f in list.trim_end_matches(']').split(", ") {
                assert!(
                    filesets.contains(&f),
                    ".core target uses undefined fileset {f}"
                );
            }
        }
    }
}

/// `iverilog -g2012 -Wall` (a four-state simulator's compiler) warns about
/// nothing but the speed notes on `@*` blocks that read arrays.
fn assert_icarus_clean(dir: &Path, top: &str) {
    let warnings = dwt_stereo::sim::icarus_lint_dir(dir, top).unwrap();
    assert!(
        warnings.is_empty(),
        "iverilog -g2012 -Wall on {}:\n{}",
        dir.display(),
        warnings.join("\n")
    );
}

/// `best`'s structure (right-guided view mux, edge-aware up-sampler, grey
/// ring) compiles as cleanly in Icarus as the shipped cores.
#[test]
fn best_compiles_without_warnings_in_icarus() {
    let cfg = CoreConfig::preset("best").unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("best");
    emit_core(&cfg).unwrap().write_to(&dir).unwrap();
    assert_icarus_clean(&dir, &cfg.name);
}

/// A `.NAME(VALUE)` parameter of the MMCM instance in the wrapper.
fn mmcm_param(v: &str, name: &str) -> f64 {
    let key = format!(".{name}(");
    let at = v
        .find(&key)
        .unwrap_or_else(|| panic!("wrapper lacks {name}"))
        + key.len();
    let end = v[at..].find(')').unwrap() + at;
    v[at..end].trim().parse().unwrap()
}

/// The wrapper, board XDC, build.tcl board flow and .core board target of a
/// generated directory agree with each other and with the core.
fn check_board_files(cfg: &CoreConfig, d: &Design, dir: &Path) {
    let top = d.top();
    let btop = vc707::vc707_top(top);
    let v = std::fs::read_to_string(dir.join(format!("{btop}.v"))).unwrap();
    let tcl = std::fs::read_to_string(dir.join("build.tcl")).unwrap();
    let core = std::fs::read_to_string(dir.join(format!("{top}.core"))).unwrap();
    let bxdc = std::fs::read_to_string(dir.join("vc707.xdc")).unwrap();
    assert!(v.contains(&format!("module {btop} (")));
    // The core is instantiated once, with every port connected by name.
    assert_eq!(v.matches(&format!("    {top} core (")).count(), 1);
    for p in d.ports() {
        assert!(
            v.contains(&format!(".{n}({n})", n = p.name)),
            "wrapper leaves {} unconnected",
            p.name
        );
        if p.name != "aclk" && p.name != "aresetn" {
            let dir = if p.dir == PortDir::In {
                "input"
            } else {
                "output"
            };
            assert!(v.contains(&format!("    {dir} wire ")), "{}", p.name);
        }
    }
    for prim in [
        "IBUFDS #(",
        "MMCME2_BASE #(",
        "BUFG clkfb_bufg (",
        "BUFG aclk_bufg (",
    ] {
        assert!(v.contains(prim), "wrapper lacks {prim}");
    }
    // MMCM settings legal for the -2 speed grade, and aclk = the config's.
    let s = MmcmSettings {
        input_mhz: 1000.0 / mmcm_param(&v, "CLKIN1_PERIOD"),
        requested_mhz: cfg.clock_mhz,
        divclk_divide: mmcm_param(&v, "DIVCLK_DIVIDE") as u32,
        mult8: (mmcm_param(&v, "CLKFBOUT_MULT_F") * 8.0).round() as u32,
        div8: (mmcm_param(&v, "CLKOUT0_DIVIDE_F") * 8.0).round() as u32,
    };
    assert_eq!(s.input_mhz, 200.0);
    assert!(s.is_legal(&MMCM_SPEED_2), "{s:?}");
    assert!(
        (600.0..=1440.0).contains(&s.vco_mhz()),
        "VCO {}",
        s.vco_mhz()
    );
    assert!(
        s.error() <= vc707::CLOCK_TOLERANCE,
        "aclk {} MHz for {} MHz",
        s.achieved_mhz(),
        cfg.clock_mhz
    );
    // Board pins: clock and reset only.
    for pin in [
        "PACKAGE_PIN E19 [get_ports SYSCLK_P]",
        "PACKAGE_PIN E18 [get_ports SYSCLK_N]",
        "IOSTANDARD LVDS [get_ports {SYSCLK_P SYSCLK_N}]",
        "create_clock -period 5.000 -name sysclk [get_ports SYSCLK_P]",
        "PACKAGE_PIN AV40 [get_ports CPU_RESET]",
        "IOSTANDARD LVCMOS18 [get_ports CPU_RESET]",
        "set_false_path -from [get_ports CPU_RESET]",
    ] {
        assert!(bxdc.contains(pin), "vc707.xdc lacks {pin}");
    }
    assert_eq!(
        bxdc.matches("PACKAGE_PIN").count(),
        3,
        "only clock and reset pinned"
    );
    // build.tcl's board flow and the .core's board target.
    assert!(tcl.contains("-tclargs vc707"));
    assert!(tcl.contains(&format!("set top {btop}\n")));
    assert!(tcl.contains(&format!("set part {VC707_PART}\n")));
    assert!(tcl.contains(&format!("read_verilog [file join $here {btop}.v]")));
    assert!(tcl.contains("read_xdc [file join $here vc707.xdc]"));
    assert!(core.contains(&format!("toplevel: {btop}\n")));
    assert!(core.contains(&format!("      - {btop}.v: {{file_type: verilogSource}}\n")));
    assert!(core.contains("      - vc707.xdc: {file_type: xdc}\n"));
    assert!(core.contains(&format!("part: {VC707_PART}\n")));
    // Every file build.tcl reads exists.
    for line in tcl.lines() {
        let l = line.trim();
        if let Some(rest) = l
            .strip_prefix("read_verilog [file join $here ")
            .or_else(|| l.strip_prefix("read_xdc [file join $here "))
        {
            let f = rest.trim_end_matches(']');
            assert!(dir.join(f).is_file(), "build.tcl reads missing {f}");
        }
    }
}

fn small_config() -> CoreConfig {
    CoreConfig {
        name: "tiny_core".into(),
        ..CoreConfig::core(4).with_size(64, 32)
    }
}

/// A small core generated into a temp dir: every file the lists name exists,
/// top and part match, and the VC707 wrapper is lint-clean with the Xilinx
/// stand-ins and names only real ports and parameters of Xilinx's cells.
#[test]
fn small_core_board_wrapper_lints_and_matches_xilinx_cells() {
    let cfg = small_config();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("tiny_core");
    let cdir = tmp.path().join("constraints").join("tiny_core");
    let d = dwt_stereo::app::corerun::generate_with_constraints(&cfg, &dir, Some(&cdir)).unwrap();
    check_board_files(&cfg, &d, &dir);
    for (name, text) in constraint_files(&cfg, &d).unwrap() {
        assert_eq!(std::fs::read_to_string(cdir.join(&name)).unwrap(), text);
    }
    let tcl = std::fs::read_to_string(dir.join("build.tcl")).unwrap();
    assert!(
        tcl.contains("set top tiny_core\n") && tcl.contains(&format!("set part {}\n", cfg.part))
    );

    // Verilator -Wall on the wrapper, the core and the stand-ins.
    let stubs = Path::new(env!("CARGO_MANIFEST_DIR")).join("testbench/xilinx_stubs.v");
    assert_wrapper_lints(&dir, "tiny_core_vc707", &[stubs.as_path()]);

    // yosys against Xilinx's cell library: unknown ports or parameters fail.
    let files = std::fs::read_to_string(dir.join("files.f")).unwrap();
    let script = format!(
        "read_verilog -lib +/xilinx/cells_sim.v +/xilinx/cells_xtra.v; read_verilog {} tiny_core_vc707.v; hierarchy -check -top tiny_core_vc707",
        files.split_whitespace().collect::<Vec<_>>().join(" ")
    );
    let out = Command::new("yosys")
        .current_dir(&dir)
        .args(["-q", "-p", &script])
        .output()
        .expect("yosys runs (apt-get install yosys)");
    assert!(
        out.status.success(),
        "yosys hierarchy -check:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A clock the MMCM cannot make is a clear error, not a wrong wrapper.
#[test]
fn unreachable_clock_is_an_error() {
    let cfg = CoreConfig {
        clock_mhz: 2.0,
        ..small_config()
    };
    let tmp = tempfile::tempdir().unwrap();
    let e = dwt_stereo::app::corerun::generate(&cfg, &tmp.path().join("x")).unwrap_err();
    assert!(matches!(e, CoreRunError::Board(_)), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("aclk 2 MHz") && msg.contains("MMCM"), "{msg}");
    assert!(!tmp.path().join("x").exists(), "nothing written on error");
}

#[test]
fn gen_core16_is_current() {
    check_preset("core16");
}

#[test]
fn gen_core32_is_current() {
    check_preset("core32");
}

#[test]
fn gen_ecp5_is_current() {
    check_preset("ecp5");
}

#[test]
fn gen_core64_is_current() {
    check_preset("core64");
}

/// The ECP5 placement harness (`build.sh`'s and `route`'s top) is lint-clean
/// with the core under it, and leaves only the clock, the reset, din and
/// dout as pins.
#[test]
fn ecp5_placement_harness_lints_with_its_core() {
    let cfg = CoreConfig {
        name: "tiny_ecp5".into(),
        dmax: 4,
        ..CoreConfig::ecp5().with_size(64, 32)
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("tiny_ecp5");
    dwt_stereo::app::corerun::generate_with_constraints(&cfg, &dir, None).unwrap();
    let harness = std::fs::read_to_string(dir.join("tiny_ecp5_route_harness.v")).unwrap();
    assert!(
        harness.contains("module tiny_ecp5_route_harness (")
            && harness.contains("tiny_ecp5 core (")
    );
    let script = std::fs::read_to_string(dir.join("build.sh")).unwrap();
    assert!(script.contains("tiny_ecp5_route_harness.v; synth_ecp5 -top tiny_ecp5_route_harness "));
    assert_wrapper_lints(&dir, "tiny_ecp5_route_harness", &[]);
}

/// Verilator `-Wall` on the wrapper `top` (`top.v` in `dir`) over the core's
/// `files.f` and `extra` files: silent and successful.
fn assert_wrapper_lints(dir: &Path, top: &str, extra: &[&Path]) {
    let out = Command::new("verilator")
        .current_dir(dir)
        .args(["--lint-only", "-Wall", "--top-module", top, "-f", "files.f"])
        .arg(format!("{top}.v"))
        .args(extra)
        .output()
        .expect("verilator runs (apt-get install verilator)");
    let log = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success() && log.is_empty(), "verilator:\n{log}");
}
