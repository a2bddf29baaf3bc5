//! Stage 3: cost volume construction, one cost computation unit (CCU) per d
//! (paper eq. 3-5).
//!
//! `C = (min(M, 3 Tc) << alpha_color_shift) + (min(G, 2 Tg) << alpha_grad_shift)`
//! with `M = sum_c |L_c(x) - R_c(x - d)|` (truncating the channel sum at 3 Tc is
//! the mean-over-channels truncation at Tc without a divide) and
//! `G = |gx_L(x) - gx_R(x - d)|` on the doubled gradient (so 2 Tg). The alpha
//! balance is the ratio of the two power-of-two weights. Pixels with x < d have
//! no match and get the maximum cost.

use super::frame::{Frame, Rgb};
use crate::config::CoreConfig;

#[derive(Clone, Copy, Debug)]
pub struct CostParams {
    pub color_trunc: u32,
    pub grad_trunc: u32,
    pub color_shift: u32,
    pub grad_shift: u32,
    pub cost_max: u8,
}

impl CostParams {
    pub fn from_config(cfg: &CoreConfig) -> Self {
        CostParams {
            color_trunc: 3 * cfg.tc,
            grad_trunc: 2 * cfg.tg,
            color_shift: cfg.alpha_color_shift,
            grad_shift: cfg.alpha_grad_shift,
            cost_max: cfg.cost_max() as u8,
        }
    }

    /// One CCU: the cost of matching left pixel `l` with right pixel `r`.
    #[inline]
    pub fn cost(&self, l: Rgb, r: Rgb, gl: i16, gr: i16) -> u8 {
        let m = (l[0] as i32 - r[0] as i32).unsigned_abs()
            + (l[1] as i32 - r[1] as i32).unsigned_abs()
            + (l[2] as i32 - r[2] as i32).unsigned_abs();
        let g = (gl as i32 - gr as i32).unsigned_abs();
        ((m.min(self.color_trunc) << self.color_shift)
            + (g.min(self.grad_trunc) << self.grad_shift)) as u8
    }
}

/// One views' samples as the CCUs see them.
pub struct ViewSamples<'a> {
    pub rgb: &'a Frame<Rgb>,
    pub grad: &'a Frame<i16>,
}

/// Row `y` of the cost slice for disparity `d`: reference view `refv`
/// matched against `other` at `x - d` (left-referenced) or `x + d`
/// (right-referenced). Unmatched pixels get `cost_max`.
pub fn cost_row(
    p: &CostParams,
    refv: &ViewSamples,
    other: &ViewSamples,
    d: usize,
    right_referenced: bool,
    y: usize,
    orow: &mut [u8],
) {
    let w = refv.rgb.w;
    let d = d.min(w);
    let (rr, rg) = (refv.rgb.row(y), refv.grad.row(y));
    let (or, og) = (other.rgb.row(y), other.grad.row(y));
    // Matched span: x in [d, w) against x - d, or x in [0, w - d) against x + d.
    let (dst, refs, oths) = if right_referenced {
        orow[w - d..].fill(p.cost_max);
        (&mut orow[..w - d], 0..w - d, d..w)
    } else {
        orow[..d].fill(p.cost_max);
        (&mut orow[d..], d..w, 0..w - d)
    };
    for (((o, (&l, &gl)), &r), &gr) in dst
        .iter_mut()
        .zip(rr[refs.clone()].iter().zip(&rg[refs]))
        .zip(&or[oths.clone()])
        .zip(&og[oths])
    {
        *o = p.cost(l, r, gl, gr);
    }
}

/// The whole cost slice for disparity `d` (see `cost_row`).
pub fn cost_slice(
    p: &CostParams,
    refv: &ViewSamples,
    other: &ViewSamples,
    d: usize,
    right_referenced: bool,
) -> Frame<u8> {
    let (w, h) = (refv.rgb.w, refv.rgb.h);
    let mut out = Frame::new(w, h, p.cost_max);
    for (y, row) in out.data.chunks_mut(w).enumerate() {
        cost_row(p, refv, other, d, right_referenced, y, row);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_worked_costs() {
        let p = CostParams::from_config(&CoreConfig::paper());
        assert_eq!(p.cost_max, 21 + 64);
        // M = 1 + 2 + 3 = 6, G = 1: 6 + (1 << 4) = 22
        assert_eq!(p.cost([10, 10, 10], [11, 12, 13], 5, 4), 22);
        // both truncated: 21 + (4 << 4)
        assert_eq!(p.cost([0, 0, 0], [255, 255, 255], -255, 255), 85);
        assert_eq!(p.cost([7, 7, 7], [7, 7, 7], 3, 3), 0);
    }

    #[test]
    fn unmatched_pixels_get_max_cost() {
        let cfg = CoreConfig::paper();
        let p = CostParams::from_config(&cfg);
        let rgb = Frame::new(5, 1, [0u8; 3]);
        let grad = Frame::new(5, 1, 0i16);
        let v = ViewSamples {
            rgb: &rgb,
            grad: &grad,
        };
        let s = cost_slice(&p, &v, &v, 2, false);
        assert_eq!(s.data, vec![85, 85, 0, 0, 0]);
        let s = cost_slice(&p, &v, &v, 2, true);
        assert_eq!(s.data, vec![0, 0, 0, 85, 85]);
    }
}
