//! Golden-model throughput: frames/s and million disparity estimates per
//! second (W * H * dmax * fps / 1e6, the paper's MDE/s) on one and on all cores.

use crate::config::CoreConfig;
use crate::model::run_model;
use crate::synthetic;
use anyhow::{Context, Result};
use serde::Serialize;
use std::fmt;
use std::time::Instant;

#[derive(Debug, Serialize)]
pub struct BenchRow {
    pub threads: usize,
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
    pub rows: Vec<BenchRow>,
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        writeln!(
            f,
            "golden model, {}x{} dmax {}, {} frames each",
            self.width, self.height, self.dmax, self.frames
        )?;
        writeln!(f, "| threads | ms/frame | frames/s | MDE/s |")?;
        writeln!(f, "|---|---|---|---|")?;
        for r in &self.rows {
            writeln!(
                f,
                "| {} | {:.1} | {:.2} | {:.0} |",
                r.threads, r.ms_per_frame, r.fps, r.mde_per_s
            )?;
        }
        Ok(())
    }
}

pub fn run(cfg: &CoreConfig, frames: usize, threads: usize) -> Result<BenchReport> {
    cfg.validate()?;
    let pair = synthetic::generate(cfg.width, cfg.height, 3)?;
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
        pool.install(|| run_model(cfg, &pair.left, &pair.right))?;
        bar.inc(1);
        let start = Instant::now();
        for _ in 0..frames {
            pool.install(|| run_model(cfg, &pair.left, &pair.right))?;
            bar.inc(1);
        }
        let s = start.elapsed().as_secs_f64() / frames.max(1) as f64;
        rows.push(BenchRow {
            threads: t,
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
        rows,
    })
}
