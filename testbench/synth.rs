//! `synth --json` and `sweep --quick` on a small core (dmax 4, 64x32), through
//! the command line: yosys maps the multipliers to DSP48E1 and the line
//! buffers to block RAM, and the sweep writes its Markdown, JSON and plots.
//! The two tests share one yosys run (a result cache in a temp dir) and run
//! one after the other.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dwt-stereo"));
    c.env("DWT_STEREO_SYNTH_CACHE", cache());
    c
}

/// Synthesis results shared by the tests of this binary (fresh each run).
fn cache() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

/// yosys and Verilator are heavy: one test at a time.
fn serial() -> std::sync::MutexGuard<'static, ()> {
    static M: Mutex<()> = Mutex::new(());
    M.lock().unwrap_or_else(|e| e.into_inner())
}

/// The small core, named as `sweep --dmax 4` names it (so the sweep finds
/// the synth test's result in the cache).
fn small_config(dir: &Path) -> PathBuf {
    let mut cfg = dwt_stereo::config::CoreConfig::core(4).with_size(64, 32);
    cfg.name = "core4".into();
    let p = dir.join("small.toml");
    std::fs::write(&p, cfg.to_toml()).unwrap();
    p
}

fn synth_json(cfg: &Path) -> serde_json::Value {
    let out = bin()
        .args(["synth", "--json", "--config"])
        .arg(cfg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "synth failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("synth --json prints JSON")
}

#[test]
fn synth_json_small_core() {
    let _g = serial();
    let tmp = tempfile::tempdir().unwrap();
    let v = synth_json(&small_config(tmp.path()));
    assert!(v["estimator"].as_str().unwrap().starts_with("yosys 0."));
    assert!(v["estimator"]
        .as_str()
        .unwrap()
        .ends_with("synth_xilinx -family xc7"));
    assert_eq!(v["note"], "yosys estimates, not Vivado results");
    assert_eq!(v["part"], "xc7vx485tffg1761-2");
    assert_eq!(v["device"]["lut"], 303_600);
    assert_eq!(v["device"]["ramb36"], 1030);
    assert_eq!(v["fits"], true);
    let t = &v["total"];
    let n = |x: &serde_json::Value, k: &str| x[k].as_u64().unwrap_or_else(|| panic!("{k}"));
    assert!(n(t, "lut") > 1000 && n(t, "ff") > 1000, "{t}");
    assert_eq!(n(t, "latch"), 0, "no latches");
    assert_eq!(n(t, "bram18_equiv"), n(t, "ramb18") + 2 * n(t, "ramb36"));
    assert!(v["lut_levels"].as_u64().unwrap() > 0);

    // Table V rows, in order, adding up to the total.
    let blocks = v["blocks"].as_array().unwrap();
    let names: Vec<&str> = blocks
        .iter()
        .map(|b| b["block"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "DWT",
            "CVC",
            "GIF",
            "WTA",
            "up-sampling",
            "LR check",
            "median",
            "other"
        ]
    );
    for k in ["lut", "ff", "dsp", "ramb18", "ramb36", "srl", "carry"] {
        let sum: u64 = blocks.iter().map(|b| n(b, k)).sum();
        assert_eq!(sum, n(t, k), "blocks add up to the total {k}");
    }
    let b = |name: &str| &blocks[names.iter().position(|x| *x == name).unwrap()];
    let bram = |x: &serde_json::Value| n(x, "ramb18") + n(x, "ramb36");
    // The guided filter's multipliers map to DSP48E1, and only they.
    assert!(n(b("GIF"), "dsp") >= 4, "{}", b("GIF"));
    assert_eq!(n(t, "dsp"), n(b("GIF"), "dsp"));
    // Line buffers map to block RAM: the DWT's row, the box filters' rows,
    // the median's two rows.
    for name in ["DWT", "GIF", "median"] {
        assert!(bram(b(name)) > 0, "{name} has no block RAM: {}", b(name));
    }
    assert_eq!(bram(b("CVC")), 0);
}

#[test]
fn sweep_quick_small_core() {
    let _g = serial();
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_config(tmp.path());
    let out = tmp.path().join("report");
    let t = std::time::Instant::now();
    let o = bin()
        .args(["sweep", "--quick", "--dmax", "4", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "sweep failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("sweep --quick: {:.0} s", t.elapsed().as_secs_f64());
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    for h in [
        "## Table III layout",
        "## Table IV layout",
        "## Table V layout",
        "## Table VI layout",
        "yosys estimates, not Vivado results",
        "| paper, Proposed (Vivado) | 1280*720 | 64 | 107 | 103 | 6075 | 9.73 |",
        "| this core4 (yosys) | 64*32 | 4 |",
        "| Proposed (paper) | 886 | 1038 | 2164 | - |",
        "| this core4 | - | - | - | **",
        "| core4 | 64x32 |",
        "| core4 | 96x48 |",
    ] {
        assert!(md.contains(h), "sweep.md lacks {h:?}:\n{md}");
    }
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    let row = &js["rows"][0];
    assert_eq!(row["dmax"], 4);
    let cycles = row["cpf"]["cycles"].as_u64().unwrap();
    assert!(cycles >= 64 * 32, "one pixel per clock at best: {cycles}");
    let fps = row["fps"].as_f64().unwrap();
    assert!((fps - 150e6 / cycles as f64).abs() < 1e-6);
    let mde = row["mde_per_s"].as_f64().unwrap();
    assert!((mde - (64 * 32 * 4) as f64 * fps / 1e6).abs() < 1e-6);
    assert!(js["fit"]["points"].as_u64().unwrap() == 2);
    for (png, w, h) in [("resources.png", 960, 640), ("cpf.png", 900, 520)] {
        let img = image::open(out.join(png)).unwrap();
        assert_eq!((img.width(), img.height()), (w, h), "{png}");
    }
    // Nothing but the report (no temp files left behind).
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["cpf.png", "resources.png", "sweep.json", "sweep.md"]
    );
}
