//! Writes the README's measured tables from `report/` (see `src/flows/report.rs`):
//! every `<!-- report:NAME -->` block of README.md is replaced by its
//! rendering of `report/sweep.json` and `report/bench-opencv.json`.
//!   cargo run --release --example readme_tables
//! `testbench/readme.rs` fails until the README matches.

use anyhow::{Context, Result};
use dwt_stereo::flows::report::{refresh, Reports};
use std::path::Path;

fn main() -> Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let reports = Reports::load(&root.join("report"))?;
    let path = root.join("README.md");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let new = refresh(&text, &reports)?;
    dwt_stereo::atomic::write_file(&path, new.as_bytes())?;
    println!(
        "{}: {}",
        path.display(),
        if new == text {
            "already current"
        } else {
            "tables rewritten"
        }
    );
    Ok(())
}
