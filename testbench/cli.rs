//! The command line as a user meets it: bad input gives a one-line error, a
//! non-zero exit and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_dwt-stereo"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn tmpdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

fn write_png(path: &Path, w: u32, h: u32) {
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb([(x * 7) as u8, (y * 3) as u8, 9]));
    img.save(path).unwrap();
}

fn assert_fails(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "expected failure, stderr: {err}");
    assert!(err.contains(needle), "stderr lacks '{needle}': {err}");
    assert!(
        err.trim().lines().count() == 1,
        "error is not one line: {err}"
    );
}

#[test]
fn missing_input_file() {
    let d = tmpdir();
    let o = d.path().join("d.png");
    let out = run(&[
        "model",
        "--left",
        "/nonexistent/l.png",
        "--right",
        "/nonexistent/r.png",
        "-o",
        o.to_str().unwrap(),
    ]);
    assert_fails(&out, "/nonexistent/l.png");
    assert!(!o.exists());
}

#[test]
fn size_mismatch() {
    let d = tmpdir();
    let (l, r, o) = (
        d.path().join("l.png"),
        d.path().join("r.png"),
        d.path().join("o.png"),
    );
    write_png(&l, 80, 40);
    write_png(&r, 82, 40);
    let out = run(&[
        "model",
        "--left",
        l.to_str().unwrap(),
        "--right",
        r.to_str().unwrap(),
        "--preset",
        "core16",
        "-o",
        o.to_str().unwrap(),
    ]);
    assert_fails(&out, "left image is 80x40 but right image is 82x40");
    assert!(!o.exists());
    assert_eq!(
        std::fs::read_dir(d.path()).unwrap().count(),
        2,
        "no stray temp files"
    );
}

#[test]
fn dmax_wider_than_frame_and_too_small_frame() {
    let d = tmpdir();
    let (l, o) = (d.path().join("l.png"), d.path().join("o.png"));
    write_png(&l, 40, 40);
    let ls = l.to_str().unwrap();
    let out = run(&[
        "model",
        "--left",
        ls,
        "--right",
        ls,
        "--preset",
        "core64",
        "-o",
        o.to_str().unwrap(),
    ]);
    assert_fails(&out, "smaller than dmax 64");
    let s = d.path().join("s.png");
    write_png(&s, 40, 10);
    let ss = s.to_str().unwrap();
    let out = run(&[
        "model",
        "--left",
        ss,
        "--right",
        ss,
        "--preset",
        "core16",
        "-o",
        o.to_str().unwrap(),
    ]);
    assert_fails(&out, "window");
    assert!(!o.exists());
}

#[test]
fn bad_toml_key_and_unknown_preset() {
    let d = tmpdir();
    let c = d.path().join("c.toml");
    let mut text = dwt_stereo::config::CoreConfig::paper().to_toml();
    text.push_str("\nmystery_knob = 3\n");
    std::fs::write(&c, text).unwrap();
    let out = run(&[
        "model",
        "--config",
        c.to_str().unwrap(),
        "-o",
        "/dev/null/x.png",
    ]);
    assert_fails(&out, "mystery_knob");
    let out = run(&["model", "--preset", "core7", "-o", "/dev/null/x.png"]);
    assert_fails(&out, "unknown preset 'core7'");
}

/// `--help` names every preset the config knows.
#[test]
fn help_lists_every_preset() {
    let out = run(&["generate", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    let line = help
        .lines()
        .find(|l| l.contains("--preset"))
        .expect("--help has --preset");
    let listed: Vec<&str> = line
        .split("preset:")
        .nth(1)
        .expect("--preset's help lists the presets")
        .split(|c: char| c == ',' || c == '.' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .collect();
    assert_eq!(listed, dwt_stereo::config::PRESETS, "{line}");
}

#[test]
fn eval_without_data_directory() {
    let out = run(&["eval", "--data", "/nonexistent/middlebury"]);
    assert_fails(&out, "/nonexistent/middlebury");
}

#[test]
fn model_runs_on_the_bundled_pair() {
    let d = tmpdir();
    let o: PathBuf = d.path().join("sub/disp.png");
    let out = run(&["model", "--preset", "core32", "-o", o.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(&o).unwrap().to_luma8();
    assert_eq!(img.dimensions(), (320, 240));
    // The synthetic pair's ground truth is known: most pixels must be right.
    let gt = dwt_stereo::app::synthetic::default_pair().gt;
    let good = img
        .as_raw()
        .iter()
        .zip(&gt.data)
        .filter(|(&a, &b)| (a as i32 - b as i32).abs() <= 1)
        .count();
    assert!(
        good * 100 > gt.data.len() * 85,
        "only {good} of {} good",
        gt.data.len()
    );
}

#[test]
fn output_to_a_device_writes_through_it() {
    use std::os::unix::fs::FileTypeExt;
    let out = run(&["model", "--preset", "core16", "-o", "/dev/null"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(meta.file_type().is_char_device(), "/dev/null was replaced");
}

#[test]
fn example_configs_parse_and_paper_matches_the_preset() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/configs");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let c = dwt_stereo::config::CoreConfig::from_file(&p)
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        if p.file_name().unwrap() == "paper.toml" {
            assert_eq!(c, dwt_stereo::config::CoreConfig::paper());
        }
        n += 1;
    }
    assert!(n >= 3);
}

#[test]
fn a_failed_route_names_the_tool_and_keeps_its_log() {
    // A yosys that fails the way a mapping does: route's error names the
    // tool and its ERROR line, and --out holds the log that says why (a
    // temporary directory would take it away). Needs nextpnr-ecp5 present,
    // as the routed regression does.
    use std::os::unix::fs::PermissionsExt;
    let d = tmpdir();
    let yosys = d.path().join("yosys");
    std::fs::write(
        &yosys,
        "#!/bin/sh\n[ \"$1\" = -V ] && { echo 'Yosys 0.0 (fake)'; exit 0; }\n\
         echo 'ERROR: no valid mapping found for memory x.bank_0'\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&yosys, std::fs::Permissions::from_mode(0o755)).unwrap();
    let out_dir = d.path().join("route-out");
    let out = run(&[
        "route",
        "--preset",
        "ecp5",
        "--no-cache",
        "--yosys",
        yosys.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_fails(&out, "no valid mapping found for memory x.bank_0");
    let kept = out_dir.join("yosys.log");
    assert_fails(&out, &format!("(log: {})", kept.display()));
    let log = std::fs::read_to_string(&kept).expect("yosys.log kept");
    assert!(log.contains("ERROR: no valid mapping"), "{log}");
    assert!(
        !out_dir.join("route.json").exists(),
        "no report for a failed run"
    );
}
