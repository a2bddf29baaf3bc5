//! Stage 4: the guided image filtering unit (GIFU), one per disparity
//! (Algorithm 1 on sums; see `guidance` for the shared statistics).
//!
//! Per pixel, with p the cost slice and FA = `a_frac_bits`:
//! - `Sp = sum p`, `SIp = sum I*p` (exact box sums)
//! - `covN = N*SIp - SI*Sp` (= N^2 cov_Ip, exact)
//! - `c = sat22(covN * 2^s)` (the shared normalisation shift; s < 0 floors)
//! - `a = (c * recip) >> (31 - FA)` (floor) = cov/(var+eps) in Q.FA, 17+ bits
//! - `bN = (Sp << FA) - a*SI` (= N b in Q.FA), `bs = bN >> (FA-1)` (floor) = 2N b
//! - second pass: `Sa = sum a`, `Sb = sum bs` (exact box sums)
//! - `Q = ((Sa * NI) >> (FA-1)) + Sb` (floor) = 2 N^2 q
//! - `qw = sat16(Q >> SQ)` with SQ = bitlen(2N^2) - 7: 64..127 steps per cost
//!   unit, the value the WTA compares.

use super::boxfilter::box_sum;
use super::guidance::{GuidanceStats, RECIP_SHIFT};

/// Width of the normalised covariance `c` (signed).
pub const C_BITS: u32 = 22;
/// Width of the filtered cost `qw` the WTA compares (signed).
pub const Q_BITS: u32 = 16;

#[inline]
pub fn saturate(v: i64, bits: u32) -> i64 {
    let hi = (1i64 << (bits - 1)) - 1;
    v.clamp(-hi - 1, hi)
}

/// Right shift of the final sum: keeps 64..127 steps per cost unit.
pub fn q_shift(n: i64) -> u32 {
    let bl = 64 - ((2 * n * n) as u64).leading_zeros();
    bl.saturating_sub(7)
}

/// Scratch buffers reused across disparities (one set per worker thread).
/// Widths: p, I*p, their sums and a fit i32 for every r <= 15 and FA <= 14
/// (SIp <= 961 * 255^2, |a| <= 2^20, Sa <= 961 * 2^20); b and its sum need i64.
#[derive(Default)]
pub struct GifuScratch {
    p: Vec<i32>,
    ip: Vec<i32>,
    sp: Vec<i32>,
    sip: Vec<i32>,
    a: Vec<i32>,
    b: Vec<i64>,
    sa: Vec<i32>,
    sb: Vec<i64>,
}

/// Filter one cost slice `p` (w*h, row-major) guided by `g`; writes qw.
pub fn gifu(
    g: &GuidanceStats,
    p: &[u8],
    r: usize,
    a_frac_bits: u32,
    s: &mut GifuScratch,
    out: &mut Vec<i16>,
) {
    let (w, h, n) = (g.w, g.h, g.n);
    let fa = a_frac_bits;
    s.p.clear();
    s.p.extend(p.iter().map(|&v| v as i32));
    s.ip.clear();
    s.ip.extend(p.iter().zip(&g.i).map(|(&pv, &iv)| pv as i32 * iv as i32));
    box_sum(&s.p, w, h, r, &mut s.sp);
    box_sum(&s.ip, w, h, r, &mut s.sip);
    s.a.resize(w * h, 0);
    s.b.resize(w * h, 0);
    let c_max = (1i64 << (C_BITS - 1)) - 1;
    let rs = RECIP_SHIFT - fa;
    for (((((a_out, b_out), &si), &sp), &sip), (&sh, &recip)) in
        s.a.iter_mut()
            .zip(s.b.iter_mut())
            .zip(&g.si)
            .zip(&s.sp)
            .zip(&s.sip)
            .zip(g.shift.iter().zip(&g.recip))
    {
        let (si, sp) = (si as i64, sp as i64);
        let cov_n = n * sip as i64 - si * sp;
        // The shared shift s, as a left shift by max(s, 0) then an arithmetic
        // (floor) right shift by max(-s, 0): exactly one of them is non-zero.
        let sh = sh as i32;
        let c = ((cov_n << sh.max(0)) >> (-sh).max(0)).clamp(-c_max - 1, c_max);
        let a = (c * recip as i64) >> rs;
        *a_out = a as i32;
        *b_out = ((sp << fa) - a * si) >> (fa - 1);
    }
    box_sum(&s.a, w, h, r, &mut s.sa);
    box_sum(&s.b, w, h, r, &mut s.sb);
    let sq = q_shift(n);
    out.clear();
    out.extend(s.sa.iter().zip(&g.ni).zip(&s.sb).map(|((&sa, &ni), &sb)| {
        let q = ((sa as i64 * ni as i64) >> (fa - 1)) + sb;
        saturate(q >> sq, Q_BITS) as i16
    }));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::frame::Frame;
    use crate::model::guidance::guidance_stats;

    #[test]
    fn q_shift_values() {
        assert_eq!(q_shift(49), 6); // 2*49^2 = 4802, 13 bits
        assert_eq!(q_shift(9), 1); // 162, 8 bits
    }

    #[test]
    fn constant_cost_passes_through() {
        // Flat p: cov = 0, a = 0, b = mean p, q = p (times 2N^2 >> SQ).
        let i = Frame::from_fn(12, 10, |x, y| ((x * 37 + y * 11) % 256) as u8);
        let g = guidance_stats(&i, 2, 1);
        let p = vec![40u8; 120];
        let mut out = Vec::new();
        gifu(&g, &p, 2, 10, &mut GifuScratch::default(), &mut out);
        let n = 25i64;
        let expect = ((2 * n * n * 40) >> q_shift(n)) as i16;
        assert!(
            out.iter().all(|&q| q == expect),
            "{:?} vs {expect}",
            &out[..5]
        );
    }

    #[test]
    fn cost_equal_to_guidance_is_reproduced() {
        // p = I/4 exactly (a ramp, linear in I everywhere): a = 1/4, q = p up to rounding.
        let i = Frame::from_fn(16, 16, |x, y| (x * 8 + y * 4) as u8);
        let p: Vec<u8> = i.data.iter().map(|&v| v / 4).collect();
        let g = guidance_stats(&i, 1, 1);
        let mut out = Vec::new();
        gifu(&g, &p, 1, 12, &mut GifuScratch::default(), &mut out);
        let scale = (2 * 9 * 9) as f64 / (1u64 << q_shift(9)) as f64;
        for k in 0..p.len() {
            let q = out[k] as f64 / scale;
            assert!((q - p[k] as f64).abs() < 0.1, "k={k} q={q} p={}", p[k]);
        }
    }
}
