//! gen/ holds core-16, core-32 and core-64 at 1280x720 as the product ships
//! them: this fails when they are stale (regenerate with
//! `dwt-stereo generate --preset coreNN`), and checks that the Verilog, the
//! file list, the XDC, build.tcl and the .core agree on the top module, the
//! part and the files.

use dwt_stereo::config::CoreConfig;
use dwt_stereo::corerun::{emit_core, product_files};
use dwt_stereo::hdl::Design;
use std::path::Path;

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
    expected.extend(product_files(&cfg, &d));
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
    let tcl = std::fs::read_to_string(dir.join("build.tcl")).unwrap();
    let core = std::fs::read_to_string(dir.join(format!("{top}.core"))).unwrap();
    let xdc = std::fs::read_to_string(dir.join(format!("{top}.xdc"))).unwrap();
    for f in &list {
        assert!(dir.join(f).is_file(), "{f} listed but missing");
        assert!(
            tcl.contains(&format!("read_verilog [file join $here {f}]")),
            "build.tcl lacks {f}"
        );
        assert!(core.contains(&format!("      - {f}\n")), ".core lacks {f}");
    }
    assert!(tcl.contains(&format!("set top {top}\n")));
    assert!(tcl.contains(&format!("set part {}\n", cfg.part)));
    assert!(core.contains(&format!("toplevel: {top}\n")));
    assert!(core.contains(&format!("part: {}\n", cfg.part)));
    assert!(xdc.contains("[get_ports aclk]"));
    let top_v = std::fs::read_to_string(dir.join(format!("{top}.v"))).unwrap();
    assert!(top_v.contains(&format!("module {top}")), "top module name");
    assert!(
        top_v.contains("aclk") && top_v.contains("aresetn") && top_v.contains("s_axis_video_tdata")
    );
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
fn gen_core64_is_current() {
    check_preset("core64");
}
