//! Accuracy ideas measured in the float reference before the model and the
//! RTL take them: each setting's Table II average of 12 on the four
//! Middlebury pairs, and, so that no constant is tuned to those four alone,
//! its bad pixels on generated pairs with exact ground truth and on the
//! KITTI 2015 pair (sparse ground truth, not one of the four).
//!
//! `cargo run --release --example accuracy_study -- ../shared/data [preset]`
//! (default `best`). `CENSUS="rx,ry,weight,trunc;..."` lists the census
//! settings to try beside the preset as it is; `COLOUR=1` guides the filter
//! by the reference view's colour instead of its grey; `EPS=N` replaces
//! the preset's eps.

use anyhow::{anyhow, Context, Result};
use dwt_stereo::app::eval::{score, Scene, Scorecard, SCENES};
use dwt_stereo::app::imageio::load_rgb;
use dwt_stereo::app::synthetic::generate;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::float_ref::{run_float_with, CensusTerm, FloatOptions};
use dwt_stereo::model::{Frame, Rgb};
use std::path::Path;

/// The KITTI pair: left, right, ground truth in pixels (0 = none).
struct Kitti {
    left: Frame<Rgb>,
    right: Frame<Rgb>,
    gt: Vec<f32>,
    dmax: usize,
}

fn load_kitti(dir: &Path) -> Result<Kitti> {
    let left = load_rgb(&dir.join("left.png"))?;
    let right = load_rgb(&dir.join("right.png"))?;
    let gt_path = dir.join("gt.png");
    let gt: Vec<f32> = image::open(&gt_path)
        .with_context(|| format!("{}", gt_path.display()))?
        .to_luma16()
        .pixels()
        .map(|p| p.0[0] as f32 / 256.0)
        .collect();
    let max = gt.iter().cloned().fold(0.0f32, f32::max);
    // The search range covers the ground truth, in steps of 16 disparities.
    let dmax = ((max.ceil() as usize) / 16 + 1) * 16;
    Ok(Kitti {
        left,
        right,
        gt,
        dmax,
    })
}

/// Percent of the pixels with ground truth (`has_gt`) whose disparity is
/// off by more than `t`.
fn bad_pct(d: &Frame<f32>, gt: &[f32], t: f32, has_gt: impl Fn(f32) -> bool) -> f64 {
    let (mut n, mut bad) = (0usize, 0usize);
    for (k, &g) in gt.iter().enumerate() {
        if has_gt(g) {
            n += 1;
            bad += usize::from((d.data[k] - g).abs() > t);
        }
    }
    100.0 * bad as f64 / n.max(1) as f64
}

fn main() -> Result<()> {
    let data = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow!("usage: accuracy_study DATA_DIR [preset]"))?;
    let data = Path::new(&data);
    let preset = std::env::args().nth(2).unwrap_or_else(|| "best".into());
    let mut base = CoreConfig::preset(&preset)?;
    if let Ok(e) = std::env::var("EPS") {
        base.eps = e
            .parse()
            .map_err(|_| anyhow!("EPS `{e}`: want an integer"))?;
    }
    let scenes: Vec<Scene> = SCENES
        .iter()
        .map(|&i| Scene::load(&data.join("middlebury"), i))
        .collect::<Result<_, _>>()?;
    let kitti = load_kitti(&data.join("hd/kitti2015_000046_10"))?;
    let synthetic: Vec<_> = (1..=3u64)
        .map(|seed| generate(320, 240, seed))
        .collect::<Result<_, _>>()?;

    let colour = std::env::var("COLOUR").is_ok_and(|v| v == "1");
    let mut settings: Vec<Option<CensusTerm>> = vec![None];
    if let Ok(grid) = std::env::var("CENSUS") {
        for t in grid.split(';').filter(|t| !t.trim().is_empty()) {
            let v: Vec<&str> = t.split(',').map(str::trim).collect();
            let bad = || anyhow!("CENSUS entry `{t}`: want rx,ry,weight,trunc");
            if v.len() != 4 {
                return Err(bad());
            }
            settings.push(Some(CensusTerm {
                rx: v[0].parse().map_err(|_| bad())?,
                ry: v[1].parse().map_err(|_| bad())?,
                weight: v[2].parse().map_err(|_| bad())?,
                trunc: v[3].parse().map_err(|_| bad())?,
            }));
        }
    }

    println!(
        "| `{preset}` (eps {}), float reference | Middlebury average of 12 | generated pairs, > 1 px (%) | KITTI 000046, > 3 px (%) | KITTI, > 1 px (%) |",
        base.eps
    );
    println!("|---|---|---|---|---|");
    for census in settings {
        let opts = FloatOptions {
            census,
            colour_guidance: colour,
            ..FloatOptions::default()
        };
        let mut rows = Vec::new();
        for s in &scenes {
            let c = CoreConfig {
                dmax: s.info.ndisp,
                ..base.with_size(s.left.w, s.left.h)
            };
            let d = run_float_with(&c, &s.left, &s.right, opts)?.disparity;
            rows.push((
                s.info.name.to_string(),
                score(&d, &s.gt, s.info.scale, [&s.nonocc, &s.all, &s.disc]),
            ));
        }
        let mid = Scorecard::new("float", &preset, rows).average;
        let mut syn = 0.0;
        for p in &synthetic {
            let c = CoreConfig {
                dmax: p.dmax.next_multiple_of(2),
                ..base.with_size(p.left.w, p.left.h)
            };
            let d = run_float_with(&c, &p.left, &p.right, opts)?.disparity;
            let gt: Vec<f32> = p.gt.data.iter().map(|&g| g as f32).collect();
            // Every pixel has ground truth here (0 is a real disparity).
            syn += bad_pct(&d, &gt, 1.0, |_| true) / synthetic.len() as f64;
        }
        let c = CoreConfig {
            dmax: kitti.dmax,
            ..base.with_size(kitti.left.w, kitti.left.h)
        };
        let d = run_float_with(&c, &kitti.left, &kitti.right, opts)?.disparity;
        let guide = if colour { ", colour guide" } else { "" };
        let name = match census {
            None => format!("as configured{guide}"),
            Some(c) => format!(
                "+ census {}x{}, weight {}, truncated at {}{guide}",
                2 * c.rx + 1,
                2 * c.ry + 1,
                c.weight,
                c.trunc
            ),
        };
        println!(
            "| {name} | {mid:.2} | {syn:.2} | {:.2} | {:.2} |",
            bad_pct(&d, &kitti.gt, 3.0, |g| g > 0.0),
            bad_pct(&d, &kitti.gt, 1.0, |g| g > 0.0)
        );
    }
    Ok(())
}
