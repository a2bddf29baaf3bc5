//! Times each golden-model stage of `run_model`, in its order, on a synthetic
//! 1280x720 pair (core-64): the median of 7 runs per stage, on the threads
//! rayon is given (`RAYON_NUM_THREADS=1` for one core):
//! `cargo run --release --example profile_stages`.
use dwt_stereo::config::CoreConfig;
use dwt_stereo::model::cost::ViewSamples;
use dwt_stereo::model::grey::{gradient_x, grey_frame};
use dwt_stereo::model::guidance::guidance_stats;
use dwt_stereo::model::lrcheck::lr_check_fill;
use dwt_stereo::model::median::median;
use dwt_stereo::model::pipeline::front_end;
use dwt_stereo::model::run_model;
use dwt_stereo::model::upsample::upsample_rows;
use dwt_stereo::model::volume::filter_and_select;
use dwt_stereo::model::Frame;
use std::time::Instant;

/// Median wall time of `f` over 7 runs, in ms; returns the last result.
fn time<R>(name: &str, mut f: impl FnMut() -> R) -> R {
    let mut ms = Vec::new();
    let mut out = None;
    for _ in 0..7 {
        let t = Instant::now();
        out = Some(f());
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    println!("{name:<22} {:8.2} ms", ms[3]);
    out.expect("ran")
}

fn main() {
    let cfg = CoreConfig::core(64);
    println!(
        "core-64 1280x720, {} thread(s)",
        rayon::current_num_threads()
    );
    let pair = dwt_stereo::app::synthetic::generate(1280, 720, 3).expect("synthetic pair");
    let (lv, rv) = time("front end (DWT) x2", || {
        (front_end(&cfg, &pair.left), front_end(&cfg, &pair.right))
    });
    let (l, r) = (lv.last().expect("level"), rv.last().expect("level"));
    let (lg, rg) = time("grey x2", || (grey_frame(l), grey_frame(r)));
    let (lgx, rgx) = time("gradient x2", || (gradient_x(&lg), gradient_x(&rg)));
    let stats = time("guidance", || guidance_stats(&lg, cfg.window(), cfg.eps));
    let (ls, rs) = (
        ViewSamples { rgb: l, grad: &lgx },
        ViewSamples { rgb: r, grad: &rgx },
    );
    let (wl, wr) = time("cost+GIF+WTA (volume)", || {
        filter_and_select(&cfg, &ls, &rs, &stats, false, cfg.dmax, true)
    });
    let wr = wr.expect("diagonal");
    let half = |best_d: Vec<u8>| Frame {
        w: l.w,
        h: l.h,
        data: best_d,
    };
    let (hl, hr) = (half(wl.best_d), half(wr.best_d));
    let full_grey = grey_frame(&pair.left);
    let full_grey_r = grey_frame(&pair.right);
    let (fl, fr) = time("upsample x2", || {
        (
            upsample_rows(&hl, 720, cfg.upsample, &lg, &full_grey),
            upsample_rows(&hr, 720, cfg.upsample, &rg, &full_grey_r),
        )
    });
    let filled = time("LR check + fill", || lr_check_fill(&fl, &fr));
    time("median", || median(&filled, cfg.median));
    time("whole run_model", || {
        run_model(&cfg, &pair.left, &pair.right).expect("model")
    });
}
