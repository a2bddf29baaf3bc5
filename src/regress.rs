//! `dwt-stereo regress`: whole-core regressions from the command line. Every
//! case streams frames through the Verilated core and requires every pixel
//! to equal the golden model. Synthetic cases always run. With `--data`, the
//! four Middlebury pairs also run at the dmax their ndisp needs, uncropped.
//! (The block-level regressions are the `cargo test` suite in testbench/.)

use crate::config::CoreConfig;
use crate::corerun::{simulate, SimOptions};
use crate::eval::{Scene, SCENES};
use crate::model::{run_model, Frame, Rgb};
use crate::sim::RunOptions;
use crate::synthetic::{self, SplitMix};
use std::path::Path;
use std::time::Instant;

pub struct Case {
    pub name: String,
    pub cfg: CoreConfig,
    pub left: Frame<Rgb>,
    pub right: Frame<Rgb>,
    pub opts: SimOptions,
}

pub struct Outcome {
    pub name: String,
    pub passed: bool,
    pub detail: String,
}

fn small(w: usize, h: usize, dmax: usize) -> CoreConfig {
    CoreConfig {
        name: format!("regress{dmax}_{w}x{h}"),
        dmax,
        width: w,
        height: h,
        ..CoreConfig::paper()
    }
}

/// Synthetic cases (no data needed).
pub fn synthetic_cases() -> Vec<Case> {
    let mut v = vec![];
    let syn = synthetic::generate(96, 48, 21).expect("valid size");
    let mut rng = SplitMix(77);
    let mut noise = || {
        Frame::from_fn(96, 48, |_, _| {
            [
                rng.below(256) as u8,
                rng.below(256) as u8,
                rng.below(256) as u8,
            ]
        })
    };
    let (nl, nr) = (noise(), noise());
    let stalls = RunOptions {
        seed: 5,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    };
    v.push(Case {
        name: "synthetic planes 96x48 dmax 16, 2 frames back to back".into(),
        cfg: small(96, 48, 16),
        left: syn.left.clone(),
        right: syn.right.clone(),
        opts: SimOptions {
            frames: 2,
            ..Default::default()
        },
    });
    v.push(Case {
        name: "random 96x48 dmax 16, input gaps + output backpressure".into(),
        cfg: small(96, 48, 16),
        left: nl,
        right: nr,
        opts: SimOptions {
            frames: 2,
            run: stalls,
            ..Default::default()
        },
    });
    let syn64 = synthetic::generate(128, 32, 8).expect("valid size");
    v.push(Case {
        name: "synthetic planes 128x32 dmax 64 (a reduced frame at core-64's dmax)".into(),
        cfg: small(128, 32, 64),
        left: syn64.left,
        right: syn64.right,
        opts: SimOptions {
            frames: 2,
            run: RunOptions {
                seed: 6,
                idle: 0.1,
                backpressure: 0.2,
                ..RunOptions::default()
            },
            ..Default::default()
        },
    });
    let syn_odd = synthetic::generate(64, 33, 3).expect("valid size");
    v.push(Case {
        name: "synthetic 64x33 (odd height) dmax 8, random initial registers".into(),
        cfg: small(64, 33, 8),
        left: syn_odd.left,
        right: syn_odd.right,
        opts: SimOptions {
            frames: 1,
            x_unique: true,
            run: RunOptions {
                x_seed: Some(9),
                ..RunOptions::default()
            },
            ..Default::default()
        },
    });
    v
}

/// The Middlebury pairs at their ndisp (16, 20, 60, 60), uncropped.
pub fn data_cases(dir: &Path) -> Result<Vec<Case>, crate::imageio::ImageError> {
    let mut v = vec![];
    for info in SCENES {
        let s = Scene::load(dir, info)?;
        v.push(Case {
            name: format!(
                "middlebury {} {}x{} dmax {}",
                info.name, s.left.w, s.left.h, info.ndisp
            ),
            // The paper preset at the scene's ndisp: the same core (and cached
            // Verilator build) as `eval --engine rtl`.
            cfg: CoreConfig {
                dmax: info.ndisp,
                ..CoreConfig::paper()
            },
            left: s.left,
            right: s.right,
            opts: SimOptions {
                frames: 1,
                ..Default::default()
            },
        });
    }
    Ok(v)
}

/// Run one case: simulate, compare with the model, never panic.
pub fn run_case(c: &Case) -> Outcome {
    let t = Instant::now();
    let fail = |detail: String| Outcome {
        name: c.name.clone(),
        passed: false,
        detail,
    };
    let cfg = c.cfg.with_size(c.left.w, c.left.h);
    let want = match run_model(&cfg, &c.left, &c.right) {
        Ok(o) => o.disparity,
        Err(e) => return fail(format!("model: {e}")),
    };
    let run = match simulate(&cfg, &c.left, &c.right, &c.opts) {
        Ok(r) => r,
        Err(e) => return fail(format!("simulation: {e}")),
    };
    if run.flag_errors > 0 {
        return fail(format!(
            "{} output beats had wrong tuser/tlast",
            run.flag_errors
        ));
    }
    for (f, got) in run.frames.iter().enumerate() {
        let diffs = crate::corerun::mismatches(got, &want);
        if let Some(&k) = diffs.first() {
            let n = diffs.len();
            return fail(format!(
                "frame {f}: {n} pixels differ; first at (x {}, y {}): rtl {} model {}",
                k % want.w,
                k / want.w,
                got.data[k],
                want.data[k]
            ));
        }
    }
    Outcome {
        name: c.name.clone(),
        passed: true,
        detail: format!(
            "{} cycles for {} frame(s), {:.1} s",
            run.cycles,
            run.frames.len(),
            t.elapsed().as_secs_f64()
        ),
    }
}
