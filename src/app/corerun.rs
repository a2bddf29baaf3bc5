//! Whole-core flows: emit the core with its constraints and scripts
//! (`generate`), and stream a stereo pair through the Verilated core
//! (`simulate`, `eval --engine rtl`).

use crate::config::CoreConfig;
use crate::hdl::{emit_named, Design};
use crate::model::{Frame, Rgb};
use crate::rtl::core::CoreError;
use crate::rtl::pixel::pack;
use crate::sim::{build, BuildOptions, Channel, Reset, RunOptions, SimError, StreamSpec};
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum CoreRunError {
    #[error(transparent)]
    Core(#[from] CoreError),
    #[error(transparent)]
    Hdl(#[from] crate::hdl::HdlError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error("{0}")]
    Input(String),
    #[error("VC707 board variant: {0}")]
    Board(#[from] crate::vendor::xilinx::vc707::BoardError),
    #[error(transparent)]
    Vendor(#[from] crate::vendor::VendorError),
    #[error(transparent)]
    Write(#[from] crate::atomic::WriteError),
}

impl From<crate::vendor::ProductError> for CoreRunError {
    fn from(e: crate::vendor::ProductError) -> Self {
        match e {
            crate::vendor::ProductError::Vendor(e) => CoreRunError::Vendor(e),
            crate::vendor::ProductError::Board(e) => CoreRunError::Board(e),
        }
    }
}

/// The header every emitted file carries: generator and the whole config.
pub fn header(cfg: &CoreConfig) -> String {
    format!(
        "core {} for {}x{}, dmax {}, r {}, eps {}, Tc {}, Tg {}, alpha shifts {}/{}, a_frac_bits {}, {} MHz, {}",
        cfg.name,
        cfg.width,
        cfg.height,
        cfg.dmax,
        cfg.radius_text(),
        cfg.eps,
        cfg.tc,
        cfg.tg,
        cfg.alpha_color_shift,
        cfg.alpha_grad_shift,
        cfg.a_frac_bits,
        cfg.clock_mhz,
        cfg.part
    )
}

/// Emit the whole core for `cfg` (top module = `cfg.name`).
pub fn emit_core(cfg: &CoreConfig) -> Result<Design, CoreRunError> {
    let hdr = header(cfg);
    let d: Result<Design, CoreRunError> = crate::with_core!(cfg, |core| emit_named(
        &mut core,
        &cfg.name,
        &hdr,
        crate::rtl::core::MODULE_FUNCTIONS
    )?);
    d
}

/// Files written beside the Verilog by `generate`, for the config's FPGA
/// family: the constraints, the build script, the .core, the config, and
/// (Xilinx) the VC707 board variant.
pub fn product_files(cfg: &CoreConfig, d: &Design) -> Result<Vec<(String, String)>, CoreRunError> {
    let files: Vec<String> = d
        .modules()
        .iter()
        .map(|m| Design::file_name(&m.name))
        .collect();
    Ok(crate::vendor::product_files(
        cfg,
        d.top(),
        &files,
        d.ports(),
        &header(cfg),
    )?)
}

/// The constraint files of a core, as `constraints/<name>/` holds them (and
/// `gen/<name>/` too): the XDC and the VC707 board XDC, or the LPF.
pub fn constraint_files(
    cfg: &CoreConfig,
    d: &Design,
) -> Result<Vec<(String, String)>, CoreRunError> {
    Ok(crate::vendor::constraint_files(cfg, d.top())?)
}

/// `generate`: the core's Verilog, XDC, build.tcl, .core, config and VC707
/// wrapper, written to `out` in one all-or-nothing step.
pub fn generate(cfg: &CoreConfig, out: &Path) -> Result<Design, CoreRunError> {
    generate_with_constraints(cfg, out, None)
}

/// As [`generate`]; with `constraints`, the XDC files also go to that
/// directory (`constraints/<name>`), replaced as a whole.
pub fn generate_with_constraints(
    cfg: &CoreConfig,
    out: &Path,
    constraints: Option<&Path>,
) -> Result<Design, CoreRunError> {
    let d = emit_core(cfg)?;
    let extras = product_files(cfg, &d)?;
    d.write_with_extras(out, &extras)?;
    if let Some(c) = constraints {
        crate::atomic::write_dir(c, &constraint_files(cfg, &d)?)?;
    }
    Ok(d)
}

/// The harness's view of the core's ports.
pub fn core_spec() -> StreamSpec {
    StreamSpec {
        clock: "aclk".into(),
        reset: Some(Reset {
            port: "aresetn".into(),
            active_high: false,
        }),
        input: Channel::handshake(
            "s_axis_video_tvalid",
            "s_axis_video_tready",
            &[
                "s_axis_video_tdata",
                "s_axis_video_tuser",
                "s_axis_video_tlast",
            ],
        ),
        output: Channel::handshake(
            "m_axis_video_tvalid",
            "m_axis_video_tready",
            &[
                "m_axis_video_tdata",
                "m_axis_video_tuser",
                "m_axis_video_tlast",
            ],
        ),
    }
}

/// AXI4-Stream beats of one stereo frame.
pub fn frame_beats(left: &Frame<Rgb>, right: &Frame<Rgb>) -> Vec<Vec<u64>> {
    let w = left.w;
    left.data
        .iter()
        .zip(&right.data)
        .enumerate()
        .map(|(k, (l, r))| vec![pack(*l, *r), u64::from(k == 0), u64::from(k % w == w - 1)])
        .collect()
}

#[derive(Clone, Debug, Default)]
pub struct SimOptions {
    pub cache_dir: Option<PathBuf>,
    pub trace: Option<PathBuf>,
    /// Frames streamed back to back (the same pair each time).
    pub frames: usize,
    pub run: RunOptions,
    pub x_unique: bool,
}

pub struct CoreRun {
    /// One disparity map per frame streamed.
    pub frames: Vec<Frame<u8>>,
    /// Output beats whose tuser/tlast disagreed with the raster (0 when correct).
    pub flag_errors: usize,
    pub cycles: u64,
    pub first_output_cycle: Option<u64>,
    pub build_seconds: f64,
    pub sim_seconds: f64,
    /// [`Design::fingerprint`] of the simulated Verilog.
    pub verilog: String,
}

/// Positions (raster index) where an RTL frame differs from the model's.
pub fn mismatches(got: &Frame<u8>, want: &Frame<u8>) -> Vec<usize> {
    (0..want.data.len())
        .filter(|&k| got.data[k] != want.data[k])
        .collect()
}

/// Stream `frames` copies of a pair through the Verilated core.
pub fn simulate(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
    opts: &SimOptions,
) -> Result<CoreRun, CoreRunError> {
    if (left.w, left.h) != (right.w, right.h) {
        return Err(CoreRunError::Input(format!(
            "left image is {}x{} but right image is {}x{}",
            left.w, left.h, right.w, right.h
        )));
    }
    let cfg = cfg.with_size(left.w, left.h);
    let t = Instant::now();
    let d = emit_core(&cfg)?;
    let mut bo = BuildOptions::new(
        opts.cache_dir
            .clone()
            .unwrap_or_else(crate::sim::default_cache_dir),
    );
    bo.trace = opts.trace.is_some();
    bo.x_unique = opts.x_unique;
    let sim = build(&d, &core_spec(), &bo)?;
    let build_seconds = t.elapsed().as_secs_f64();
    let frames = opts.frames.max(1);
    let one = frame_beats(left, right);
    let input: Vec<Vec<u64>> = (0..frames).flat_map(|_| one.iter().cloned()).collect();
    let mut ro = opts.run.clone();
    ro.trace = opts.trace.clone();
    // The pipeline drains in about 20 rows: give it plenty before timing out.
    ro.max_cycles = ((left.w * left.h) as u64 * frames as u64) * 4 + 100_000;
    let t = Instant::now();
    let run = sim.run(&input, left.w * left.h * frames, &ro)?;
    let sim_seconds = t.elapsed().as_secs_f64();
    let (w, n) = (left.w, left.w * left.h);
    let mut flag_errors = 0;
    let mut maps = Vec::new();
    for f in 0..frames {
        let mut data = Vec::with_capacity(n);
        for k in 0..n {
            let o = &run.outputs[f * n + k];
            data.push(o[0] as u8);
            if o[1] != u64::from(k == 0) || o[2] != u64::from(k % w == w - 1) {
                flag_errors += 1;
            }
        }
        maps.push(Frame {
            w: left.w,
            h: left.h,
            data,
        });
    }
    Ok(CoreRun {
        frames: maps,
        flag_errors,
        cycles: run.cycles,
        first_output_cycle: run.first_output_cycle,
        build_seconds,
        sim_seconds,
        verilog: d.fingerprint(),
    })
}
