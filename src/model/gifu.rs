//! Stage 4: the guided image filtering unit (GIFU), one per disparity
//! (Algorithm 1 on sums; see `guidance` for the shared statistics).
//!
//! Per pixel, with p the cost slice and the stored formats of [`GifFormat`]
//! (FA = `a_frac_bits`, A = `a_bits`, K = `b_shift`, B = `b_bits`):
//! - `Sp = sum p`, `SIp = sum I*p` (exact box sums)
//! - `covN = N*SIp - SI*Sp` (= N^2 cov_Ip, exact)
//! - `c = sat18(covN * 2^s)` (the shared normalisation shift; s < 0 floors)
//! - `a = satA((c * recip) >> (23 - FA))` (floor) = cov/(var+eps) in Q.FA
//! - `bN = (Sp << FA) - a*SI` (= N b in Q.FA),
//!   `bs = satB(bN >> (FA-1+K))` (floor) = 2N b / 2^K
//! - second pass: `Sa = sum a`, `Sb = sum bs` (exact box sums)
//! - `Q = ((Sa * NI) >> (FA-1+K)) + Sb` (floor) = 2 N^2 q / 2^K
//! - `qw = sat16(Q >> SQ)` with SQ = max(0, bitlen(2N^2) - 7 - K): 64..127
//!   steps per cost unit, the value the WTA compares.
//!
//! a and bs are what the second pass stores in its row buffers (2 ry rows of
//! each per disparity), so their widths are the guided filter's block RAM.

use super::boxfilter::{BoxRows, BoxSample, Window};
use super::guidance::{GuidanceStats, MANT_BITS, RECIP_SHIFT};

/// Width of the normalised covariance `c` (signed).
pub const C_BITS: u32 = 18;
/// Width of the filtered cost `qw` the WTA compares (signed).
pub const Q_BITS: u32 = 16;

#[inline]
pub fn saturate(v: i64, bits: u32) -> i64 {
    let hi = (1i64 << (bits - 1)) - 1;
    v.clamp(-hi - 1, hi)
}

/// The stored formats of the coefficients a and bs (the second pass's row
/// buffers) and the shifts that follow from them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GifFormat {
    /// Fractional bits of a (Q.FA).
    pub fa: u32,
    /// Width of the stored a (signed; a saturates to it).
    pub a_bits: u32,
    /// LSBs of 2N b dropped before it is stored.
    pub b_shift: u32,
    /// Width of the stored bs (signed; bs saturates to it).
    pub b_bits: u32,
}

impl GifFormat {
    /// Wide enough that nothing saturates, no LSB of b dropped.
    pub const fn exact(fa: u32) -> Self {
        GifFormat {
            fa,
            a_bits: 32,
            b_shift: 0,
            b_bits: 48,
        }
    }

    pub fn from_config(cfg: &crate::config::CoreConfig) -> Self {
        GifFormat {
            fa: cfg.a_frac_bits,
            a_bits: cfg.a_bits,
            b_shift: cfg.b_shift,
            b_bits: cfg.b_bits,
        }
    }

    /// Right shift from a*SI's and Sa*NI's Q.FA to bs's scale.
    pub fn b_scale(&self) -> u32 {
        self.fa - 1 + self.b_shift
    }
}

/// Right shift of the final sum: keeps 64..127 steps per cost unit.
pub fn q_shift(n: i64, b_shift: u32) -> u32 {
    let bl = 64 - ((2 * n * n) as u64).leading_zeros();
    bl.saturating_sub(7 + b_shift)
}

/// One GIFU, streaming row by row like the hardware: four box filters (p,
/// I*p, then a and b) with their line buffers, and the per-pixel arithmetic
/// between them. Widths: p, I*p, their sums and a fit i32 for every window
/// area N <= 961 (both radii <= 15) and FA <= 14 (SIp <= 961 * 255^2,
/// |a| <= 2^20, Sa <= 961 * 2^20); b and its sum need i64 in general, and fit
/// i32 when `b_sum_fits_i32(N, ..)` says so (the paper's N = 49): `B` is only
/// the host type, the values are identical.
pub struct GifuStream<B: BoxSample = i64> {
    w: usize,
    h: usize,
    win: Window,
    fmt: GifFormat,
    box_p: BoxRows<i32>,
    box_ip: BoxRows<i32>,
    box_a: BoxRows<i32>,
    box_b: BoxRows<B>,
    prow: Vec<u8>,
    sp: Vec<i32>,
    sip: Vec<i32>,
    sa: Vec<i32>,
    sb: Vec<B>,
    q: Vec<i16>,
}

/// Is every |sum of bs| below 2^31? |bs| <= 2 (Sp_max + 2^(C_BITS-MANT_BITS) SI_max).
pub fn b_sum_fits_i32(n: i64, cost_max: i64) -> bool {
    let a_int = 1i64 << (C_BITS - 1 - (MANT_BITS - 1));
    let bs_max = 2 * (n * cost_max + a_int * n * 255) + 2;
    n * bs_max < i32::MAX as i64
}

impl<B: BoxSample> GifuStream<B> {
    /// `win` must be the window `GuidanceStats` were computed with.
    pub fn new(w: usize, h: usize, win: impl Into<Window>, fmt: GifFormat) -> Self {
        let win = win.into();
        GifuStream {
            w,
            h,
            win,
            fmt,
            box_p: BoxRows::new(w, h, win),
            box_ip: BoxRows::new(w, h, win),
            box_a: BoxRows::new(w, h, win),
            box_b: BoxRows::new(w, h, win),
            prow: vec![0; w],
            sp: vec![0; w],
            sip: vec![0; w],
            sa: vec![0; w],
            sb: vec![B::default(); w],
            q: vec![0; w],
        }
    }

    /// Filter one cost slice: `cost(y, row)` fills row y of p (rows are
    /// requested in order), `emit(y, q)` receives the filtered rows in order.
    pub fn run(
        &mut self,
        g: &GuidanceStats,
        mut cost: impl FnMut(usize, &mut [u8]),
        mut emit: impl FnMut(usize, &[i16]),
    ) {
        // The N of the arithmetic comes from `g`: the boxes must agree with it.
        assert_eq!(self.win, g.win, "GIFU and guidance windows differ");
        let w = self.w;
        self.box_p.reset();
        self.box_ip.reset();
        self.box_a.reset();
        self.box_b.reset();
        for y in 0..self.h {
            cost(y, &mut self.prow);
            let irow = &g.i[y * w..(y + 1) * w];
            for (o, &p) in self.box_p.slot().iter_mut().zip(&self.prow) {
                *o = p as i32;
            }
            for ((o, &p), &i) in self.box_ip.slot().iter_mut().zip(&self.prow).zip(irow) {
                *o = p as i32 * i as i32;
            }
            self.box_p.commit();
            self.box_ip.commit();
            while self.box_p.ready() {
                let yy = self.box_p.pop(&mut self.sp);
                self.box_ip.pop(&mut self.sip);
                coefficients_row(
                    g,
                    yy,
                    self.fmt,
                    &self.sp,
                    &self.sip,
                    self.box_a.slot(),
                    self.box_b.slot(),
                );
                self.box_a.commit();
                self.box_b.commit();
                while self.box_a.ready() {
                    let y2 = self.box_a.pop(&mut self.sa);
                    self.box_b.pop(&mut self.sb);
                    output_row(g, y2, self.fmt, &self.sa, &self.sb, &mut self.q);
                    emit(y2, &self.q);
                }
            }
        }
    }
}

/// a and b (as 2N b) for one row from the first-pass sums.
fn coefficients_row<B: BoxSample>(
    g: &GuidanceStats,
    y: usize,
    fmt: GifFormat,
    sp: &[i32],
    sip: &[i32],
    a_out: &mut [i32],
    b_out: &mut [B],
) {
    let w = g.w;
    let k0 = y * w;
    let (si, shift, recip) = (
        &g.si[k0..k0 + w],
        &g.shift[k0..k0 + w],
        &g.recip[k0..k0 + w],
    );
    let n = g.n;
    let c_max = (1i64 << (C_BITS - 1)) - 1;
    let fa = fmt.fa;
    let rs = RECIP_SHIFT - fa;
    let bsh = fmt.b_scale();
    for x in 0..w {
        let (si, sp) = (si[x] as i64, sp[x] as i64);
        let cov_n = n * sip[x] as i64 - si * sp;
        // The shared shift s, as a left shift by max(s, 0) then an arithmetic
        // (floor) right shift by max(-s, 0): exactly one of them is non-zero.
        let sh = shift[x] as i32;
        let c = ((cov_n << sh.max(0)) >> (-sh).max(0)).clamp(-c_max - 1, c_max);
        let a = saturate((c * recip[x] as i64) >> rs, fmt.a_bits);
        a_out[x] = a as i32;
        b_out[x] = B::from_i64(saturate(((sp << fa) - a * si) >> bsh, fmt.b_bits));
    }
}

/// qw for one row from the second-pass sums.
fn output_row<B: BoxSample>(
    g: &GuidanceStats,
    y: usize,
    fmt: GifFormat,
    sa: &[i32],
    sb: &[B],
    q: &mut [i16],
) {
    let w = g.w;
    let ni = &g.ni[y * w..(y + 1) * w];
    let sq = q_shift(g.n, fmt.b_shift);
    let bsh = fmt.b_scale();
    for x in 0..w {
        let v = ((sa[x] as i64 * ni[x] as i64) >> bsh) + sb[x].to_i64();
        q[x] = saturate(v >> sq, Q_BITS) as i16;
    }
}

/// Filter a whole cost slice `p` (w*h, row-major) guided by `g` into `out`;
/// `win` is `g`'s window (a radius or a [`Window`]).
pub fn gifu(
    g: &GuidanceStats,
    p: &[u8],
    win: impl Into<Window>,
    fmt: GifFormat,
    out: &mut Vec<i16>,
) {
    let w = g.w;
    out.clear();
    out.resize(w * g.h, 0);
    let mut s = GifuStream::<i64>::new(w, g.h, win, fmt);
    s.run(
        g,
        |y, row| row.copy_from_slice(&p[y * w..(y + 1) * w]),
        |y, q| out[y * w..(y + 1) * w].copy_from_slice(q),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::frame::Frame;
    use crate::model::guidance::{guidance_stats, normalise, reciprocal};

    /// Window sums by brute force (clamped indices), independent of `box_sum`.
    fn naive_sum(v: &[i64], w: usize, h: usize, win: Window) -> Vec<i64> {
        let (rx, ry) = (win.rx as isize, win.ry as isize);
        let at = |x: isize, y: isize| {
            let x = x.clamp(0, w as isize - 1) as usize;
            let y = y.clamp(0, h as isize - 1) as usize;
            v[y * w + x]
        };
        (0..w * h)
            .map(|k| {
                let (x, y) = ((k % w) as isize, (k / w) as isize);
                let mut s = 0;
                for dy in -ry..=ry {
                    for dx in -rx..=rx {
                        s += at(x + dx, y + dy);
                    }
                }
                s
            })
            .collect()
    }

    /// The module's formulas, frame at a time, on brute-force window sums.
    fn naive_gifu(i: &Frame<u8>, p: &[u8], win: Window, eps: u32, fmt: GifFormat) -> Vec<i16> {
        let fa = fmt.fa;
        let (w, h) = (i.w, i.h);
        let n = win.area() as i64;
        let iv: Vec<i64> = i.data.iter().map(|&v| v as i64).collect();
        let pv: Vec<i64> = p.iter().map(|&v| v as i64).collect();
        let sq =
            |f: &dyn Fn(usize) -> i64| naive_sum(&(0..w * h).map(f).collect::<Vec<_>>(), w, h, win);
        let (si, sii) = (sq(&|k| iv[k]), sq(&|k| iv[k] * iv[k]));
        let (sp, sip) = (sq(&|k| pv[k]), sq(&|k| iv[k] * pv[k]));
        let mut a = vec![0i64; w * h];
        let mut bs = vec![0i64; w * h];
        for k in 0..w * h {
            let (s, m) = normalise((n * sii[k] - si[k] * si[k] + eps as i64 * n * n) as u64);
            let cov = n * sip[k] - si[k] * sp[k];
            let c = if s >= 0 { cov << s } else { cov >> -s };
            let c = saturate(c, C_BITS);
            a[k] = saturate((c * reciprocal(m) as i64) >> (RECIP_SHIFT - fa), fmt.a_bits);
            bs[k] = saturate(
                ((sp[k] << fa) - a[k] * si[k]) >> (fa - 1 + fmt.b_shift),
                fmt.b_bits,
            );
        }
        let (sa, sb) = (naive_sum(&a, w, h, win), naive_sum(&bs, w, h, win));
        (0..w * h)
            .map(|k| {
                let q = ((sa[k] * n * iv[k]) >> (fa - 1 + fmt.b_shift)) + sb[k];
                saturate(q >> q_shift(n, fmt.b_shift), Q_BITS) as i16
            })
            .collect()
    }

    #[test]
    fn non_square_windows_match_the_naive_formulas() {
        // Narrow stored formats saturate on these inputs (a up to ~+-40, bs
        // well past 2^11), so the saturations are exercised as well.
        let narrow = |fa, a_bits, b_shift, b_bits| GifFormat {
            fa,
            a_bits,
            b_shift,
            b_bits,
        };
        for &(w, h, win, eps, fmt) in &[
            (
                40usize,
                12usize,
                Window::new(7, 2),
                16u32,
                GifFormat::exact(10),
            ),
            (21, 9, Window::new(3, 1), 1, GifFormat::exact(12)),
            (9, 17, Window::new(1, 3), 64, GifFormat::exact(8)),
            (6, 4, Window::new(7, 2), 1, GifFormat::exact(10)),
            (15, 10, Window::square(2), 3, GifFormat::exact(10)),
            (40, 12, Window::new(7, 2), 16, narrow(6, 10, 6, 12)),
            (21, 9, Window::new(3, 1), 1, narrow(6, 8, 3, 9)),
            (15, 10, Window::square(3), 1, narrow(7, 11, 8, 11)),
        ] {
            let i = Frame::from_fn(w, h, |x, y| {
                (if x < w / 2 { 40 } else { 200 } + (x * 13 + y * 29) % 40) as u8
            });
            let p: Vec<u8> = (0..w * h)
                .map(|k| ((k * 7919 + k / w) % 86) as u8)
                .collect();
            let g = guidance_stats(&i, win, eps);
            let mut got = Vec::new();
            gifu(&g, &p, win, fmt, &mut got);
            assert_eq!(
                got,
                naive_gifu(&i, &p, win, eps, fmt),
                "{w}x{h} {win} {fmt:?}"
            );
            // The i32 host type gives the same values where the bound allows it.
            assert!(b_sum_fits_i32(win.area() as i64, 85));
            let mut got32 = vec![0i16; w * h];
            GifuStream::<i32>::new(w, h, win, fmt).run(
                &g,
                |y, row| row.copy_from_slice(&p[y * w..(y + 1) * w]),
                |y, q| got32[y * w..(y + 1) * w].copy_from_slice(q),
            );
            assert_eq!(got32, got, "{w}x{h} {win} i32");
        }
    }

    #[test]
    #[should_panic(expected = "windows differ")]
    fn mismatched_windows_are_refused() {
        let i = Frame::new(10, 10, 5u8);
        let g = guidance_stats(&i, Window::new(3, 1), 1);
        gifu(&g, &[0; 100], 3, GifFormat::exact(10), &mut Vec::new());
    }

    #[test]
    fn i32_and_i64_b_sums_give_identical_q() {
        let (w, h, r) = (37usize, 21usize, 3usize);
        let i = Frame::from_fn(w, h, |x, y| ((x * 97 + y * 61) % 256) as u8);
        let p: Vec<u8> = (0..w * h).map(|k| ((k * 7919) % 86) as u8).collect();
        assert!(b_sum_fits_i32(49, 85));
        let g = guidance_stats(&i, r, 1);
        let run = |use32: bool| {
            let mut out = vec![0i16; w * h];
            let cost = |y: usize, row: &mut [u8]| row.copy_from_slice(&p[y * w..(y + 1) * w]);
            let emit = |y: usize, q: &[i16]| out[y * w..(y + 1) * w].copy_from_slice(q);
            if use32 {
                GifuStream::<i32>::new(w, h, r, GifFormat::exact(10)).run(&g, cost, emit);
            } else {
                GifuStream::<i64>::new(w, h, r, GifFormat::exact(10)).run(&g, cost, emit);
            }
            out
        };
        assert_eq!(run(true), run(false));
        assert!(!b_sum_fits_i32(961, 255));
    }

    #[test]
    fn q_shift_values() {
        assert_eq!(q_shift(49, 0), 6); // 2*49^2 = 4802, 13 bits
        assert_eq!(q_shift(9, 0), 1); // 162, 8 bits
        assert_eq!(q_shift(49, 4), 2);
        assert_eq!(q_shift(49, 8), 0);
    }

    #[test]
    fn constant_cost_passes_through() {
        // Flat p: cov = 0, a = 0, b = mean p, q = p (times 2N^2 >> SQ).
        let i = Frame::from_fn(12, 10, |x, y| ((x * 37 + y * 11) % 256) as u8);
        let g = guidance_stats(&i, 2, 1);
        let p = vec![40u8; 120];
        let mut out = Vec::new();
        gifu(&g, &p, 2, GifFormat::exact(10), &mut out);
        let n = 25i64;
        let expect = ((2 * n * n * 40) >> q_shift(n, 0)) as i16;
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
        gifu(&g, &p, 1, GifFormat::exact(12), &mut out);
        let scale = (2 * 9 * 9) as f64 / (1u64 << q_shift(9, 0)) as f64;
        for k in 0..p.len() {
            let q = out[k] as f64 / scale;
            assert!((q - p[k] as f64).abs() < 0.1, "k={k} q={q} p={}", p[k]);
        }
    }
}
