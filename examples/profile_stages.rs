//! Times each golden-model stage on a synthetic 1280x720 pair (dmax 64):
//! `cargo run --release --example profile_stages`.
use dwt_stereo::config::CoreConfig;
use dwt_stereo::model::cost::{cost_slice, CostParams, ViewSamples};
use dwt_stereo::model::gifu::{gifu, GifFormat};
use dwt_stereo::model::grey::{gradient_x, grey_frame};
use dwt_stereo::model::guidance::guidance_stats;
use dwt_stereo::model::pipeline::front_end;
use dwt_stereo::model::run_model;
use std::time::Instant;

fn main() {
    let cfg = CoreConfig::core(64);
    let pair = dwt_stereo::synthetic::generate(1280, 720, 3).unwrap();
    let t = Instant::now();
    let l = front_end(&cfg, &pair.left).pop().unwrap();
    let r = front_end(&cfg, &pair.right).pop().unwrap();
    let (lg, rg) = (grey_frame(&l), grey_frame(&r));
    let (lgx, rgx) = (gradient_x(&lg), gradient_x(&rg));
    println!("front end      {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let stats = guidance_stats(&lg, cfg.radius, cfg.eps);
    println!("guidance       {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let p = CostParams::from_config(&cfg);
    let (ls, rs) = (
        ViewSamples {
            rgb: &l,
            grad: &lgx,
        },
        ViewSamples {
            rgb: &r,
            grad: &rgx,
        },
    );
    let t = Instant::now();
    let slices: Vec<_> = (0..8).map(|d| cost_slice(&p, &ls, &rs, d, false)).collect();
    println!(
        "cost slice x1  {:7.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / 8.0
    );
    let v32: Vec<i32> = stats.si.clone();
    let v64: Vec<i64> = stats.si.iter().map(|&v| v as i64).collect();
    let mut o32 = Vec::new();
    let mut o64 = Vec::new();
    let t = Instant::now();
    for _ in 0..8 {
        dwt_stereo::model::boxfilter::box_sum(&v32, l.w, l.h, 3, &mut o32);
    }
    println!(
        "box i32 x1     {:7.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / 8.0
    );
    let t = Instant::now();
    for _ in 0..8 {
        dwt_stereo::model::boxfilter::box_sum(&v64, l.w, l.h, 3, &mut o64);
    }
    println!(
        "box i64 x1     {:7.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / 8.0
    );
    let mut q = Vec::new();
    let t = Instant::now();
    for sl in &slices {
        gifu(
            &stats,
            &sl.data,
            cfg.radius,
            GifFormat::from_config(&cfg),
            &mut q,
        );
    }
    println!(
        "gifu x1        {:7.2} ms",
        t.elapsed().as_secs_f64() * 1e3 / 8.0
    );
    let t = Instant::now();
    let o = run_model(&cfg, &pair.left, &pair.right).unwrap();
    println!("whole frame    {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    let f = dwt_stereo::model::lrcheck::lr_check_fill(&o.full_left, &o.full_right);
    println!("lr fill        {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    dwt_stereo::model::median::median(&f, 3);
    println!("median         {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
    let t = Instant::now();
    run_model(&cfg, &pair.left, &pair.right).unwrap();
    println!("whole frame    {:7.1} ms", t.elapsed().as_secs_f64() * 1e3);
}

#[allow(dead_code)]
fn box_timing() {}
