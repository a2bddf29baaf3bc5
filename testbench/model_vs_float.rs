//! Each model stage against the f64 reference of the same step, on random
//! inputs, with the error bound the fixed-point analysis gives
//! (src/model/FIXED_POINT.md).

use dwt_stereo::app::synthetic::{self, SplitMix};
use dwt_stereo::config::CoreConfig;
use dwt_stereo::float_ref::{run_float_with, FloatOptions};
use dwt_stereo::model::boxfilter::{box_sum, Window};
use dwt_stereo::model::dwt::dwt_vertical;
use dwt_stereo::model::gifu::{gifu, q_shift, GifFormat};
use dwt_stereo::model::grey::{grey, GREY_WEIGHTS};
use dwt_stereo::model::guidance::guidance_stats;
use dwt_stereo::model::{run_model, Frame};

fn random_rgb(rng: &mut SplitMix, w: usize, h: usize) -> Frame<[u8; 3]> {
    Frame::from_fn(w, h, |_, _| {
        [
            rng.below(256) as u8,
            rng.below(256) as u8,
            rng.below(256) as u8,
        ]
    })
}

#[test]
fn dwt_and_grey_are_floors_of_the_exact_values() {
    let mut rng = SplitMix(5);
    let img = random_rgb(&mut rng, 33, 17);
    let d = dwt_vertical(&img);
    for y in 0..d.h {
        for x in 0..d.w {
            let a = img.get(x, 2 * y);
            let b = img.get(x, (2 * y + 1).min(img.h - 1));
            for c in 0..3 {
                let exact = (a[c] as f64 + b[c] as f64) / 2.0;
                let e = exact - d.get(x, y)[c] as f64;
                assert!((0.0..1.0).contains(&e), "dwt error {e} at ({x},{y})");
            }
            let p = d.get(x, y);
            let exact = (0..3)
                .map(|c| GREY_WEIGHTS[c] as f64 * p[c] as f64)
                .sum::<f64>()
                / 256.0;
            let e = exact - grey(p) as f64;
            assert!((0.0..1.0).contains(&e), "grey error {e}");
        }
    }
}

/// Float guided filter on the same integer inputs.
fn gif_float(i: &[f64], p: &[f64], w: usize, h: usize, r: Window, eps: f64) -> (Vec<f64>, f64) {
    let n = r.area() as f64;
    let mean = |v: &[f64]| {
        let mut o = Vec::new();
        box_sum(v, w, h, r, &mut o);
        o.iter().map(|s| s / n).collect::<Vec<f64>>()
    };
    let ii: Vec<f64> = i.iter().map(|v| v * v).collect();
    let ip: Vec<f64> = i.iter().zip(p).map(|(a, b)| a * b).collect();
    let (mi, mp, mii, mip) = (mean(i), mean(p), mean(&ii), mean(&ip));
    let mut amax: f64 = 0.0;
    let mut a = vec![0.0; w * h];
    let mut b = vec![0.0; w * h];
    for k in 0..w * h {
        a[k] = (mip[k] - mi[k] * mp[k]) / (mii[k] - mi[k] * mi[k] + eps);
        b[k] = mp[k] - a[k] * mi[k];
        amax = amax.max(a[k].abs());
    }
    let (ma, mb) = (mean(&a), mean(&b));
    ((0..w * h).map(|k| ma[k] * i[k] + mb[k]).collect(), amax)
}

#[test]
fn gifu_is_within_the_fixed_point_bound() {
    let mut rng = SplitMix(11);
    for &(w, h, r, eps, fa) in &[
        (40usize, 30usize, Window::square(3), 1u32, 10u32),
        (25, 19, Window::square(1), 4, 10),
        (31, 23, Window::square(2), 64, 12),
        (48, 20, Window::square(3), 1, 8),
        (44, 18, Window::new(7, 2), 16, 10),
        (27, 21, Window::new(1, 3), 4, 10),
    ] {
        // Smooth guidance with edges plus noise, costs correlated with it.
        let i = Frame::from_fn(w, h, |x, y| {
            let base = if x < w / 2 { 40 } else { 200 };
            (base + (x * 3 + y * 2) % 30 + rng.below(10) as usize) as u8
        });
        let p: Vec<u8> = i
            .data
            .iter()
            .map(|&v| ((v as u64 / 4 + rng.below(20)) % 86) as u8)
            .collect();
        let g = guidance_stats(&i, r, eps);
        let mut q = Vec::new();
        gifu(&g, &p, r, GifFormat::exact(fa), &mut q);
        let fi: Vec<f64> = i.data.iter().map(|&v| v as f64).collect();
        let fp: Vec<f64> = p.iter().map(|&v| v as f64).collect();
        let (qf, amax) = gif_float(&fi, &fp, w, h, r, eps as f64);
        let n = r.area() as f64;
        let scale = 2.0 * n * n / (1u64 << q_shift(n as i64, 0)) as f64;
        // a is floored to 2^-FA after a reciprocal with relative error < 2^-10
        // (12-bit mantissa: den truncation and recip floor, 2^-11 each);
        // each a error is weighed by |I - mu| <= 255 in q; b floors to 1/(2N);
        // the final shift floors to 1/scale.
        let bound =
            255.0 * (2f64.powi(-(fa as i32)) + amax * 2f64.powi(-14)) + 1.0 / n + 2.0 / scale;
        let mut worst: f64 = 0.0;
        for k in 0..w * h {
            worst = worst.max((q[k] as f64 / scale - qf[k]).abs());
        }
        assert!(
            worst <= bound,
            "w={w} {r} eps={eps} fa={fa}: worst {worst} > bound {bound}"
        );
        assert!(worst > 0.0, "fixed point cannot be exact on random input");
    }
}

#[test]
fn model_and_float_agree_on_the_synthetic_pair() {
    let pair = synthetic::generate(160, 96, 4).unwrap();
    let cfg = CoreConfig {
        dmax: 20,
        ..CoreConfig::paper()
    };
    let m = run_model(&cfg, &pair.left, &pair.right).unwrap().disparity;
    let opts = FloatOptions {
        integer_front_end: true,
        ..FloatOptions::default()
    };
    let f = run_float_with(&cfg, &pair.left, &pair.right, opts)
        .unwrap()
        .disparity;
    let close = m
        .data
        .iter()
        .zip(&f.data)
        .filter(|(&a, &b)| (a as f32 - b).abs() <= 1.0)
        .count();
    assert!(
        close * 100 >= m.data.len() * 97,
        "{close} of {}",
        m.data.len()
    );
}
