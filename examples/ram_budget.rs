//! Where the guided filter's block RAM goes, per volume column, for the
//! filter as built and for the layouts that store less (`src/rtl/ram_budget.rs`):
//! `cargo run --release --example ram_budget -- [preset ...]` (default
//! core64 best). Prints Markdown.

use anyhow::{Context, Result};
use dwt_stereo::config::CoreConfig;
use dwt_stereo::rtl::ram_budget::{as_built, layouts};

fn main() -> Result<()> {
    let mut presets: Vec<String> = std::env::args().skip(1).collect();
    if presets.is_empty() {
        presets = vec!["core64".into(), "best".into()];
    }
    for name in &presets {
        let cfg = CoreConfig::preset(name).with_context(|| format!("preset {name}"))?;
        let (w, dmax) = (cfg.width, cfg.dmax);
        println!(
            "### `{name}`: {w}x{}, dmax {dmax}, window {}\n",
            cfg.height,
            cfg.window()
        );
        println!("| store (as built) | bits per column per disparity | bits per column, shared |");
        println!("|---|---|---|");
        for s in as_built(&cfg)? {
            println!("| {} | {:.1} | {:.1} |", s.name, s.per_disparity, s.shared);
        }
        println!();
        println!(
            "| layout | bits per column per disparity | RAMB36 per disparity | filter RAMB36 at dmax {dmax} | DSP48E1 added per disparity | recomputes |"
        );
        println!("|---|---|---|---|---|---|");
        for l in layouts(&cfg)? {
            println!(
                "| {} | {:.1} | {:.2} | {:.1} | {:.1} | {} |",
                l.name,
                l.per_disparity_bits(),
                l.tiles_per_disparity(w),
                l.filter_tiles(w, dmax),
                l.added_dsps_per_disparity,
                l.recomputes
            );
        }
        println!();
    }
    Ok(())
}
