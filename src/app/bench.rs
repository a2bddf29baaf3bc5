//! Golden-model throughput: frames/s and million disparity estimates per
//! second (W * H * dmax * fps / 1e6, the paper's MDE/s) on one and on all
//! cores, on a given pair or the synthetic one of the config's size. Each
//! row gives the median and the mean of the timed frames (the machine is
//! noisy; the median is the figure to quote).

use crate::app::synthetic;
use crate::config::CoreConfig;
use crate::model::frame::{Frame, Rgb};
use crate::model::pipeline::config_for_pair;
use crate::model::run_model;
use crate::model::volume::simd_level;
use anyhow::{Context, Result};
use serde::Serialize;
use std::fmt;
use std::time::Instant;

#[derive(Debug, Serialize)]
pub struct BenchRow {
    pub threads: usize,
    /// Median over the timed frames.
    pub median_ms: f64,
    /// Mean over the timed frames.
    pub ms_per_frame: f64,
    pub fps: f64,
    pub mde_per_s: f64,
}

#[derive(Debug, Serialize)]
pub struct BenchReport {
    pub width: usize,
    pub height: usize,
    pub dmax: usize,
    pub frames: usize,
    /// "synthetic" or the left image's path.
    pub pair: String,
    /// The vector unit the cost volume ran on (`DWT_STEREO_SIMD` can lower it).
    pub simd: String,
    pub rows: Vec<BenchRow>,
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        writeln!(
            f,
            "golden model, {}x{} dmax {}, {} pair, {} frames each, {}",
            self.width, self.height, self.dmax, self.pair, self.frames, self.simd
        )?;
        writeln!(
            f,
            "| threads | median ms/frame | mean ms/frame | frames/s | MDE/s |"
        )?;
        writeln!(f, "|---|---|---|---|---|")?;
        for r in &self.rows {
            writeln!(
                f,
                "| {} | {:.1} | {:.1} | {:.2} | {:.0} |",
                r.threads, r.median_ms, r.ms_per_frame, r.fps, r.mde_per_s
            )?;
        }
        Ok(())
    }
}

/// Time the model on `pair` (left, right, name), or on the synthetic pair of
/// the config's size.
pub fn run(
    cfg: &CoreConfig,
    frames: usize,
    threads: usize,
    pair: Option<(Frame<Rgb>, Frame<Rgb>, String)>,
) -> Result<BenchReport> {
    cfg.validate()?;
    let (left, right, name) = match pair {
        Some(p) => p,
        None => {
            let p = synthetic::generate(cfg.width, cfg.height, 3)?;
            (p.left, p.right, "synthetic".to_string())
        }
    };
    let cfg = &config_for_pair(cfg, &left, &right)?;
    let frames = frames.max(1);
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let counts = if threads == 0 {
        if all > 1 {
            vec![1, all]
        } else {
            vec![1]
        }
    } else {
        vec![threads]
    };
    let bar = indicatif::ProgressBar::new((counts.len() * (frames + 1)) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {msg}")
            .expect("static template"),
    );
    let mut rows = Vec::new();
    for &t in &counts {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .context("building the thread pool")?;
        bar.set_message(format!("{t} thread(s)"));
        // One warm-up frame, then the timed ones.
        pool.install(|| run_model(cfg, &left, &right))?;
        bar.inc(1);
        let mut ms = Vec::with_capacity(frames);
        for _ in 0..frames {
            let start = Instant::now();
            pool.install(|| run_model(cfg, &left, &right))?;
            ms.push(start.elapsed().as_secs_f64() * 1e3);
            bar.inc(1);
        }
        let s = ms.iter().sum::<f64>() / frames as f64 / 1e3;
        ms.sort_by(f64::total_cmp);
        let median_ms = if frames % 2 == 1 {
            ms[frames / 2]
        } else {
            (ms[frames / 2 - 1] + ms[frames / 2]) / 2.0
        };
        rows.push(BenchRow {
            threads: t,
            median_ms,
            ms_per_frame: s * 1e3,
            fps: 1.0 / s,
            mde_per_s: (cfg.width * cfg.height * cfg.dmax) as f64 / s / 1e6,
        });
    }
    bar.finish_and_clear();
    Ok(BenchReport {
        width: cfg.width,
        height: cfg.height,
        dmax: cfg.dmax,
        frames,
        pair: name,
        simd: format!("{:?}", simd_level()).to_lowercase(),
        rows,
    })
}
