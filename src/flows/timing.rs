//! A cell-delay timing estimate per top-level block: yosys
//! `synth_xilinx -family xc7 -flatten -abc9`, which keeps the 7-series cell
//! delays of yosys's Xilinx cell library, then `sta` on the flattened block.
//!
//! What it counts and what it does not (say so next to every number):
//! - cell delays only: no routing (on a real device routing is about as much
//!   again, hence the target of half the clock period);
//! - yosys 0.23 has no timing arcs for CARRY4 (and MUXF7/8): carry chains
//!   count as zero, so the path's CARRY4 cells are listed beside the number;
//! - a 96 ps BUFG at the clock root starts every path.
//!
//! Per block, not on the whole core: Debian's yosys 0.23 aborts in
//! `abc9_ops` on the whole flattened core-16, and every block boundary is a
//! register slice, so no register-to-register path crosses one (the slices
//! are measured too). Results are cached by the block's Verilog.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::flows::synth::{instance_tree, short_hash, yosys_exe, yosys_version, SynthError};
use crate::hdl::Design;
use crate::sim::SimError;

/// The critical path of one block.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlockTiming {
    /// Top-level instances of this module.
    pub instances: Vec<String>,
    pub module: String,
    /// Latest arrival (ns), cell delays only.
    pub arrival_ns: f64,
    /// LUTs on the critical path.
    pub luts: u64,
    /// CARRY4 cells on it (no delay counted for them in yosys 0.23).
    pub carry4: u64,
    /// The cell the path starts at, with its type and arc.
    pub start: String,
    /// Named nets along the path, from start to end.
    pub via: Vec<String>,
    pub yosys_seconds: f64,
    /// Set when yosys failed on this block (the log's last lines); the
    /// numbers are then zero. Debian's yosys 0.23 aborts in `abc9_ops` on
    /// the guided filter.
    #[serde(default)]
    pub failed: Option<String>,
}

/// A path line of `sta`: `    4178 name (LUT5.I2->O)`.
fn cell_of(line: &str) -> Option<(String, String)> {
    let t = line.trim();
    let (_, rest) = t.split_once(' ')?;
    let open = rest.rfind('(')?;
    let name = rest[..open].trim().to_string();
    let arc = rest[open + 1..].trim_end_matches(')').to_string();
    Some((name, arc))
}

/// Parses yosys `sta` output: the latest arrival and its path.
pub fn parse_sta(text: &str) -> Option<(f64, u64, u64, String, Vec<String>)> {
    let mut lines = text.lines();
    let head = lines.find(|l| l.starts_with("Latest arrival time in"))?;
    let ps: f64 = head
        .rsplit(' ')
        .next()?
        .trim_end_matches(':')
        .parse()
        .ok()?;
    let (mut luts, mut carry) = (0, 0);
    let mut start = String::new();
    let mut via = vec![];
    for l in lines {
        if l.starts_with("Arrival histogram") {
            break;
        }
        let t = l.trim();
        if t.starts_with('\\') {
            let n = t.trim_start_matches('\\');
            let n = n.split(' ').next().unwrap_or(n).to_string();
            if !n.ends_with("clock") && via.last() != Some(&n) {
                via.push(n);
            }
            continue;
        }
        if t.chars().next().is_some_and(|c| c.is_ascii_digit()) {
            if let Some((name, arc)) = cell_of(l) {
                let kind = arc.split('.').next().unwrap_or("");
                if kind.starts_with("LUT") {
                    luts += 1;
                }
                if kind == "CARRY4" {
                    carry += 1;
                }
                if !matches!(kind, "BUFG" | "<primary input>" | "<unknown>") && !arc.is_empty() {
                    start = format!("{} ({arc})", name.trim_start_matches('\\'));
                }
            }
        }
    }
    via.reverse();
    Some((ps / 1000.0, luts, carry, start, via))
}

/// `module` and every module below it, in the design's dependency order.
fn subtree_modules<'a>(
    d: &'a Design,
    tree: &BTreeMap<String, Vec<(String, String)>>,
    module: &str,
) -> Vec<&'a crate::hdl::Module> {
    let mut want = BTreeSet::new();
    let mut stack = vec![module.to_string()];
    while let Some(m) = stack.pop() {
        if want.insert(m.clone()) {
            stack.extend(tree.get(&m).into_iter().flatten().map(|(c, _)| c.clone()));
        }
    }
    d.modules()
        .iter()
        .filter(|m| want.contains(&m.name))
        .collect()
}

/// The cell-delay estimate of every distinct top-level block of `d`, in
/// the order the top instantiates them, or with `whole` of the whole core
/// flattened in one run (one row). `progress` is told each module before
/// its run.
pub fn block_timing(
    d: &Design,
    whole: bool,
    yosys: Option<&Path>,
    cache_dir: Option<&Path>,
    mut progress: impl FnMut(&str),
) -> Result<Vec<BlockTiming>, SynthError> {
    let exe = yosys_exe(yosys)?;
    let version = yosys_version(&exe)?;
    let tree = instance_tree(d);
    let kids = if whole {
        vec![(d.top().to_string(), d.top().to_string())]
    } else {
        tree.get(d.top()).cloned().unwrap_or_default()
    };
    let mut seen = BTreeSet::new();
    let mut out = vec![];
    let tmp = tempfile::tempdir().map_err(|e| SynthError::Io {
        path: std::env::temp_dir(),
        source: e,
    })?;
    let dir = tmp.path().join("v");
    d.write_to(&dir).map_err(SimError::from)?;
    for (module, _) in &kids {
        if !seen.insert(module.clone()) {
            continue;
        }
        let instances: Vec<String> = kids
            .iter()
            .filter(|(m, _)| m == module)
            .map(|(_, i)| i.clone())
            .collect();
        // Only the block's own modules: reading the whole core for every
        // block would repeat most of each run's time.
        let mods = subtree_modules(d, &tree, module);
        let files: Vec<String> = mods.iter().map(|m| Design::file_name(&m.name)).collect();
        let script = format!(
            "read_verilog {}\nhierarchy -check -top {module}\nsynth_xilinx -family xc7 -flatten -abc9 -noiopad -top {module}\ntee -q -o sta.txt sta\n",
            files.join(" ")
        );
        let sources: String = mods.iter().map(|m| m.text.as_str()).collect();
        let key = short_hash(&[
            sources.as_bytes(),
            script.as_bytes(),
            version.as_bytes(),
            b"sta-cache-v2",
        ]);
        let cache: Option<PathBuf> = cache_dir.map(|c| c.join(format!("sta-{module}-{key}.json")));
        if let Some(t) = cache
            .as_ref()
            .and_then(|p| std::fs::read_to_string(p).ok())
            .and_then(|t| serde_json::from_str::<BlockTiming>(&t).ok())
        {
            out.push(BlockTiming { instances, ..t });
            continue;
        }
        progress(module);
        let sp = dir.join("sta.ys");
        std::fs::write(&sp, &script).map_err(|e| SynthError::Io {
            path: sp.clone(),
            source: e,
        })?;
        let _ = std::fs::remove_file(dir.join("sta.txt"));
        let t = Instant::now();
        let res = Command::new(&exe)
            .current_dir(&dir)
            .args(["-q", "-l", "sta.log", "-s", "sta.ys"])
            .output()
            .map_err(|e| SynthError::Io {
                path: exe.clone(),
                source: e,
            })?;
        let secs = t.elapsed().as_secs_f64();
        let text = std::fs::read_to_string(dir.join("sta.txt")).unwrap_or_default();
        let parsed = parse_sta(&text);
        if res.status.success() && parsed.is_none() && !text.contains("Latest arrival") {
            // No register in the block (a bus concatenation): no path.
            continue;
        }
        let Some((ns, luts, carry4, start, via)) = parsed.filter(|_| res.status.success()) else {
            let log = std::fs::read_to_string(dir.join("sta.log")).unwrap_or_default();
            let tail: Vec<&str> = log
                .lines()
                .rev()
                .filter(|l| !l.trim().is_empty())
                .take(2)
                .collect();
            let why = format!(
                "yosys {} after {secs:.0} s; log ends: {}",
                res.status,
                tail.into_iter().rev().collect::<Vec<_>>().join(" / ")
            );
            out.push(BlockTiming {
                instances,
                module: module.clone(),
                arrival_ns: 0.0,
                luts: 0,
                carry4: 0,
                start: String::new(),
                via: vec![],
                yosys_seconds: secs,
                failed: Some(why),
            });
            continue;
        };
        let bt = BlockTiming {
            instances,
            module: module.clone(),
            arrival_ns: ns,
            luts,
            carry4,
            start,
            via,
            yosys_seconds: secs,
            failed: None,
        };
        if let Some(p) = &cache {
            if let Ok(text) = serde_json::to_string(&bt) {
                let _ = crate::atomic::write_file(p, text.as_bytes());
            }
        }
        out.push(bt);
    }
    Ok(out)
}

/// Markdown table of [`block_timing`]'s result.
pub fn to_markdown(rows: &[BlockTiming], clock_mhz: f64, yosys_version: &str) -> String {
    let mut s = String::from(
        "| block (instances) | cell delay (ns) | LUTs on path | CARRY4 on path | starts at |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        if let Some(why) = &r.failed {
            s.push_str(&format!(
                "| {} ({}) | not measured: {why} | | | |\n",
                r.module,
                r.instances.join(", ")
            ));
            continue;
        }
        s.push_str(&format!(
            "| {} ({}) | {:.2} | {} | {} | {} |\n",
            r.module,
            r.instances.join(", "),
            r.arrival_ns,
            r.luts,
            r.carry4,
            r.start
        ));
    }
    if let Some(w) = rows
        .iter()
        .filter(|r| r.failed.is_none())
        .max_by(|a, b| a.arrival_ns.total_cmp(&b.arrival_ns))
    {
        let half = 500.0 / clock_mhz;
        s.push_str(&format!(
            "\nLatest arrival: {:.2} ns in {} (from {}, via {}); {} LUTs and {} CARRY4 on the path. \
             Target: at most {half:.2} ns, half the {:.2} ns period, the other half left to routing: {}. \
             yosys estimate ({yosys_version}): cell delays of `synth_xilinx -abc9` + `sta`, no routing{}.\n",
            w.arrival_ns,
            w.module,
            w.start,
            if w.via.is_empty() { "-".into() } else { w.via.join(" -> ") },
            w.luts,
            w.carry4,
            2.0 * half,
            if w.arrival_ns <= half { "met" } else { "not met" },
            if yosys_version.starts_with("Yosys 0.23") {
                ", and no delay for CARRY4 or MUXF7/8 (yosys 0.23 has no timing arcs for them)"
            } else {
                ""
            }
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_yosys_sta_path() {
        let text = "75. Executing STA pass (static timing analysis).\n\
Latest arrival time in 'core16_median' is 4178:\n\
    4178 (<unknown>)\n\
           $abc$20121$aiger20120$993\n\
    4178 $abc$20121$lut$aiger20120$993 (LUT5.I2->O)\n\
           $techmap20287$abc$20121$lut$aiger20120$993.A [2]\n\
    3771 $abc$20121$lut$aiger20120$985 (LUT4.I1->O)\n\
    3500 $abc$1 (CARRY4.CI->CO)\n\
           \\line0.read_data [2]\n\
    2550 line0.mem.0.0 (RAMB18E1.CLKARDCLK->DOADO)\n\
           \\bank1.clock\n\
      96 $auto$clkbufmap.cc:261:execute$20706 (BUFG.I->O)\n\
       0   \\clock (<primary input>)\n\
Arrival histogram:\n";
        let (ns, luts, carry, start, via) = parse_sta(text).expect("parses");
        assert!((ns - 4.178).abs() < 1e-9);
        assert_eq!((luts, carry), (2, 1));
        assert_eq!(start, "line0.mem.0.0 (RAMB18E1.CLKARDCLK->DOADO)");
        assert_eq!(via, vec!["line0.read_data".to_string()]);
        assert!(parse_sta("no sta here").is_none());
    }
}
