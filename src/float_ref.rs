//! The floating-point reference: the same algorithm as the golden model in
//! f64 with no rounding anywhere (exact Haar averages, real-valued grey, means
//! instead of sums, exact a = cov/(var+eps), half-pixel IDWT values). It
//! exists to measure what the fixed-point choices cost (src/model/FIXED_POINT.md).

use crate::config::{ConfigError, CoreConfig, DwtMode, RightMapMode, UpsampleMode};
use crate::model::boxfilter::{box_sum, Window};
use crate::model::cost::{cost_slice, CostParams, ViewSamples};
use crate::model::frame::{Frame, Rgb};
use crate::model::grey::{gradient_x, grey_frame, GREY_WEIGHTS};
use crate::model::pipeline::{config_for_pair, front_end};
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, Default)]
pub struct FloatOptions {
    /// Take the DWT, grey, gradient and cost from the integer model, so that
    /// only the guided filter and later stages are real-valued.
    pub integer_front_end: bool,
    /// A census term added to the matching cost (float front end only): a
    /// prototype measured here before the model and the RTL take it.
    pub census: Option<CensusTerm>,
    /// Guide the filter by the reference view's colour (three channels, a
    /// 3x3 inverse per pixel, He et al.'s colour guided filter) instead of
    /// its grey: a prototype, float front end only.
    pub colour_guidance: bool,
}

/// `weight * min(hamming, trunc)` added to each cost: the Hamming distance
/// of the two positions' census strings over a `(2 rx + 1) x (2 ry + 1)`
/// window of the grey (bit = neighbour darker than the centre, borders
/// clamped). Robust to gain and offset differences between the views, which
/// colour differences are not.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CensusTerm {
    pub rx: usize,
    pub ry: usize,
    pub weight: f64,
    pub trunc: u32,
}

/// The census string of every position of `g` (at most 63 neighbours).
fn census_f(g: &Frame<f64>, rx: usize, ry: usize) -> Frame<u64> {
    assert!(
        (2 * rx + 1) * (2 * ry + 1) <= 64,
        "census window over 63 bits"
    );
    Frame::from_fn(g.w, g.h, |x, y| {
        let c = g.get(x, y);
        let mut bits = 0u64;
        for dy in -(ry as isize)..=ry as isize {
            for dx in -(rx as isize)..=rx as isize {
                if dx == 0 && dy == 0 {
                    continue;
                }
                let v = g.get_clamped(x as isize + dx, y as isize + dy);
                bits = (bits << 1) | u64::from(v < c);
            }
        }
        bits
    })
}

pub struct FloatOutput {
    pub disparity: Frame<f32>,
}

type FRgb = [f64; 3];

fn haar_f(img: &Frame<FRgb>, vertical: bool) -> Frame<FRgb> {
    let (w, h) = if vertical {
        (img.w, img.h.div_ceil(2))
    } else {
        (img.w.div_ceil(2), img.h)
    };
    Frame::from_fn(w, h, |x, y| {
        let (a, b) = if vertical {
            let b = if 2 * y + 1 < img.h { 2 * y + 1 } else { 2 * y };
            (img.get(x, 2 * y), img.get(x, b))
        } else {
            let b = if 2 * x + 1 < img.w { 2 * x + 1 } else { 2 * x };
            (img.get(2 * x, y), img.get(b, y))
        };
        [
            (a[0] + b[0]) / 2.0,
            (a[1] + b[1]) / 2.0,
            (a[2] + b[2]) / 2.0,
        ]
    })
}

fn levels_f(cfg: &CoreConfig, img: &Frame<Rgb>) -> Vec<Frame<FRgb>> {
    let f = img.map(|p| [p[0] as f64, p[1] as f64, p[2] as f64]);
    let mut v = vec![f.clone()];
    match cfg.dwt {
        DwtMode::None => {}
        DwtMode::Vertical => v.push(haar_f(&f, true)),
        DwtMode::TwoD => v.push(haar_f(&haar_f(&f, true), false)),
        DwtMode::TwoLevel => {
            let l1 = haar_f(&f, true);
            v.push(haar_f(&l1, true));
            v.insert(1, l1);
        }
    }
    v
}

fn grey_f(p: FRgb) -> f64 {
    (GREY_WEIGHTS[0] as f64 * p[0] + GREY_WEIGHTS[1] as f64 * p[1] + GREY_WEIGHTS[2] as f64 * p[2])
        / 256.0
}

fn mean_f(v: &[f64], w: usize, h: usize, win: Window, n: f64) -> Vec<f64> {
    let mut out = Vec::new();
    box_sum(v, w, h, win, &mut out);
    out.iter_mut().for_each(|s| *s /= n);
    out
}

/// Real-valued Algorithm 1.
fn gif_f(i: &[f64], p: &[f64], w: usize, h: usize, win: Window, eps: f64) -> Vec<f64> {
    let n = win.area() as f64;
    let mi = mean_f(i, w, h, win, n);
    let mp = mean_f(p, w, h, win, n);
    let ii: Vec<f64> = i.iter().map(|v| v * v).collect();
    let ip: Vec<f64> = i.iter().zip(p).map(|(a, b)| a * b).collect();
    let mii = mean_f(&ii, w, h, win, n);
    let mip = mean_f(&ip, w, h, win, n);
    let mut a = vec![0.0; w * h];
    let mut b = vec![0.0; w * h];
    for k in 0..w * h {
        let var = mii[k] - mi[k] * mi[k];
        let cov = mip[k] - mi[k] * mp[k];
        a[k] = cov / (var + eps);
        b[k] = mp[k] - a[k] * mi[k];
    }
    let ma = mean_f(&a, w, h, win, n);
    let mb = mean_f(&b, w, h, win, n);
    (0..w * h).map(|k| ma[k] * i[k] + mb[k]).collect()
}

/// Real-valued Algorithm 1 with a colour guide: `a` is a 3-vector,
/// `(Sigma + eps U)^-1 cov(I, p)`, per pixel.
fn gif_colour_f(i: &[FRgb], p: &[f64], w: usize, h: usize, win: Window, eps: f64) -> Vec<f64> {
    let n = win.area() as f64;
    let ch = |c: usize| -> Vec<f64> { i.iter().map(|v| v[c]).collect() };
    let ic: Vec<Vec<f64>> = (0..3).map(ch).collect();
    let mi: Vec<Vec<f64>> = ic.iter().map(|v| mean_f(v, w, h, win, n)).collect();
    let mp = mean_f(p, w, h, win, n);
    let mip: Vec<Vec<f64>> = ic
        .iter()
        .map(|v| {
            let prod: Vec<f64> = v.iter().zip(p).map(|(a, b)| a * b).collect();
            mean_f(&prod, w, h, win, n)
        })
        .collect();
    let pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)];
    let mii: Vec<Vec<f64>> = pairs
        .iter()
        .map(|&(a, b)| {
            let prod: Vec<f64> = ic[a].iter().zip(&ic[b]).map(|(x, y)| x * y).collect();
            mean_f(&prod, w, h, win, n)
        })
        .collect();
    let mut av = vec![[0.0f64; 3]; w * h];
    let mut b = vec![0.0; w * h];
    for k in 0..w * h {
        let s = |j: usize| {
            let (a, c) = pairs[j];
            mii[j][k] - mi[a][k] * mi[c][k]
        };
        let (rr, rg, rb, gg, gb, bb) = (s(0) + eps, s(1), s(2), s(3) + eps, s(4), s(5) + eps);
        // The inverse of the symmetric [[rr rg rb] [rg gg gb] [rb gb bb]].
        let (c00, c01, c02) = (gg * bb - gb * gb, rb * gb - rg * bb, rg * gb - rb * gg);
        let (c11, c12, c22) = (rr * bb - rb * rb, rg * rb - rr * gb, rr * gg - rg * rg);
        let det = rr * c00 + rg * c01 + rb * c02;
        let cov: Vec<f64> = (0..3).map(|c| mip[c][k] - mi[c][k] * mp[k]).collect();
        let a = [
            (c00 * cov[0] + c01 * cov[1] + c02 * cov[2]) / det,
            (c01 * cov[0] + c11 * cov[1] + c12 * cov[2]) / det,
            (c02 * cov[0] + c12 * cov[1] + c22 * cov[2]) / det,
        ];
        b[k] = mp[k] - (a[0] * mi[0][k] + a[1] * mi[1][k] + a[2] * mi[2][k]);
        av[k] = a;
    }
    let ma: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            let v: Vec<f64> = av.iter().map(|a| a[c]).collect();
            mean_f(&v, w, h, win, n)
        })
        .collect();
    let mb = mean_f(&b, w, h, win, n);
    (0..w * h)
        .map(|k| ma[0][k] * i[k][0] + ma[1][k] * i[k][1] + ma[2][k] * i[k][2] + mb[k])
        .collect()
}

fn cost_f(cfg: &CoreConfig, l: FRgb, r: FRgb, gl: f64, gr: f64) -> f64 {
    let m = (l[0] - r[0]).abs() + (l[1] - r[1]).abs() + (l[2] - r[2]).abs();
    let g = (gl - gr).abs();
    m.min(3.0 * cfg.tc as f64) * (1u32 << cfg.alpha_color_shift) as f64
        + g.min(2.0 * cfg.tg as f64) * (1u32 << cfg.alpha_grad_shift) as f64
}

struct ViewF {
    rgb: Frame<FRgb>,
    grey: Frame<f64>,
    grad: Frame<f64>,
}

fn view_f(rgb: Frame<FRgb>) -> ViewF {
    let grey = rgb.map(grey_f);
    let grad = Frame::from_fn(grey.w, grey.h, |x, y| {
        grey.get_clamped(x as isize + 1, y as isize) - grey.get_clamped(x as isize - 1, y as isize)
    });
    ViewF { rgb, grey, grad }
}

fn argmin_f(v: impl Iterator<Item = f64>) -> usize {
    let mut best = (f64::INFINITY, 0usize);
    for (d, q) in v.enumerate() {
        if d == 0 || q < best.0 {
            best = (q, d);
        }
    }
    best.1
}

pub fn run_float(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
) -> Result<FloatOutput, ConfigError> {
    run_float_with(cfg, left, right, FloatOptions::default())
}

pub fn run_float_with(
    cfg: &CoreConfig,
    left: &Frame<Rgb>,
    right: &Frame<Rgb>,
    opts: FloatOptions,
) -> Result<FloatOutput, ConfigError> {
    let cfg = config_for_pair(cfg, left, right)?;
    let lv = levels_f(&cfg, left);
    let rv = levels_f(&cfg, right);
    let lgreys: Vec<Frame<f64>> = lv.iter().map(|f| f.map(grey_f)).collect();
    let rgreys: Vec<Frame<f64>> = rv.iter().map(|f| f.map(grey_f)).collect();
    let l = view_f(lv.last().unwrap().clone());
    let r = view_f(rv.last().unwrap().clone());
    let (w, h) = (l.rgb.w, l.rgb.h);
    let vd = cfg.volume_dmax();
    let cmax = cfg.cost_max() as f64;

    // Integer front end, when asked: the model's own cost slices.
    let int_views = if opts.integer_front_end {
        let li = front_end(&cfg, left).pop().unwrap();
        let ri = front_end(&cfg, right).pop().unwrap();
        let (lg, rg) = (grey_frame(&li), grey_frame(&ri));
        Some((li, ri, gradient_x(&lg), gradient_x(&rg), lg, rg))
    } else {
        None
    };
    let params = CostParams::from_config(&cfg);
    let census = opts.census.map(|c| {
        (
            c,
            census_f(&l.grey, c.rx, c.ry),
            census_f(&r.grey, c.rx, c.ry),
        )
    });
    let slice = |d: usize, right_ref: bool| -> (Vec<f64>, Vec<f64>) {
        let (refv, oth) = if right_ref { (&r, &l) } else { (&l, &r) };
        if let Some((li, ri, lgx, rgx, lg, rg)) = &int_views {
            let lsamp = ViewSamples { rgb: li, grad: lgx };
            let rsamp = ViewSamples { rgb: ri, grad: rgx };
            let (a, b, g) = if right_ref {
                (&rsamp, &lsamp, rg)
            } else {
                (&lsamp, &rsamp, lg)
            };
            let p = cost_slice(&params, a, b, d, right_ref);
            return (
                p.data.iter().map(|&v| v as f64).collect(),
                g.data.iter().map(|&v| v as f64).collect(),
            );
        }
        let p = Frame::from_fn(w, h, |x, y| {
            let xm = if right_ref { x + d } else { x.wrapping_sub(d) };
            if xm >= w {
                return cmax
                    + census
                        .as_ref()
                        .map_or(0.0, |(c, _, _)| c.weight * c.trunc as f64);
            }
            let base = cost_f(
                &cfg,
                refv.rgb.get(x, y),
                oth.rgb.get(xm, y),
                refv.grad.get(x, y),
                oth.grad.get(xm, y),
            );
            match &census {
                Some((c, cl, cr)) => {
                    let (a, b) = if right_ref { (cr, cl) } else { (cl, cr) };
                    let ham = (a.get(x, y) ^ b.get(xm, y)).count_ones().min(c.trunc);
                    base + c.weight * ham as f64
                }
                None => base,
            }
        });
        (p.data, refv.grey.data.clone())
    };
    let eps = cfg.eps as f64;
    let filt = |right_ref: bool| -> Vec<Vec<f64>> {
        (0..vd)
            .into_par_iter()
            .map(|d| {
                let (p, g) = slice(d, right_ref);
                if opts.colour_guidance {
                    let guide = if right_ref { &r.rgb } else { &l.rgb };
                    return gif_colour_f(&guide.data, &p, w, h, cfg.window(), eps);
                }
                gif_f(&g, &p, w, h, cfg.window(), eps)
            })
            .collect()
    };
    let ql = filt(false);
    let half_l = Frame::from_fn(w, h, |x, y| {
        argmin_f((0..vd).map(|d| ql[d][y * w + x])) as f64
    });
    let half_r = match cfg.right_map {
        RightMapMode::ShiftedLeft => Frame::from_fn(w, h, |x, y| {
            argmin_f(
                (0..vd)
                    .take_while(|d| x + d < w)
                    .map(|d| ql[d][y * w + x + d]),
            ) as f64
        }),
        RightMapMode::RightGuided => {
            let qr = filt(true);
            Frame::from_fn(w, h, |x, y| {
                argmin_f((0..vd).map(|d| qr[d][y * w + x])) as f64
            })
        }
    };
    let full_l = upsample_f(&cfg, &half_l, &lgreys);
    let full_r = upsample_f(&cfg, &half_r, &rgreys);
    let filled = lr_fill_f(&full_l, &full_r);
    Ok(FloatOutput {
        disparity: median_f(&filled, cfg.median),
    })
}

fn upsample_rows_f(
    half: &Frame<f64>,
    full_h: usize,
    mode: UpsampleMode,
    hg: &Frame<f64>,
    fg: &Frame<f64>,
) -> Frame<f64> {
    Frame::from_fn(half.w, full_h, |x, y| {
        let k = y / 2;
        let a = half.get(x, k);
        if y % 2 == 0 {
            return a;
        }
        let k1 = (k + 1).min(half.h - 1);
        let b = half.get(x, k1);
        match mode {
            UpsampleMode::Average => (a + b) / 2.0,
            UpsampleMode::EdgeAware => {
                let g = fg.get(x, y);
                if (hg.get(x, k1) - g).abs() < (hg.get(x, k) - g).abs() {
                    b
                } else {
                    a
                }
            }
        }
    })
}

fn upsample_f(cfg: &CoreConfig, half: &Frame<f64>, greys: &[Frame<f64>]) -> Frame<f64> {
    match cfg.dwt {
        DwtMode::None => half.clone(),
        DwtMode::Vertical => upsample_rows_f(half, greys[0].h, cfg.upsample, &greys[1], &greys[0]),
        DwtMode::TwoLevel => {
            let mid = upsample_rows_f(half, greys[1].h, cfg.upsample, &greys[2], &greys[1]);
            upsample_rows_f(&mid, greys[0].h, cfg.upsample, &greys[1], &greys[0])
        }
        DwtMode::TwoD => {
            let vg = Frame::from_fn(greys[1].w, greys[0].h, |x, y| {
                let b = (2 * x + 1).min(greys[0].w - 1);
                (greys[0].get(2 * x, y) + greys[0].get(b, y)) / 2.0
            });
            let rows = upsample_rows_f(half, greys[0].h, cfg.upsample, &greys[1], &vg);
            Frame::from_fn(greys[0].w, rows.h, |x, y| rows.get(x / 2, y) * 2.0)
        }
    }
}

fn lr_fill_f(dl: &Frame<f64>, dr: &Frame<f64>) -> Frame<f64> {
    let w = dl.w;
    let mut out = Frame::new(w, dl.h, 0.0);
    for y in 0..dl.h {
        let valid: Vec<bool> = (0..w)
            .map(|x| {
                let d = dl.get(x, y);
                let xm = x as f64 - d.round();
                xm >= 0.0 && (d - dr.get(xm as usize, y)).abs() <= 1.0
            })
            .collect();
        let mut right = vec![None; w];
        let mut last = None;
        for x in (0..w).rev() {
            if valid[x] {
                last = Some(dl.get(x, y));
            }
            right[x] = last;
        }
        let mut left: Option<f64> = None;
        for x in 0..w {
            let v = if valid[x] {
                left = Some(dl.get(x, y));
                dl.get(x, y)
            } else {
                match (left, right[x]) {
                    (Some(a), Some(b)) => a.min(b),
                    (Some(a), None) => a,
                    (None, Some(b)) => b,
                    (None, None) => 0.0,
                }
            };
            out.set(x, y, v);
        }
    }
    out
}

fn median_f(d: &Frame<f64>, k: usize) -> Frame<f32> {
    let r = (k / 2) as isize;
    let mut win = Vec::with_capacity(k * k);
    Frame::from_fn(d.w, d.h, |x, y| {
        win.clear();
        for dy in -r..=r {
            for dx in -r..=r {
                win.push(d.get_clamped(x as isize + dx, y as isize + dy));
            }
        }
        win.sort_by(|a, b| a.total_cmp(b));
        win[win.len() / 2] as f32
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> Frame<f64> {
        Frame::from_fn(w, h, |x, y| ((x * 37 + y * 11) % 97) as f64)
    }

    /// A flat image has no darker neighbour; a ramp's bits say which
    /// neighbours are lower.
    #[test]
    fn census_strings_mark_the_darker_neighbours() {
        let flat = Frame::from_fn(5, 4, |_, _| 9.0);
        assert!(census_f(&flat, 1, 1).data.iter().all(|&b| b == 0));
        let g = Frame::from_fn(6, 6, |x, _| x as f64);
        let c = census_f(&g, 1, 1);
        // Inside, the three left neighbours of each row are darker: bits
        // (dy, dx) = (-1,-1), (0,-1), (1,-1) of the 8, in raster order.
        assert_eq!(c.get(3, 3), 0b1001_0100);
        // At the left border the clamped neighbours equal the centre.
        assert_eq!(c.get(0, 3), 0);
    }

    /// With R = G = B the colour guided filter is the grey one at a third
    /// of the eps: Sigma = s 11^T + eps U, so a = c / (3 s + eps) per channel.
    #[test]
    fn colour_guide_on_a_grey_image_is_the_grey_filter() {
        let (w, h) = (23, 17);
        let g = ramp(w, h);
        let p: Vec<f64> = (0..w * h).map(|k| ((k * 13) % 41) as f64).collect();
        let rgb: Vec<FRgb> = g.data.iter().map(|&v| [v, v, v]).collect();
        let win = Window::new(3, 2);
        let colour = gif_colour_f(&rgb, &p, w, h, win, 12.0);
        let grey = gif_f(&g.data, &p, w, h, win, 4.0);
        for (a, b) in colour.iter().zip(&grey) {
            assert!((a - b).abs() < 1e-6, "{a} {b}");
        }
    }
}
