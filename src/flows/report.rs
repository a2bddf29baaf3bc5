//! The README's measured tables, rendered from what the tools wrote into
//! `report/`: `sweep.json` (`dwt-stereo sweep --data ... --out report`:
//! resources, cycles per frame, accuracy) and `bench-opencv.json`
//! (`bash testbench/bench-opencv ../shared/data --json-out
//! report/bench-opencv.json`: the model's speed beside OpenCV's) and
//! `route-ecp5.json` (`dwt-stereo route --preset ecp5 --json`: the ECP5
//! preset placed and routed by nextpnr).
//!
//! In the README each table sits between `<!-- report:NAME -->` and
//! `<!-- /report -->`. `testbench/readme.rs` fails when a block differs from
//! [`render`] of today's `report/`, and when a figure in `report/` was
//! measured on other Verilog than the code emits today (the JSON keeps the
//! `Design::fingerprint` of what was synthesised and simulated). So a table
//! cannot silently go stale: change the RTL, rerun the sweep, and
//! `cargo run --release --example readme_tables` writes the new tables in.

use crate::flows::sweep::{paper, Accuracy, CoreRow, SweepReport};
use crate::vendor::lattice::route::RouteReport;
use std::fmt::Write as _;
use std::path::Path;

/// The README's generated blocks, in the order they appear.
pub const BLOCKS: &[&str] = &[
    "accuracy",
    "cycles",
    "resources",
    "per-disparity",
    "routed",
    "model-speed",
    "simulation-speed",
];

/// What `report/` holds.
pub struct Reports {
    pub sweep: SweepReport,
    /// `bench_opencv.py --json-out`, as written.
    pub opencv: Option<serde_json::Value>,
    /// `route --preset ecp5 --json`, as written.
    pub route: Option<RouteReport>,
}

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("cannot read {path}: {msg}")]
    Read { path: String, msg: String },
    #[error("README block {0}: {1}")]
    Block(String, String),
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ReportError> {
    let err = |msg: String| ReportError::Read {
        path: path.display().to_string(),
        msg,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    serde_json::from_str(&text).map_err(|e| err(e.to_string()))
}

impl Reports {
    pub fn load(dir: &Path) -> Result<Reports, ReportError> {
        let opencv = dir.join("bench-opencv.json");
        let route = dir.join("route-ecp5.json");
        Ok(Reports {
            route: if route.is_file() {
                Some(read_json(&route)?)
            } else {
                None
            },
            sweep: read_json(&dir.join("sweep.json"))?,
            opencv: if opencv.is_file() {
                Some(read_json(&opencv)?)
            } else {
                None
            },
        })
    }

    fn core(&self, name: &str) -> Option<&CoreRow> {
        self.sweep
            .rows
            .iter()
            .chain(&self.sweep.presets)
            .find(|r| r.core == name)
    }
}

/// The paper's Table II ("Proposed"): nonocc, all, disc per scene.
const PAPER_TABLE_II: [(&str, [f64; 3]); 4] = [
    ("tsukuba", [4.5, 6.72, 11.34]),
    ("venus", [2.3, 3.88, 9.8]),
    ("teddy", [8.61, 14.2, 18.04]),
    ("cones", [7.28, 14.67, 15.07]),
];
const PAPER_AVERAGE: f64 = 9.73;

fn machine_line(r: &SweepReport) -> String {
    let m = &r.machine;
    format!("{}, {} cores, {}", m.cpu, m.cores, m.date)
}

fn accuracy_row(s: &mut String, what: &str, a: &Accuracy) {
    let cells: Vec<String> = PAPER_TABLE_II
        .iter()
        .map(|(scene, _)| {
            a.scenes
                .iter()
                .find(|(n, _)| n == scene)
                .map_or("- | - | -".into(), |(_, x)| {
                    format!("{:.2} | {:.2} | {:.2}", x.nonocc, x.all, x.disc)
                })
        })
        .collect();
    let _ = writeln!(
        s,
        "| {what} | {} | **{:.2}** |",
        cells.join(" | "),
        a.average
    );
}

fn accuracy(r: &Reports) -> Result<String, String> {
    let paper_row = r
        .core("core64")
        .and_then(|c| c.accuracy.as_ref())
        .ok_or("sweep.json has no core64 accuracy (run the sweep with --data)")?;
    let best = r
        .core("best")
        .and_then(|c| c.accuracy.as_ref())
        .ok_or("sweep.json has no best accuracy (run the sweep with --presets best --data)")?;
    let float = r
        .sweep
        .float_accuracy
        .as_ref()
        .ok_or("sweep.json has no float reference (run the sweep with --data)")?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| % bad pixels (threshold 1) | tsukuba nonocc | all | disc | venus nonocc | all | disc | teddy nonocc | all | disc | cones nonocc | all | disc | average |"
    );
    let _ = writeln!(s, "|---|{}", "---|".repeat(13));
    let cells: Vec<String> = PAPER_TABLE_II
        .iter()
        .map(|(_, v)| format!("{} | {} | {}", v[0], v[1], v[2]))
        .collect();
    let _ = writeln!(
        s,
        "| paper, Table II | {} | **{PAPER_AVERAGE}** |",
        cells.join(" | ")
    );
    accuracy_row(&mut s, "`paper`, golden model = RTL", paper_row);
    accuracy_row(&mut s, "`paper`, float reference", float);
    accuracy_row(&mut s, "`best`, golden model = RTL", best);
    let _ = writeln!(
        s,
        "\nThe golden model on the four Middlebury pairs, each at its ndisp (`dwt-stereo sweep --data`, {}). \
         The Verilated core gives the same twelve numbers: CI runs `eval --engine rtl` for both presets and \
         requires them equal to `--engine model`.",
        machine_line(&r.sweep)
    );
    Ok(s)
}

fn kcycles(c: u64) -> String {
    format!("{:.1}", c as f64 / 1e3)
}

fn cycles(r: &Reports) -> Result<String, String> {
    let sw = &r.sweep;
    let sizes: Vec<(usize, usize)> = {
        let mut v: Vec<(usize, usize)> = sw
            .rows
            .first()
            .ok_or("sweep.json has no cores")?
            .cpf_sizes
            .iter()
            .map(|p| (p.width, p.height))
            .collect();
        v.push((sw.width, sw.height));
        v.sort_by_key(|&(w, h)| w * h);
        v
    };
    let mut s = String::new();
    let head: Vec<String> = sizes.iter().map(|(w, h)| format!("{w}x{h}")).collect();
    let _ = writeln!(s, "| cycles x 10^3 | {} |", head.join(" | "));
    let _ = writeln!(s, "|---|{}", "---|".repeat(sizes.len()));
    for (name, v) in paper::TABLE_VI {
        let cells: Vec<String> = sizes
            .iter()
            .map(|sz| {
                paper::TABLE_VI_SIZES
                    .iter()
                    .position(|p| p == sz)
                    .map_or("-".into(), |k| v[k].to_string())
            })
            .collect();
        let _ = writeln!(s, "| {name} | {} |", cells.join(" | "));
    }
    for row in sw.rows.iter().chain(&sw.presets) {
        let cells: Vec<String> = sizes
            .iter()
            .map(|&(w, h)| {
                row.cpf
                    .iter()
                    .chain(&row.cpf_sizes)
                    .find(|p| p.width == w && p.height == h)
                    .map_or("-".into(), |p| {
                        if p.measured {
                            format!("**{}**", kcycles(p.cycles))
                        } else {
                            format!("{} (fit)", kcycles(p.cycles))
                        }
                    })
            })
            .collect();
        let _ = writeln!(s, "| this {} | {} |", row.core, cells.join(" | "));
    }
    let _ = writeln!(
        s,
        "\nOne frame from its first input beat to its last output beat, pipeline drain included. \
         Bold: measured in Verilator ({}), every pixel equal to the golden model; \"fit\": the \
         smallest core's fit plus this core's measured offset.",
        sw.machine.verilator
    );
    if let Some(f) = &sw.fit {
        let _ = writeln!(
            s,
            "Over {} sizes of {}: CPF = W*H + {:.2}*W + {:.2}*H + {:.0} (largest residual {:.0} cycles).",
            f.points, sw.rows[0].core, f.a, f.b, f.c, f.max_residual
        );
    }
    if let Some(f) = &sw.period_fit {
        let main: Vec<String> = sw
            .rows
            .iter()
            .chain(&sw.presets)
            .filter_map(|row| {
                let p = row.cpf.as_ref()?;
                Some(format!(
                    "{} {} ({:.3} x W*H)",
                    row.core,
                    p.period?,
                    p.period? as f64 / (p.width * p.height) as f64
                ))
            })
            .collect();
        let _ = writeln!(
            s,
            "Back to back a frame takes W*H + {:.2}*W + {:.2}*H + {:.0} cycles (largest residual {:.0}); \
             at {}x{}: {}.",
            f.a,
            f.b,
            f.c,
            f.max_residual,
            sw.width,
            sw.height,
            main.join(", ")
        );
    }
    Ok(s)
}

fn resources(r: &Reports) -> Result<String, String> {
    let sw = &r.sweep;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| core, 1280x720 | LUT | FF | DSP48E1 | BRAM (36 kb tiles) | LUT levels | of the xc7vx485t (LUT / FF / DSP / BRAM) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    let mut estimator = None;
    let mut ours = |s: &mut String, row: &CoreRow| {
        let Some(x) = &row.synth else {
            return;
        };
        estimator = Some((x.estimator.clone(), x.mode));
        let (t, d) = (&x.total, &x.device);
        let pct = |a: f64, b: u64| format!("{:.1} %", 100.0 * a / b as f64);
        let _ = writeln!(
            s,
            "| this {} | {} | {} | {} | {} | {} | {} / {} / {} / {} |",
            row.core,
            t.slice_luts(),
            t.ff,
            t.dsp,
            t.bram_tiles(),
            x.lut_levels,
            pct(t.slice_luts() as f64, d.lut),
            pct(t.ff as f64, d.ff),
            pct(t.dsp as f64, d.dsp),
            pct(t.bram_tiles(), d.ramb36)
        );
    };
    for row in &sw.rows {
        if let Some(p) = paper::TABLE_IV.iter().find(|t| t.0 == row.dmax) {
            let _ = writeln!(
                s,
                "| paper, core-{} (Vivado) | {} | {} | {} | {} | - | - |",
                p.0, p.1, p.2, p.3, p.4
            );
        }
        ours(&mut s, row);
    }
    for row in &sw.presets {
        ours(&mut s, row);
    }
    let (est, mode) =
        estimator.ok_or("sweep.json has no synthesis (run it without --skip-synth)")?;
    let _ = writeln!(
        s,
        "\n{est}, {mode} (`dwt-stereo sweep`, {}): **yosys estimates, not Vivado results**; the paper's rows are Vivado's. \
         LUT counts logic, SRL and LUT RAM, as Vivado's slice LUTs do; BRAM is RAMB36 + RAMB18 / 2. \
         LUT levels: the longest register-to-register path in the mapped netlist (carry chains not counted).",
        machine_line(sw)
    );
    Ok(s)
}

fn per_disparity(r: &Reports) -> Result<String, String> {
    let sw = &r.sweep;
    let synthesised: Vec<&CoreRow> = sw.rows.iter().filter(|x| x.synth.is_some()).collect();
    let (Some(a), Some(b)) = (synthesised.first(), synthesised.last()) else {
        return Err("sweep.json has no synthesised cores".into());
    };
    if a.dmax == b.dmax {
        return Err("sweep.json needs two synthesised cores".into());
    }
    let (xa, xb) = (a.synth.as_ref().unwrap(), b.synth.as_ref().unwrap());
    let n = (b.dmax - a.dmax) as f64;
    let d = |p: u64, q: u64| (q as f64 - p as f64) / n;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| per added disparity | LUT | FF | DSP48E1 | BRAM tiles |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    let _ = writeln!(
        s,
        "| this core, {} -> {} (yosys) | {:.0} | {:.0} | {:.1} | {:.2} |",
        a.core,
        b.core,
        d(xa.total.slice_luts(), xb.total.slice_luts()),
        d(xa.total.ff, xb.total.ff),
        d(xa.total.dsp, xb.total.dsp),
        (xb.total.bram_tiles() - xa.total.bram_tiles()) / n
    );
    let pa = paper::TABLE_IV.iter().find(|t| t.0 == a.dmax);
    let pb = paper::TABLE_IV.iter().find(|t| t.0 == b.dmax);
    if let (Some(pa), Some(pb)) = (pa, pb) {
        let _ = writeln!(
            s,
            "| paper, core-{} -> core-{} (Vivado) | {:.0} | {:.0} | {:.1} | {:.2} |",
            pa.0,
            pb.0,
            d(pa.1, pb.1),
            d(pa.2, pb.2),
            d(pa.3, pb.3),
            d(pa.4, pb.4)
        );
    }
    let _ = writeln!(
        s,
        "| the design's budget per added disparity | ~700 | ~900 | ~6 | 3.6 |"
    );
    Ok(s)
}

fn model_speed(r: &Reports) -> Result<String, String> {
    let j = r
        .opencv
        .as_ref()
        .ok_or("report/bench-opencv.json is missing (bash testbench/bench-opencv ../shared/data --json-out report/bench-opencv.json)")?;
    let table = j["table"]
        .as_array()
        .ok_or("bench-opencv.json has no table")?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| 1280x720, 64 disparities | threads | median ms / frame | model speed-up |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    for row in table {
        let what = row["what"].as_str().unwrap_or("?");
        let sp = row["model_speedup"]
            .as_f64()
            .map_or("-".into(), |v| format!("{v:.2}"));
        let _ = writeln!(
            s,
            "| {what} | {} | {:.1} | {} |",
            row["threads"].as_u64().unwrap_or(0),
            row["median_ms"].as_f64().unwrap_or(f64::NAN),
            if what.starts_with("model") {
                "-".into()
            } else {
                sp
            }
        );
    }
    let date = j["date_utc"].as_str().unwrap_or("?");
    let _ = writeln!(
        s,
        "\n`bash testbench/bench-opencv` ({}, {} cores, {}; OpenCV {}): the golden model (whole pipeline, both maps) \
         and OpenCV's StereoSGBM (left map only, blockSize 5) on the CREStereo pair in one run, medians of {} frames. \
         Speed-up = OpenCV ms / model ms at the same thread count.",
        j["machine"]["cpu"].as_str().unwrap_or("?"),
        j["machine"]["cpu_count"].as_u64().unwrap_or(0),
        date.get(..10).unwrap_or(date),
        j["opencv"].as_str().unwrap_or("?"),
        j["repeats"].as_u64().unwrap_or(0)
    );
    Ok(s)
}

fn simulation_speed(r: &Reports) -> Result<String, String> {
    let sw = &r.sweep;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| Verilator, one {}x{} frame | build (s) | simulation (s) | Mpixel/s |",
        sw.width, sw.height
    );
    let _ = writeln!(s, "|---|---|---|---|");
    for row in sw.rows.iter().chain(&sw.presets) {
        let Some(p) = &row.cpf else { continue };
        let _ = writeln!(
            s,
            "| {} | {:.0} | {:.1} | {:.2} |",
            row.core,
            p.build_seconds,
            p.sim_seconds,
            (p.width * p.height) as f64 / p.sim_seconds.max(1e-9) / 1e6
        );
    }
    let _ = writeln!(
        s,
        "\n{} (`dwt-stereo sweep`, {}; a build from an empty cache, single-threaded model).",
        sw.machine.verilator,
        machine_line(sw)
    );
    Ok(s)
}

fn routed(r: &Reports) -> Result<String, String> {
    let x = r
        .route
        .as_ref()
        .ok_or("no report/route-ecp5.json (run `dwt-stereo route --preset ecp5 --json`)")?;
    let u = &x.utilisation;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| core | device | LUT4 | FF | DP16KD | MULT18X18D | Fmax of aclk | clock |\n|---|---|---|---|---|---|---|---|"
    );
    let use_ =
        |x: &crate::vendor::lattice::route::Use| format!("{} ({:.0} %)", x.used, x.percent());
    let _ = writeln!(
        s,
        "| {}, {}x{}, dmax {} | {} | {} | {} | {} | {} | **{:.1} MHz** | {:.0} MHz, {} |",
        x.core,
        x.width,
        x.height,
        x.dmax,
        x.device,
        use_(&u.lut4),
        use_(&u.ff),
        use_(&u.ebr),
        use_(&u.mult18),
        x.fmax_mhz,
        x.target_mhz,
        if x.met { "met" } else { "missed" }
    );
    let cp = &x.critical_path;
    let _ = writeln!(
        s,
        "\n{}, {}, seed {}: **placed and routed**, timing from nextpnr's ECP5 delay model; \
         synthesis {:.0} s, placement and routing {:.0} s on {}. \
         Critical path {:.2} ns ({:.2} ns logic, {:.2} ns routing): {} -> {}.",
        x.yosys,
        x.nextpnr,
        x.seed,
        x.synth_seconds,
        x.pnr_seconds,
        r.sweep.machine.cpu,
        cp.total_ns,
        cp.logic_ns,
        cp.routing_ns,
        cp.from,
        cp.to
    );
    Ok(s)
}

/// The text of block `name`, or why it cannot be made.
pub fn render(name: &str, r: &Reports) -> Result<String, ReportError> {
    let f: fn(&Reports) -> Result<String, String> = match name {
        "accuracy" => accuracy,
        "cycles" => cycles,
        "resources" => resources,
        "per-disparity" => per_disparity,
        "model-speed" => model_speed,
        "simulation-speed" => simulation_speed,
        "routed" => routed,
        other => return Err(ReportError::Block(other.into(), "no such block".into())),
    };
    f(r).map_err(|e| ReportError::Block(name.into(), e))
}

const OPEN: &str = "<!-- report:";
const CLOSE: &str = "<!-- /report -->";

/// The README's generated blocks: (name, text between the markers).
pub fn blocks(readme: &str) -> Result<Vec<(String, String)>, ReportError> {
    let mut v = vec![];
    let mut rest = readme;
    while let Some(i) = rest.find(OPEN) {
        let after = &rest[i + OPEN.len()..];
        let end = after
            .find("-->")
            .ok_or_else(|| ReportError::Block("?".into(), "unclosed marker".into()))?;
        let name = after[..end].trim().to_string();
        let body = &after[end + 3..];
        let close = body
            .find(CLOSE)
            .ok_or_else(|| ReportError::Block(name.clone(), format!("no {CLOSE}")))?;
        v.push((name, body[..close].trim_matches('\n').to_string()));
        rest = &body[close + CLOSE.len()..];
    }
    Ok(v)
}

/// `readme` with every generated block replaced by its rendering.
pub fn refresh(readme: &str, r: &Reports) -> Result<String, ReportError> {
    let mut out = String::new();
    let mut rest = readme;
    while let Some(i) = rest.find(OPEN) {
        let after = &rest[i + OPEN.len()..];
        let end = after
            .find("-->")
            .ok_or_else(|| ReportError::Block("?".into(), "unclosed marker".into()))?;
        let name = after[..end].trim().to_string();
        let body = &after[end + 3..];
        let close = body
            .find(CLOSE)
            .ok_or_else(|| ReportError::Block(name.clone(), format!("no {CLOSE}")))?;
        out.push_str(&rest[..i]);
        let _ = write!(
            out,
            "{OPEN} {name} -->\n{}\n{CLOSE}",
            render(&name, r)?.trim_end()
        );
        rest = &body[close + CLOSE.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_are_found_and_replaced() {
        let t = "a\n<!-- report: x -->\nold\n<!-- /report -->\nb\n";
        let b = blocks(t).unwrap();
        assert_eq!(b, vec![("x".to_string(), "old".to_string())]);
        assert!(blocks("<!-- report: x -->\nno close").is_err());
    }
}
