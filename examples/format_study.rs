//! Table II against the stored widths of the guided filter's coefficients
//! (a_frac_bits, a_bits, b_shift, b_bits), for presets `paper` and `best`:
//! `cargo run --release --example format_study -- ../shared/data/middlebury`
use dwt_stereo::app::eval::{score, Scene, Scorecard, SCENES};
use dwt_stereo::config::CoreConfig;
use dwt_stereo::model::run_model;

fn average(scenes: &[Scene], base: &CoreConfig) -> anyhow::Result<f64> {
    let mut rows = Vec::new();
    for s in scenes {
        let c = CoreConfig {
            dmax: s.info.ndisp,
            ..base.with_size(s.left.w, s.left.h)
        };
        let out = run_model(&c, &s.left, &s.right)?;
        let d = dwt_stereo::model::Frame {
            w: out.disparity.w,
            h: out.disparity.h,
            data: out.disparity.data.iter().map(|&v| v as f32).collect(),
        };
        rows.push((
            s.info.name.to_string(),
            score(&d, &s.gt, s.info.scale, [&s.nonocc, &s.all, &s.disc]),
        ));
    }
    Ok(Scorecard::new("model", &base.name, rows).average)
}

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("usage: format_study DATA_DIR [preset...]"))?;
    let presets: Vec<String> = std::env::args().skip(2).collect();
    let scenes: Vec<Scene> = SCENES
        .iter()
        .map(|&i| Scene::load(std::path::Path::new(&dir), i))
        .collect::<Result<_, _>>()?;
    let grid: Vec<(u32, u32, u32, u32)> = std::env::var("GRID")
        .map(|g| {
            g.split(';')
                .map(|t| {
                    let v: Vec<u32> = t.split(',').map(|x| x.trim().parse().unwrap()).collect();
                    (v[0], v[1], v[2], v[3])
                })
                .collect()
        })
        .unwrap_or_default();
    for p in if presets.is_empty() {
        vec!["paper".to_string(), "best".into()]
    } else {
        presets
    } {
        let base = CoreConfig::preset(&p)?;
        println!("{p}: as configured {:.4}", average(&scenes, &base)?);
        for &(fa, a_bits, b_shift, b_bits) in &grid {
            let c = CoreConfig {
                a_frac_bits: fa,
                a_bits,
                b_shift,
                b_bits,
                ..base.clone()
            };
            println!(
                "{p}: fa {fa} a_bits {a_bits} b_shift {b_shift} b_bits {b_bits}: {:.4}",
                average(&scenes, &c)?
            );
        }
    }
    Ok(())
}
