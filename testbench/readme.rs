//! The README's figures are today's (`src/flows/report.rs`):
//! - every measured table in README.md equals its rendering of `report/`,
//!   the JSON the tools wrote (`dwt-stereo sweep`, `bench-opencv`);
//! - every resource, cycle and routed figure in `report/` was measured on the
//!   Verilog the code emits today (the fingerprint kept beside it);
//! - the README is a reference of about 300 lines, and no file of the
//!   repository tells how the project was made.
//!
//! On a failure: rerun the sweep (`dwt-stereo sweep --data
//! ../shared/data/middlebury --out report`), then
//! `cargo run --release --example readme_tables`.

use dwt_stereo::app::corerun::emit_core;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::flows::report::{blocks, render, Reports, BLOCKS};
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn readme() -> String {
    std::fs::read_to_string(root().join("README.md")).expect("README.md")
}

#[test]
fn readme_tables_equal_the_reports() {
    let r = Reports::load(&root().join("report")).unwrap();
    let found = blocks(&readme()).unwrap();
    let names: Vec<&str> = found.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, BLOCKS, "README's generated blocks");
    for (name, text) in &found {
        let want = render(name, &r).unwrap();
        assert!(
            text.trim_end() == want.trim_end(),
            "README block {name} is stale (cargo run --release --example readme_tables):\n--- README\n{text}\n--- report/\n{want}"
        );
    }
}

#[test]
fn reports_were_measured_on_todays_verilog() {
    let r = Reports::load(&root().join("report")).unwrap();
    let sw = &r.sweep;
    let stale = |what: &str| {
        format!(
            "report/sweep.json: {what} was measured on other Verilog than today's; \
             rerun `dwt-stereo sweep --data ../shared/data/middlebury --out report`"
        )
    };
    let mut checked = 0;
    let rows = sw.rows.iter().map(|row| (row, CoreConfig::core(row.dmax)));
    let presets = sw
        .presets
        .iter()
        .map(|row| (row, CoreConfig::preset(&row.core).unwrap()));
    for (row, cfg) in rows.chain(presets) {
        let main = emit_core(&cfg.with_size(sw.width, sw.height))
            .unwrap()
            .fingerprint();
        if let Some(x) = &row.synth {
            assert_eq!(
                x.verilog,
                main,
                "{}",
                stale(&format!("{} resources", row.core))
            );
            checked += 1;
        }
        for p in row.cpf.iter().chain(&row.cpf_sizes).filter(|p| p.measured) {
            let f = emit_core(&cfg.with_size(p.width, p.height))
                .unwrap()
                .fingerprint();
            assert_eq!(
                p.verilog,
                f,
                "{}",
                stale(&format!("{} cycles at {}x{}", row.core, p.width, p.height))
            );
            checked += 1;
        }
    }
    if let Some(route) = &r.route {
        let cfg = CoreConfig::preset(&route.core).unwrap();
        assert_eq!(
            (route.width, route.height, route.dmax),
            (cfg.width, cfg.height, cfg.dmax),
            "report/route-ecp5.json routed another frame than preset {}",
            route.core
        );
        assert_eq!(
            route.verilog,
            emit_core(&cfg).unwrap().fingerprint(),
            "report/route-ecp5.json was routed on other Verilog than today's; rerun \
             `dwt-stereo route --preset ecp5 --json > report/route-ecp5.json`"
        );
        checked += 1;
    }
    assert!(
        checked >= 8,
        "report/sweep.json holds {checked} measured figures"
    );
}

/// Text files of the repository (what a clone holds), without build output.
fn repository_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            if name != "target" && name != ".git" {
                repository_files(&p, out);
            }
        } else if [
            ".rs", ".md", ".toml", ".v", ".cpp", ".py", ".tcl", ".xdc", ".core", ".json",
        ]
        .iter()
        .any(|x| name.ends_with(x))
            || ["run", "run-tests", "bench-cores", "bench-opencv"].contains(&name.as_str())
        {
            out.push(p);
        }
    }
}

#[test]
fn readme_is_a_reference_and_no_file_is_a_journal() {
    let lines = readme().lines().count();
    assert!(
        lines <= 310,
        "README.md has {lines} lines (about 300 at most)"
    );
    let mut files = vec![];
    repository_files(root(), &mut files);
    // Written in pieces so that this file does not match itself.
    let word = ["ses", "sion"].concat();
    let stop = ["st", "op "].concat();
    for f in files {
        let Ok(text) = std::fs::read_to_string(&f) else {
            continue;
        };
        let lower = text.to_lowercase();
        for (n, line) in lower.lines().enumerate() {
            let journal = line.contains(&word)
                || line.match_indices(&stop).any(|(i, _)| {
                    line[i + stop.len()..]
                        .chars()
                        .next()
                        .is_some_and(|c| c.is_ascii_digit())
                });
            assert!(
                !journal,
                "{}:{}: the product's files speak of the product, not of how it was made:\n{}",
                f.display(),
                n + 1,
                text.lines().nth(n).unwrap_or("")
            );
        }
    }
}
