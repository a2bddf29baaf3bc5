//! Running the external tools: `verilator --lint-only -Wall` and yosys
//! `synth_xilinx`. A missing tool is an error naming its Debian package.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::hdl::Design;

use super::error::SimError;

/// Finds `tool` on PATH.
pub fn find_tool(tool: &'static str, package: &'static str) -> Result<PathBuf, SimError> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        let p = dir.join(tool);
        if p.is_file() {
            return Ok(p);
        }
    }
    Err(SimError::ToolMissing { tool, package })
}

/// `verilator --version`, first line.
pub fn verilator_version() -> Result<String, SimError> {
    let exe = find_tool("verilator", "verilator")?;
    let mut cmd = Command::new(exe);
    cmd.arg("--version");
    let (_, log) = run("verilator", cmd)?;
    Ok(log.lines().next().unwrap_or("").trim().to_string())
}

pub(crate) fn run(tool: &'static str, mut cmd: Command) -> Result<(Output, String), SimError> {
    let out = cmd
        .output()
        .map_err(|e| SimError::io(PathBuf::from(tool), e))?;
    let mut log = String::from_utf8_lossy(&out.stdout).to_string();
    log.push_str(&String::from_utf8_lossy(&out.stderr));
    Ok((out, log))
}

/// Lints a written design directory (`files.f` inside) with
/// `verilator --lint-only -Wall`. Returns Verilator's complete output, which
/// is empty for a clean design; a non-zero exit with output is not an error
/// here (the caller decides), a failure to start is.
pub fn verilator_lint_dir(dir: &Path, top: &str) -> Result<String, SimError> {
    let exe = find_tool("verilator", "verilator")?;
    let mut cmd = Command::new(exe);
    cmd.current_dir(dir)
        .args(["--lint-only", "-Wall", "--top-module", top, "-f", "files.f"])
        .args(super::models_in_dir(dir));
    let (_, log) = run("verilator", cmd)?;
    Ok(log)
}

/// Writes `design` to a temporary directory and lints it (see
/// [`verilator_lint_dir`]).
pub fn verilator_lint(design: &Design) -> Result<String, SimError> {
    let tmp = tempfile::tempdir().map_err(|e| SimError::io(std::env::temp_dir(), e))?;
    let dir = tmp.path().join("v");
    design.write_to(&dir)?;
    super::write_models(&design.concatenated(), &dir)?;
    verilator_lint_dir(&dir, design.top())
}

/// Cell counts from yosys `synth_xilinx -family xc7 -flatten`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SynthReport {
    /// Cell type -> count, e.g. `RAMB36E1`, `DSP48E1`, `LUT3`, `FDRE`.
    pub cells: BTreeMap<String, u64>,
    /// yosys's log, for diagnostics.
    pub log: String,
}

impl SynthReport {
    pub fn count(&self, cell: &str) -> u64 {
        self.cells.get(cell).copied().unwrap_or(0)
    }
    /// Sum of all `LUT1`..`LUT6`.
    pub fn luts(&self) -> u64 {
        self.cells
            .iter()
            .filter(|(k, _)| k.starts_with("LUT") && k.len() == 4)
            .map(|(_, v)| *v)
            .sum()
    }
    /// Sum of all flip-flop cells (`FD*`).
    pub fn ffs(&self) -> u64 {
        self.cells
            .iter()
            .filter(|(k, _)| k.starts_with("FD"))
            .map(|(_, v)| *v)
            .sum()
    }
}

/// Synthesises `design` for Virtex-7 with yosys and returns the cell counts
/// of the flattened top.
pub fn yosys_synth_xc7(design: &Design) -> Result<SynthReport, SimError> {
    yosys_synth(design, "synth_xilinx -family xc7 -flatten")
}

/// Synthesises `design` for a Lattice ECP5 (`synth_ecp5`, flattened) and
/// returns the cell counts of the top.
pub fn yosys_synth_ecp5(design: &Design) -> Result<SynthReport, SimError> {
    yosys_synth(design, "synth_ecp5")
}

fn yosys_synth(design: &Design, synth: &str) -> Result<SynthReport, SimError> {
    let exe = find_tool("yosys", "yosys")?;
    let tmp = tempfile::tempdir().map_err(|e| SimError::io(std::env::temp_dir(), e))?;
    let dir = tmp.path().join("v");
    design.write_to(&dir)?;
    let files: Vec<String> = design
        .modules()
        .iter()
        .map(|m| Design::file_name(&m.name))
        .collect();
    let script = format!(
        "read_verilog {}; {synth} -top {}; tee -q -o stat.json stat -json",
        files.join(" "),
        design.top()
    );
    let mut cmd = Command::new(exe);
    cmd.current_dir(&dir).args(["-q", "-p", &script]);
    let (out, log) = run("yosys", cmd)?;
    if !out.status.success() {
        return Err(SimError::ToolFailed {
            tool: "yosys",
            status: out.status.to_string(),
            log,
        });
    }
    let stat_path = dir.join("stat.json");
    let stat = std::fs::read_to_string(&stat_path).map_err(|e| SimError::io(&stat_path, e))?;
    let v: serde_json::Value = serde_json::from_str(&stat).map_err(|e| SimError::Output {
        path: stat_path.clone(),
        message: e.to_string(),
    })?;
    let mut cells = BTreeMap::new();
    let top = &v["modules"][format!("\\{}", design.top())]["cells"];
    let top = if top.is_object() {
        top
    } else {
        &v["design"]["num_cells_by_type"]
    };
    if let Some(obj) = top.as_object() {
        for (k, n) in obj {
            cells.insert(
                k.trim_start_matches('\\').to_string(),
                n.as_u64().unwrap_or(0),
            );
        }
    } else {
        return Err(SimError::Output {
            path: stat_path,
            message: "no cell counts in yosys stat -json".into(),
        });
    }
    Ok(SynthReport { cells, log })
}
