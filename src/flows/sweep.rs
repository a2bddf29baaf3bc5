//! `sweep`: core-16/32/64 (or any dmax list) side by side with the paper:
//! resources from yosys (`synth`), cycles per frame from a Verilator run of
//! one whole frame, frames/s and MDE/s at the configured clock, accuracy on
//! the Middlebury pairs whose ndisp fits the core's dmax, and the cycles per
//! frame against the frame size. Writes `sweep.md` (Tables III, IV, V and VI
//! of the paper, with the paper's numbers beside ours), `sweep.json`,
//! `resources.png` and `cpf.png`.
//!
//! Cycles per frame (CPF) are measured from the first input beat to the last
//! output beat of one frame, so they include the pipeline's drain (about 17
//! rows). The smallest core is also simulated at the extra sizes; a fit
//! CPF = W*H + a*W + b over those runs checks the formula, and the other
//! cores' CPF at the extra sizes are computed from it plus their measured
//! offset at the main size (marked "computed").

use crate::app::corerun::{mismatches, simulate, CoreRunError, SimOptions};
use crate::app::engine::Engine;
use crate::app::eval::{score, Scene, SceneScore, SCENES};
use crate::app::plot::{grid, Chart, Series, PALETTE};
use crate::config::CoreConfig;
use crate::flows::synth::{synth, Resources, SynthError, SynthOptions, SynthReport};
use crate::model::run_model;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum SweepError {
    #[error("synthesis of {core}: {source}")]
    Synth {
        core: String,
        #[source]
        source: SynthError,
    },
    #[error("simulation of {core} at {w}x{h}: {source}")]
    Sim {
        core: String,
        w: usize,
        h: usize,
        #[source]
        source: CoreRunError,
    },
    #[error("{core} at {w}x{h}: {n} pixels of the Verilated core differ from the golden model")]
    Mismatch {
        core: String,
        w: usize,
        h: usize,
        n: usize,
    },
    #[error("{0}")]
    Input(String),
    #[error(transparent)]
    Config(#[from] crate::config::ConfigError),
    #[error(transparent)]
    Image(#[from] crate::app::imageio::ImageError),
    #[error(transparent)]
    Write(#[from] crate::atomic::WriteError),
}

/// One resource of a synthesis report, and the same of a paper Table IV row.
type OursFn = fn(&Resources) -> f64;
type PaperFn = fn(&(usize, u64, u64, u64, u64)) -> f64;

/// The paper's published figures (Virtex-7, Vivado).
pub mod paper {
    /// Table IV: (dmax, LUT, slice registers, DSP48E, BRAM).
    pub const TABLE_IV: [(usize, u64, u64, u64, u64); 3] = [
        (16, 8709, 12561, 68, 56),
        (32, 18256, 24157, 129, 120),
        (64, 34181, 47368, 273, 247),
    ];
    /// Table V (core-64): (module, LUT, slice registers, DSP48E, BRAM).
    pub const TABLE_V: [(&str, u64, u64, u64, u64); 6] = [
        ("DWT", 25, 42, 0, 0),
        ("CVC", 9328, 5320, 0, 0),
        ("GIF", 21053, 39953, 273, 228),
        ("WTA", 494, 275, 0, 0),
        ("LR check", 515, 720, 0, 0),
        ("median", 366, 328, 0, 0),
    ];
    /// Table VI: cycles per frame (x 10^3) at 1024x768, 1280x720, 1600x1200.
    pub const TABLE_VI_SIZES: [(usize, usize); 3] = [(1024, 768), (1280, 720), (1600, 1200)];
    pub const TABLE_VI: [(&str, [u64; 3]); 5] = [
        ("Jin 2014 [23]", [1595, 1869, 3895]),
        ("Shan 2014 [35]", [790, 926, 2170]),
        ("Wang 2015 [9]", [1730, 2027, 4224]),
        ("Christos 2016 [22]", [1464, 1716, 3576]),
        ("Proposed (paper)", [886, 1038, 2164]),
    ];
    /// Table III, the paper's own row: image, dmax, fps, MDE/s, error, LUT, registers.
    pub const TABLE_III: (&str, usize, f64, f64, f64, u64, u64) =
        ("1280*720", 64, 103.0, 6075.0, 9.73, 34181, 47368);
    /// Table VII: the paper's clock (MHz).
    pub const CLOCK_MHZ: f64 = 107.0;
}

#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Config every core starts from (dmax, name and size are replaced).
    pub base: CoreConfig,
    pub dmax: Vec<usize>,
    /// Whole presets measured beside the cores (at the main size), e.g.
    /// `best`: resources, cycles per frame and accuracy on every scene.
    pub presets: Vec<CoreConfig>,
    /// Frame size of the main simulation.
    pub width: usize,
    pub height: usize,
    /// Extra sizes at which the smallest core is simulated (CPF vs size).
    pub cpf_sizes: Vec<(usize, usize)>,
    /// Middlebury directory (tsukuba/ venus/ teddy/ cones/).
    pub data: Option<PathBuf>,
    pub out: PathBuf,
    pub skip_sim: bool,
    pub skip_synth: bool,
    pub synth: SynthOptions,
    /// Verilator build cache (None: the default).
    pub sim_cache: Option<PathBuf>,
}

/// The extra CPF sizes of a full sweep: Tsukuba's, VGA and the paper's.
pub const FULL_CPF_SIZES: &[(usize, usize)] = &[(384, 288), (640, 480), (1024, 768), (1600, 1200)];
/// Frame size of `--quick`, and its one extra CPF size.
pub const QUICK_SIZE: (usize, usize) = (64, 32);
pub const QUICK_CPF_SIZES: &[(usize, usize)] = &[(96, 48)];

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CpfPoint {
    pub width: usize,
    pub height: usize,
    /// One frame, from the first input beat to the last output beat.
    pub cycles: u64,
    /// Back to back: the cycles a frame adds to a run of frames (three
    /// frames minus one, halved). None where not measured.
    #[serde(default)]
    pub period: Option<u64>,
    /// false: computed from the fit plus this core's offset.
    pub measured: bool,
    /// Verilator build (or cache lookup) and simulation time of one frame, s.
    pub build_seconds: f64,
    pub sim_seconds: f64,
    /// `Design::fingerprint` of the simulated Verilog (empty if computed).
    #[serde(default)]
    pub verilog: String,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Accuracy {
    /// Scenes whose ndisp <= dmax, each run at its ndisp.
    pub scenes: Vec<(String, SceneScore)>,
    /// Mean of the scenes' nonocc/all/disc numbers.
    pub average: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoreRow {
    pub core: String,
    pub dmax: usize,
    pub clock_mhz: f64,
    pub synth: Option<SynthReport>,
    /// CPF at the main size (measured).
    pub cpf: Option<CpfPoint>,
    /// CPF at the extra sizes (measured for the smallest core, else computed).
    pub cpf_sizes: Vec<CpfPoint>,
    pub fps: Option<f64>,
    pub mde_per_s: Option<f64>,
    pub accuracy: Option<Accuracy>,
}

/// CPF = W*H + a*W + b*H + c, fitted on the smallest core's runs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CpfFit {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    /// Largest |measured - fit| over the runs (cycles).
    pub max_residual: f64,
    pub points: usize,
}

/// Where and when a sweep ran, and with which tools.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Machine {
    /// UTC date of the run, YYYY-MM-DD.
    pub date: String,
    /// CPU model (`/proc/cpuinfo`) and the cores the process could use.
    pub cpu: String,
    pub cores: usize,
    /// `verilator --version`, first line ("" if not run).
    pub verilator: String,
}

impl Machine {
    pub fn now(verilator: bool) -> Machine {
        Machine {
            date: utc_date(std::time::SystemTime::now()),
            cpu: cpu_model(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            verilator: if verilator {
                crate::sim::verilator_version().unwrap_or_default()
            } else {
                String::new()
            },
        }
    }
}

/// YYYY-MM-DD of `t` in UTC (days to civil date, proleptic Gregorian).
fn utc_date(t: std::time::SystemTime) -> String {
    let secs = t
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let z = (secs / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepReport {
    pub width: usize,
    pub height: usize,
    pub rows: Vec<CoreRow>,
    /// The whole presets of `SweepOptions::presets`.
    #[serde(default)]
    pub presets: Vec<CoreRow>,
    /// The float reference of the base config on every scene (with --data).
    #[serde(default)]
    pub float_accuracy: Option<Accuracy>,
    pub fit: Option<CpfFit>,
    /// Back-to-back period = W*H + a*W + b*H + c, fitted on the smallest core.
    #[serde(default)]
    pub period_fit: Option<CpfFit>,
    #[serde(default)]
    pub machine: Machine,
    pub wall_seconds: f64,
}

/// Fits y = a*x + b by least squares; None for fewer than two distinct x.
fn fit_line(p: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = p.len() as f64;
    let (sx, sy) = p.iter().fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = p.iter().map(|&(x, _)| (x - mx) * (x - mx)).sum();
    if p.len() < 2 || sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = p.iter().map(|&(x, y)| (x - mx) * (y - my)).sum();
    let a = sxy / sxx;
    Some((a, my - a * mx))
}

/// Fits z = a*x + b*y + c by least squares (normal equations, Cramer's
/// rule); None for fewer than three points or points on one line.
fn fit_plane(p: &[(f64, f64, f64)]) -> Option<(f64, f64, f64)> {
    if p.len() < 3 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my, mz) = p.iter().fold((0.0, 0.0, 0.0), |(a, b, c), &(x, y, z)| {
        (a + x, b + y, c + z)
    });
    let (mx, my, mz) = (mx / n, my / n, mz / n);
    let (mut sxx, mut sxy, mut syy, mut sxz, mut syz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, z) in p {
        let (dx, dy, dz) = (x - mx, y - my, z - mz);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
        sxz += dx * dz;
        syz += dy * dz;
    }
    let det = sxx * syy - sxy * sxy;
    if det.abs() <= 1e-9 * (sxx * syy).max(1.0) {
        return None;
    }
    let a = (sxz * syy - syz * sxy) / det;
    let b = (syz * sxx - sxz * sxy) / det;
    Some((a, b, mz - a * mx - b * my))
}

impl CpfFit {
    pub fn predict(&self, w: usize, h: usize) -> f64 {
        (w * h) as f64 + self.a * w as f64 + self.b * h as f64 + self.c
    }
    /// Fits `value(p) - W*H` against W and H over the points that have a
    /// value (against W alone where the sizes do not separate W from H).
    fn from_points(pts: &[CpfPoint], value: impl Fn(&CpfPoint) -> Option<u64>) -> Option<CpfFit> {
        let xyz: Vec<(f64, f64, f64)> = pts
            .iter()
            .filter_map(|p| {
                Some((
                    p.width as f64,
                    p.height as f64,
                    value(p)? as f64 - (p.width * p.height) as f64,
                ))
            })
            .collect();
        let (a, b, c) = fit_plane(&xyz).or_else(|| {
            let xz: Vec<(f64, f64)> = xyz.iter().map(|&(x, _, z)| (x, z)).collect();
            fit_line(&xz).map(|(a, c)| (a, 0.0, c))
        })?;
        let max_residual = xyz
            .iter()
            .map(|&(x, y, z)| (z - (a * x + b * y + c)).abs())
            .fold(0.0, f64::max);
        Some(CpfFit {
            a,
            b,
            c,
            max_residual,
            points: xyz.len(),
        })
    }
}

fn core_config(base: &CoreConfig, dmax: usize, w: usize, h: usize) -> CoreConfig {
    CoreConfig {
        name: format!("core{dmax}"),
        dmax,
        ..base.with_size(w, h)
    }
}

/// Simulates one synthetic frame of `cfg`, then three back to back, and
/// checks every pixel of every frame against the model.
fn measure(cfg: &CoreConfig, cache: &Option<PathBuf>) -> Result<CpfPoint, SweepError> {
    let (w, h) = (cfg.width, cfg.height);
    let pair = crate::app::synthetic::generate(w, h, 3)?;
    let sim_err = |source| SweepError::Sim {
        core: cfg.name.clone(),
        w,
        h,
        source,
    };
    let want = run_model(cfg, &pair.left, &pair.right)
        .map_err(|e| sim_err(CoreRunError::Input(e.to_string())))?
        .disparity;
    let run = |frames: usize| -> Result<crate::app::corerun::CoreRun, SweepError> {
        let opts = SimOptions {
            cache_dir: cache.clone(),
            frames,
            ..Default::default()
        };
        let run = simulate(cfg, &pair.left, &pair.right, &opts).map_err(sim_err)?;
        let n = run
            .frames
            .iter()
            .map(|f| mismatches(f, &want).len())
            .sum::<usize>()
            + run.flag_errors;
        if n > 0 {
            return Err(SweepError::Mismatch {
                core: cfg.name.clone(),
                w,
                h,
                n,
            });
        }
        Ok(run)
    };
    let one = run(1)?;
    let three = run(3)?;
    Ok(CpfPoint {
        width: w,
        height: h,
        cycles: one.cycles,
        period: Some((three.cycles - one.cycles) / 2),
        measured: true,
        build_seconds: one.build_seconds,
        sim_seconds: one.sim_seconds,
        verilog: one.verilog,
    })
}

/// Middlebury scores of the scenes whose ndisp fits `dmax` (model engine,
/// each scene at its ndisp), computed once per scene.
fn accuracy(
    base: &CoreConfig,
    dmax: usize,
    data: &Path,
    engine: Engine,
    memo: &mut Vec<(String, SceneScore)>,
) -> Result<Option<Accuracy>, SweepError> {
    let mut scenes = Vec::new();
    for info in SCENES.iter().filter(|s| s.ndisp <= dmax) {
        if let Some(s) = memo.iter().find(|(n, _)| n == info.name) {
            scenes.push(s.clone());
            continue;
        }
        let s = Scene::load(data, *info)?;
        let cfg = CoreConfig {
            dmax: info.ndisp,
            ..base.with_size(s.left.w, s.left.h)
        };
        let d = engine
            .run(&cfg, &s.left, &s.right)
            .map_err(|e| SweepError::Input(format!("scene {}: {e}", info.name)))?;
        let sc = score(&d, &s.gt, info.scale, [&s.nonocc, &s.all, &s.disc]);
        memo.push((info.name.to_string(), sc));
        scenes.push((info.name.to_string(), sc));
    }
    if scenes.is_empty() {
        return Ok(None);
    }
    let average = scenes
        .iter()
        .map(|(_, s)| s.nonocc + s.all + s.disc)
        .sum::<f64>()
        / (3 * scenes.len()) as f64;
    Ok(Some(Accuracy { scenes, average }))
}

/// Measures one core: resources, one frame (and back to back) at the main
/// size, and accuracy on the scenes whose ndisp fits `dmax` (each run with
/// `acc_base` at its ndisp).
fn core_row(
    opts: &SweepOptions,
    cfg: &CoreConfig,
    acc_base: &CoreConfig,
    memo: &mut Vec<(String, SceneScore)>,
    bar: &indicatif::ProgressBar,
) -> Result<CoreRow, SweepError> {
    let synth_report = if opts.skip_synth {
        None
    } else {
        bar.set_message(format!("{}: yosys synth_xilinx", cfg.name));
        let r = synth(cfg, &opts.synth).map_err(|source| SweepError::Synth {
            core: cfg.name.clone(),
            source,
        })?;
        bar.inc(1);
        Some(r)
    };
    let cpf = if opts.skip_sim {
        None
    } else {
        bar.set_message(format!(
            "{}: Verilator, one {}x{} frame and three back to back",
            cfg.name, opts.width, opts.height
        ));
        let p = measure(cfg, &opts.sim_cache)?;
        bar.inc(1);
        Some(p)
    };
    let acc = match &opts.data {
        Some(data) => {
            bar.set_message(format!("{}: Middlebury (model)", cfg.name));
            let a = accuracy(acc_base, cfg.dmax, data, Engine::Model, memo)?;
            bar.inc(1);
            a
        }
        None => None,
    };
    let fps = cpf.as_ref().map(|p| cfg.clock_mhz * 1e6 / p.cycles as f64);
    Ok(CoreRow {
        core: cfg.name.clone(),
        dmax: cfg.dmax,
        clock_mhz: cfg.clock_mhz,
        synth: synth_report,
        cpf,
        cpf_sizes: Vec::new(),
        fps,
        mde_per_s: fps.map(|f| (opts.width * opts.height * cfg.dmax) as f64 * f / 1e6),
        accuracy: acc,
    })
}

/// Runs the sweep and writes the report into `opts.out`.
pub fn run(opts: &SweepOptions) -> Result<SweepReport, SweepError> {
    let t0 = Instant::now();
    if opts.dmax.is_empty() {
        return Err(SweepError::Input("--dmax lists no core".into()));
    }
    if let Some(d) = &opts.data {
        if !d.is_dir() {
            return Err(SweepError::Input(format!(
                "data directory {} does not exist",
                d.display()
            )));
        }
    }
    let mut dmax = opts.dmax.clone();
    dmax.sort_unstable();
    dmax.dedup();
    let presets: Vec<CoreConfig> = opts
        .presets
        .iter()
        .map(|p| p.with_size(opts.width, opts.height))
        .collect();
    // Validate every config before the long work starts.
    for &d in &dmax {
        core_config(&opts.base, d, opts.width, opts.height).validate_for_rtl()?;
        for &(w, h) in &opts.cpf_sizes {
            core_config(&opts.base, d, w, h).validate_for_rtl()?;
        }
    }
    for p in &presets {
        p.validate_for_rtl()?;
    }
    let per_core =
        u64::from(!opts.skip_synth) + u64::from(!opts.skip_sim) + u64::from(opts.data.is_some());
    let steps = (dmax.len() + presets.len()) as u64 * per_core
        + u64::from(opts.data.is_some())
        + if opts.skip_sim {
            0
        } else {
            opts.cpf_sizes.len() as u64
        };
    let bar = indicatif::ProgressBar::new(steps.max(1));
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed} {msg}")
            .expect("static template"),
    );
    let mut rows = Vec::new();
    let mut memo = Vec::new();
    for &d in &dmax {
        let cfg = core_config(&opts.base, d, opts.width, opts.height);
        rows.push(core_row(opts, &cfg, &opts.base, &mut memo, &bar)?);
    }
    let mut preset_rows = Vec::new();
    for p in &presets {
        preset_rows.push(core_row(opts, p, p, &mut Vec::new(), &bar)?);
    }
    let float_accuracy = match &opts.data {
        Some(data) => {
            bar.set_message("float reference: Middlebury".to_string());
            let a = accuracy(&opts.base, usize::MAX, data, Engine::Float, &mut Vec::new())?;
            bar.inc(1);
            a
        }
        None => None,
    };
    // CPF against the frame size: measured on the smallest core.
    let mut fit = None;
    let mut period_fit = None;
    if !opts.skip_sim && !opts.cpf_sizes.is_empty() {
        let first = &mut rows[0];
        for &(w, h) in &opts.cpf_sizes {
            let cfg = core_config(&opts.base, first.dmax, w, h);
            bar.set_message(format!("{}: Verilator, {w}x{h} frames", cfg.name));
            first.cpf_sizes.push(measure(&cfg, &opts.sim_cache)?);
            bar.inc(1);
        }
        let mut pts = first.cpf_sizes.clone();
        pts.extend(first.cpf.clone());
        fit = CpfFit::from_points(&pts, |p| Some(p.cycles));
        period_fit = CpfFit::from_points(&pts, |p| p.period);
        if let Some(f) = &fit {
            for r in rows.iter_mut().skip(1) {
                let Some(main) = &r.cpf else { continue };
                let offset = main.cycles as f64 - f.predict(opts.width, opts.height);
                r.cpf_sizes = opts
                    .cpf_sizes
                    .iter()
                    .map(|&(w, h)| CpfPoint {
                        width: w,
                        height: h,
                        cycles: (f.predict(w, h) + offset).round() as u64,
                        period: None,
                        measured: false,
                        build_seconds: 0.0,
                        sim_seconds: 0.0,
                        verilog: String::new(),
                    })
                    .collect();
            }
        }
    }
    bar.finish_and_clear();
    let report = SweepReport {
        width: opts.width,
        height: opts.height,
        rows,
        presets: preset_rows,
        float_accuracy,
        fit,
        period_fit,
        machine: Machine::now(!opts.skip_sim),
        wall_seconds: t0.elapsed().as_secs_f64(),
    };
    write_report(&report, &opts.out)?;
    Ok(report)
}

fn fmt_opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

impl SweepReport {
    /// CPF of `row` at (w, h): the main run, an extra size, or None.
    fn cpf_at(row: &CoreRow, w: usize, h: usize) -> Option<&CpfPoint> {
        row.cpf
            .iter()
            .chain(row.cpf_sizes.iter())
            .find(|p| p.width == w && p.height == h)
    }

    /// What each added disparity costs, between consecutive synthesised
    /// cores, beside the paper's Table IV at the same steps.
    fn per_disparity_markdown(&self, s: &mut String) {
        let synthesised: Vec<(&CoreRow, &SynthReport)> = self
            .rows
            .iter()
            .filter_map(|r| r.synth.as_ref().map(|x| (r, x)))
            .collect();
        if synthesised.len() < 2 {
            return;
        }
        let _ = writeln!(
            s,
            "## Per added disparity
"
        );
        let _ = writeln!(
            s,
            "| step | LUT | slice register | DSP48E | BRAM (36k tiles) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for w in synthesised.windows(2) {
            let ((ra, xa), (rb, xb)) = (w[0], w[1]);
            let n = (rb.dmax - ra.dmax) as f64;
            let (ta, tb) = (&xa.total, &xb.total);
            let d = |a: u64, b: u64| (b as f64 - a as f64) / n;
            let _ = writeln!(
                s,
                "| this {} -> {} (yosys) | {:.0} | {:.0} | {:.1} | {:.2} |",
                ra.core,
                rb.core,
                d(ta.slice_luts(), tb.slice_luts()),
                d(ta.ff, tb.ff),
                d(ta.dsp, tb.dsp),
                (tb.bram_tiles() - ta.bram_tiles()) / n
            );
            let pa = paper::TABLE_IV.iter().find(|t| t.0 == ra.dmax);
            let pb = paper::TABLE_IV.iter().find(|t| t.0 == rb.dmax);
            if let (Some(pa), Some(pb)) = (pa, pb) {
                let _ = writeln!(
                    s,
                    "| paper, core-{} -> core-{} (Vivado) | {:.0} | {:.0} | {:.1} | {:.2} |",
                    ra.dmax,
                    rb.dmax,
                    d(pa.1, pb.1),
                    d(pa.2, pb.2),
                    d(pa.3, pb.3),
                    d(pa.4, pb.4)
                );
            }
        }
        s.push('\n');
    }

    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# dwt-stereo sweep\n");
        let est = self
            .rows
            .iter()
            .find_map(|r| r.synth.as_ref().map(|x| (x.estimator.clone(), x.mode)));
        let _ = writeln!(
            s,
            "Cores {} at {}x{}. Resources: {}. **These are yosys estimates, not Vivado results**; \
             the paper's numbers are Vivado's. Cycles per frame: Verilator, one whole frame from the \
             first input beat to the last output beat (pipeline drain included), every pixel checked \
             against the golden model. Frames/s and MDE/s (W x H x dmax x fps / 10^6, the paper's \
             definition) at each core's configured clock; the paper ran at {} MHz. Wall time of this \
             sweep: {:.0} s.\n",
            self.rows
                .iter()
                .map(|r| r.core.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            self.width,
            self.height,
            est.as_ref().map_or("not synthesised (--skip-synth)".to_string(), |(e, m)| format!(
                "{e}, {m} synthesis"
            )),
            paper::CLOCK_MHZ,
            self.wall_seconds
        );

        // Table III.
        let _ = writeln!(s, "## Table III layout: quality, speed and resources\n");
        let _ = writeln!(
            s,
            "| work | image | D_max | clock (MHz) | speed (fps) | MDE/s (10^6) | error (%) | platform | LUTs | slice registers |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
        let p = paper::TABLE_III;
        let _ = writeln!(
            s,
            "| paper, Proposed (Vivado) | {} | {} | {} | {} | {} | {} | FPGA | {} | {} |",
            p.0,
            p.1,
            paper::CLOCK_MHZ,
            p.2,
            p.3,
            p.4,
            p.5,
            p.6
        );
        for r in &self.rows {
            let acc = r.accuracy.as_ref().map(|a| {
                format!(
                    "{:.2} ({})",
                    a.average,
                    a.scenes
                        .iter()
                        .map(|(n, _)| n.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            });
            let _ = writeln!(
                s,
                "| this {} (yosys) | {}*{} | {} | {} | {} | {} | {} | FPGA (estimate) | {} | {} |",
                r.core,
                self.width,
                self.height,
                r.dmax,
                r.clock_mhz,
                fmt_opt(r.fps, 1),
                fmt_opt(r.mde_per_s, 0),
                acc.unwrap_or_else(|| "-".into()),
                r.synth
                    .as_ref()
                    .map_or("-".into(), |x| x.total.slice_luts().to_string()),
                r.synth
                    .as_ref()
                    .map_or("-".into(), |x| x.total.ff.to_string()),
            );
        }
        let _ = writeln!(
            s,
            "\nError: mean of nonocc/all/disc (% bad pixels, threshold 1) over the Middlebury scenes whose \
             ndisp fits the core's dmax (golden model; tsukuba 16, venus 20, teddy and cones 60, each run \
             at its ndisp), so only a core with dmax >= 60 has the paper's four-scene average. LUTs here \
             are logic + LUT RAM + SRL, as Vivado counts slice LUTs.\n"
        );

        // Table IV.
        let _ = writeln!(s, "## Table IV layout: resources per core\n");
        let _ = writeln!(
            s,
            "| design | LUT | slice register | DSP48E | BRAM (36k tiles) | RAMB18 / RAMB36 | fits xc7vx485t |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for r in &self.rows {
            if let Some((_, l, f, dsp, b)) = paper::TABLE_IV.iter().find(|t| t.0 == r.dmax) {
                let _ = writeln!(
                    s,
                    "| paper, core-{} (Vivado) | {l} | {f} | {dsp} | {b} | - | yes |",
                    r.dmax
                );
            }
            if let Some(x) = &r.synth {
                let t = &x.total;
                let _ = writeln!(
                    s,
                    "| this {} (yosys) | {} | {} | {} | {} | {} / {} | {} |",
                    r.core,
                    t.slice_luts(),
                    t.ff,
                    t.dsp,
                    t.bram_tiles(),
                    t.ramb18,
                    t.ramb36,
                    if x.fits { "yes" } else { "**no**" }
                );
            }
        }
        if let Some(x) = self.rows.iter().find_map(|r| r.synth.as_ref()) {
            let _ = writeln!(
                s,
                "\nLongest register-to-register path ({}): {} LUT levels (+{} CARRY4, {} MUXF7/8), through {}; \
                 at 0.5-1 ns per level about {:.0}-{:.0} MHz before placement (a hint, not a timing analysis).",
                x.core,
                x.path.lut_levels,
                x.path.carry4,
                x.path.muxf,
                x.path.through.join(" -> "),
                1000.0 / x.path.delay_ns().1,
                1000.0 / x.path.delay_ns().0
            );
            for r in self.rows.iter().skip(1) {
                if let Some(y) = &r.synth {
                    let _ = writeln!(
                        s,
                        "{}: {} LUT levels, through {}.",
                        y.core,
                        y.path.lut_levels,
                        y.path.through.join(" -> ")
                    );
                }
            }
            s.push('\n');
        }
        self.per_disparity_markdown(&mut s);

        // Table V.
        if let Some(r) = self.rows.iter().rev().find(|r| r.synth.is_some()) {
            let x = r.synth.as_ref().expect("checked");
            let _ = writeln!(
                s,
                "## Table V layout: resources per module, {} (the paper's are its core-64)\n",
                r.core
            );
            let _ = writeln!(
                s,
                "| module | LUT | slice register | DSP48E | BRAM (36k tiles) | paper LUT | paper register | paper DSP | paper BRAM |"
            );
            let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
            for b in &x.blocks {
                let pp = paper::TABLE_V.iter().find(|t| t.0 == b.block);
                let (pl, pf, pd, pb) =
                    pp.map_or(("-".into(), "-".into(), "-".into(), "-".into()), |t| {
                        (
                            t.1.to_string(),
                            t.2.to_string(),
                            t.3.to_string(),
                            t.4.to_string(),
                        )
                    });
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {pl} | {pf} | {pd} | {pb} |",
                    b.block,
                    b.res.slice_luts(),
                    b.res.ff,
                    b.res.dsp,
                    b.res.bram_tiles()
                );
            }
            let _ = writeln!(
                s,
                "\nCVC includes the grey conversion and x-gradient; \"other\" is the frame sync, the vector \
                 packing and the top-level glue. The paper has no up-sampling row.\n"
            );
        }

        // Table VI.
        let _ = writeln!(s, "## Table VI layout: cycles per frame (x 10^3)\n");
        let mut sizes = paper::TABLE_VI_SIZES.to_vec();
        if !sizes.contains(&(self.width, self.height)) {
            sizes.push((self.width, self.height));
        }
        let _ = writeln!(
            s,
            "| methodology / image size | {} |",
            sizes
                .iter()
                .map(|(w, h)| format!("{w}x{h}"))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        let _ = writeln!(s, "|---|{}", "---|".repeat(sizes.len()));
        for (name, v) in paper::TABLE_VI {
            let mut cells: Vec<String> = v.iter().map(|c| c.to_string()).collect();
            cells.resize(sizes.len(), "-".into());
            let _ = writeln!(s, "| {name} | {} |", cells.join(" | "));
        }
        for r in &self.rows {
            let cells: Vec<String> = sizes
                .iter()
                .map(|&(w, h)| match Self::cpf_at(r, w, h) {
                    Some(p) if p.measured => format!("**{:.1}**", p.cycles as f64 / 1e3),
                    Some(p) => format!("{:.1} (computed)", p.cycles as f64 / 1e3),
                    None => "-".into(),
                })
                .collect();
            let _ = writeln!(s, "| this {} | {} |", r.core, cells.join(" | "));
        }
        let _ = writeln!(s, "\nBold: measured in Verilator.");
        if let Some(f) = &self.fit {
            let _ = writeln!(
                s,
                "Fit over {} measured sizes of {}: CPF = W*H + {:.2}*W + {:.2}*H + {:.0} (largest residual {:.0} cycles); \
                 the other cores' computed values add their measured offset at {}x{}.",
                f.points,
                self.rows[0].core,
                f.a,
                f.b,
                f.c,
                f.max_residual,
                self.width,
                self.height
            );
        }
        if let Some(f) = &self.period_fit {
            let _ = writeln!(
                s,
                "Back to back (a frame's share of three frames in a row), over the same sizes: \
                 period = W*H + {:.2}*W + {:.2}*H + {:.0} (largest residual {:.0} cycles).",
                f.a, f.b, f.c, f.max_residual
            );
        }
        let _ = writeln!(s, "\nAll measured runs:\n");
        let _ = writeln!(
            s,
            "| core | size | one frame (cycles) | / (W*H) | back to back (cycles) | / (W*H) | Verilator build (s) | simulation (s) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
        for r in self.rows.iter().chain(&self.presets) {
            for p in r
                .cpf
                .iter()
                .chain(r.cpf_sizes.iter())
                .filter(|p| p.measured)
            {
                let px = (p.width * p.height) as f64;
                let _ = writeln!(
                    s,
                    "| {} | {}x{} | {} | {:.3} | {} | {} | {:.1} | {:.1} |",
                    r.core,
                    p.width,
                    p.height,
                    p.cycles,
                    p.cycles as f64 / px,
                    p.period.map_or("-".into(), |c| c.to_string()),
                    p.period
                        .map_or("-".into(), |c| format!("{:.3}", c as f64 / px)),
                    p.build_seconds,
                    p.sim_seconds
                );
            }
        }
        // yosys times.
        if self.rows.iter().any(|r| r.synth.is_some()) {
            let _ = writeln!(s, "\nyosys run time per core:\n");
            let _ = writeln!(s, "| core | yosys (s) |");
            let _ = writeln!(s, "|---|---|");
            for r in &self.rows {
                if let Some(x) = &r.synth {
                    let _ = writeln!(
                        s,
                        "| {} | {:.0}{} |",
                        r.core,
                        x.yosys_seconds,
                        if x.cached { " (cached result)" } else { "" }
                    );
                }
            }
        }
        let _ = writeln!(
            s,
            "\nPlots: [resources.png](resources.png) (resources against dmax), [cpf.png](cpf.png) \
             (cycles per frame against the frame size)."
        );
        s
    }

    /// Resources against dmax, ours beside the paper's.
    pub fn resources_chart(&self) -> Vec<Chart> {
        let get: [(&str, OursFn, PaperFn); 4] = [
            ("LUT", |r| r.slice_luts() as f64, |t| t.1 as f64),
            ("FF (slice registers)", |r| r.ff as f64, |t| t.2 as f64),
            ("DSP48E1", |r| r.dsp as f64, |t| t.3 as f64),
            ("BRAM (36k tiles)", |r| r.bram_tiles(), |t| t.4 as f64),
        ];
        let dmaxes: std::collections::BTreeSet<usize> = self
            .rows
            .iter()
            .map(|r| r.dmax)
            .chain(paper::TABLE_IV.iter().map(|t| t.0))
            .collect();
        let ticks: Vec<(f64, String)> = dmaxes
            .into_iter()
            .map(|d| (d as f64, d.to_string()))
            .collect();
        get.iter()
            .map(|(name, ours, theirs)| Chart {
                title: name.to_string(),
                x_label: "dmax".into(),
                y_label: "count".into(),
                x_ticks: ticks.clone(),
                series: vec![
                    Series {
                        label: "this core (yosys estimate)".into(),
                        points: self
                            .rows
                            .iter()
                            .filter_map(|r| {
                                r.synth.as_ref().map(|x| (r.dmax as f64, ours(&x.total)))
                            })
                            .collect(),
                        color: PALETTE[0],
                        dashed: false,
                        line: true,
                    },
                    Series {
                        label: "paper (Vivado)".into(),
                        points: paper::TABLE_IV
                            .iter()
                            .map(|t| (t.0 as f64, theirs(t)))
                            .collect(),
                        color: PALETTE[1],
                        dashed: true,
                        line: true,
                    },
                ],
            })
            .collect()
    }

    /// Cycles per frame against the frame size (Mpixel).
    pub fn cpf_chart(&self) -> Chart {
        let mut series = Vec::new();
        for (k, r) in self.rows.iter().enumerate() {
            let mut pts: Vec<&CpfPoint> = r.cpf.iter().chain(r.cpf_sizes.iter()).collect();
            pts.sort_by_key(|p| p.width * p.height);
            if pts.is_empty() {
                continue;
            }
            let measured = pts.iter().all(|p| p.measured);
            series.push(Series {
                label: format!(
                    "this {}{}",
                    r.core,
                    if measured {
                        " (Verilator)"
                    } else {
                        " (computed + 1 run)"
                    }
                ),
                points: pts
                    .iter()
                    .map(|p| ((p.width * p.height) as f64 / 1e6, p.cycles as f64 / 1e3))
                    .collect(),
                color: [PALETTE[0], PALETTE[2], [0, 0, 0]][k % 3],
                dashed: !measured,
                line: true,
            });
        }
        for (k, (name, v)) in paper::TABLE_VI.iter().enumerate() {
            series.push(Series {
                label: name.to_string(),
                points: paper::TABLE_VI_SIZES
                    .iter()
                    .zip(v.iter())
                    .map(|(&(w, h), &c)| ((w * h) as f64 / 1e6, c as f64))
                    .collect(),
                // The paper's own row in the colour of its other plot.
                color: [PALETTE[3], PALETTE[4], PALETTE[5], PALETTE[6], PALETTE[1]][k % 5],
                dashed: true,
                line: true,
            });
        }
        Chart {
            title: "cycles per frame".into(),
            x_label: "frame size (Mpixel)".into(),
            y_label: "k cycles".into(),
            series,
            x_ticks: Vec::new(),
        }
    }
}

fn write_report(r: &SweepReport, out: &Path) -> Result<(), SweepError> {
    crate::atomic::write_file(&out.join("sweep.md"), r.to_markdown().as_bytes())?;
    let js = serde_json::to_string_pretty(r).expect("the report serialises");
    crate::atomic::write_file(&out.join("sweep.json"), format!("{js}\n").as_bytes())?;
    grid(&r.resources_chart(), 2, 480, 320).save(&out.join("resources.png"))?;
    grid(&[r.cpf_chart()], 1, 900, 520).save(&out.join("cpf.png"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_fit_is_exact_on_a_plane() {
        let f = |w: f64, h: f64| 12.0 * w + 12.0 * h + 30.0;
        let pts: Vec<_> = [
            (384.0, 288.0),
            (640.0, 480.0),
            (1280.0, 720.0),
            (128.0, 64.0),
        ]
        .iter()
        .map(|&(w, h)| (w, h, f(w, h)))
        .collect();
        let (a, b, c) = fit_plane(&pts).unwrap();
        assert!((a - 12.0).abs() < 1e-6 && (b - 12.0).abs() < 1e-6 && (c - 30.0).abs() < 1e-3);
        // W and H in one ratio do not separate: no plane.
        let line: Vec<_> = [(4.0, 3.0), (8.0, 6.0), (16.0, 12.0)]
            .iter()
            .map(|&(w, h)| (w, h, f(w, h)))
            .collect();
        assert!(fit_plane(&line).is_none());
    }

    #[test]
    fn line_fit() {
        let (a, b) = fit_line(&[(1.0, 3.0), (2.0, 5.0), (4.0, 9.0)]).unwrap();
        assert!((a - 2.0).abs() < 1e-12 && (b - 1.0).abs() < 1e-12);
        assert!(fit_line(&[(1.0, 1.0)]).is_none());
        assert!(fit_line(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
    }

    #[test]
    fn paper_mde_matches_its_definition() {
        // Table III: 1280x720, dmax 64, 103 fps -> 6075 MDE/s.
        let (_, d, fps, mde, ..) = paper::TABLE_III;
        let ours = (1280 * 720 * d) as f64 * fps / 1e6;
        assert!((ours - mde).abs() < 1.0, "{ours}");
    }
}
