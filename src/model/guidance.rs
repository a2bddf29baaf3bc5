//! Shared guidance statistics: computed once per pixel from the guidance grey
//! image and fed to all `dmax` GIFUs (Algorithm 1's mean_I, var_I and the one
//! reciprocal of var_I + eps).
//!
//! Everything is kept as window *sums* (N = (2rx+1)(2ry+1), the window area): the N and N^2 factors of
//! the means cancel in a = cov/var, and a per-pixel positive scale of q does
//! not change the WTA, so no division by N is ever needed.
//!
//! - `SI = sum I`, `SII = sum I^2` (exact).
//! - `varN = N*SII - SI^2` = N^2 var_I (exact, >= 0).
//! - `den = varN + eps*N^2`.
//! - den is normalised like a float mantissa: `m = den * 2^s` in `[2^11, 2^12)`
//!   (s < 0 truncates), and `recip = floor(2^23 / m)` in `(2^11, 2^12]`, 13 bits:
//!   a 2048-entry ROM in hardware (one block RAM, shared by every GIFU). A
//!   16-bit mantissa measured 9.682 on Middlebury against 9.687 for 12 bits.
//!   Every GIFU multiplies its own covariance, shifted by the same s, by recip.

use super::boxfilter::{box_sum, Window};
use super::frame::Frame;
use rayon::prelude::*;

/// Mantissa width of the normalised denominator.
pub const MANT_BITS: u32 = 12;
/// recip = floor(2^RECIP_SHIFT / m).
pub const RECIP_SHIFT: u32 = 23;

#[derive(Clone, Debug)]
pub struct GuidanceStats {
    pub w: usize,
    pub h: usize,
    /// The box window of every sum.
    pub win: Window,
    /// Window area N.
    pub n: i64,
    /// The guidance grey I.
    pub i: Vec<u8>,
    /// Window sum of I.
    pub si: Vec<i32>,
    /// N * I, the per-pixel operand of the final q multiply.
    pub ni: Vec<i32>,
    /// Normalisation shift s of den (positive: left shift).
    pub shift: Vec<i8>,
    /// floor(2^23 / m).
    pub recip: Vec<u32>,
}

/// Normalise `den >= 1` to a 12-bit mantissa: returns (s, m) with
/// m = den << s (s >= 0) or den >> -s (s < 0), 2^11 <= m < 2^12.
#[inline]
pub fn normalise(den: u64) -> (i32, u32) {
    debug_assert!(den >= 1);
    let bl = 64 - den.leading_zeros();
    if bl > MANT_BITS {
        let k = bl - MANT_BITS;
        (-(k as i32), (den >> k) as u32)
    } else {
        let k = MANT_BITS - bl;
        (k as i32, (den << k) as u32)
    }
}

#[inline]
pub fn reciprocal(m: u32) -> u32 {
    ((1u64 << RECIP_SHIFT) / m as u64) as u32
}

/// The statistics of guidance `i` over `win` (a radius or a [`Window`]).
pub fn guidance_stats(i: &Frame<u8>, win: impl Into<Window>, eps: u32) -> GuidanceStats {
    let (w, h) = (i.w, i.h);
    let win = win.into();
    let n = win.area() as i64;
    // SI <= 961 * 255 and SII <= 961 * 255^2 fit i32 for every N <= 961
    // (both radii <= 15).
    let iv: Vec<i32> = i.data.iter().map(|&v| v as i32).collect();
    let ii: Vec<i32> = iv.iter().map(|&v| v * v).collect();
    let (mut si, mut sii) = (Vec::new(), Vec::new());
    rayon::join(
        || box_sum(&iv, w, h, win, &mut si),
        || box_sum(&ii, w, h, win, &mut sii),
    );
    let e = eps as i64 * n * n;
    // The ROM: recip of every 12-bit mantissa (a divide per pixel costs more
    // than the whole box sum).
    let rom: Vec<u32> = (1u32 << (MANT_BITS - 1)..1 << MANT_BITS)
        .map(reciprocal)
        .collect();
    let (shift, recip): (Vec<i8>, Vec<u32>) = si
        .par_iter()
        .zip(&sii)
        .map(|(&s1, &s2)| {
            let (s1, s2) = (s1 as i64, s2 as i64);
            let var_n = n * s2 - s1 * s1;
            debug_assert!(var_n >= 0);
            let (s, m) = normalise((var_n + e) as u64);
            (s as i8, rom[(m - (1 << (MANT_BITS - 1))) as usize])
        })
        .unzip();
    GuidanceStats {
        w,
        h,
        win,
        n,
        i: i.data.clone(),
        si,
        ni: iv.iter().map(|&v| v * n as i32).collect(),
        shift,
        recip,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalise_hand_worked() {
        assert_eq!(normalise(1), (11, 1 << 11));
        assert_eq!(normalise(0xfff), (0, 0xfff));
        assert_eq!(normalise(0x1000), (-1, 0x800));
        assert_eq!(normalise(0x3fff), (-2, 0xfff));
        assert_eq!(reciprocal(1 << 11), 1 << 12);
        assert_eq!(reciprocal(0xfff), 2048);
    }

    #[test]
    fn reciprocal_is_close_to_exact() {
        for den in [
            1u64,
            7,
            2401,
            65535,
            65536,
            1 << 20,
            39_000_000,
            123_456_789,
        ] {
            let (s, m) = normalise(den);
            let approx = reciprocal(m) as f64 * 2f64.powi(s) / 2f64.powi(RECIP_SHIFT as i32);
            let rel = (approx * den as f64 - 1.0).abs();
            assert!(rel < 2.0 / 2048.0, "den={den} rel={rel}");
        }
    }

    #[test]
    fn flat_guidance_has_eps_only_denominator() {
        let i = Frame::new(9, 9, 100u8);
        let g = guidance_stats(&i, 1, 3);
        // varN = 0, den = 3 * 81 = 243: bit length 8, s = 4, m = 243 << 4
        assert_eq!(g.shift[40], 4);
        assert_eq!(g.recip[40], reciprocal(243 << 4));
        assert_eq!(g.si[40], 900);
        assert_eq!(g.ni[40], 900);
    }

    #[test]
    fn non_square_window_area_and_sums() {
        // 15x5 window on a flat frame: N = 75, den = 2 * 75^2 = 11250 (14 bits).
        let i = Frame::new(20, 8, 10u8);
        let g = guidance_stats(&i, Window::new(7, 2), 2);
        assert_eq!(g.n, 75);
        assert_eq!(g.win, Window::new(7, 2));
        assert!(g.si.iter().all(|&s| s == 750));
        assert!(g.ni.iter().all(|&v| v == 750));
        assert_eq!(g.shift[0], -2);
        assert_eq!(g.recip[0], reciprocal(11250 >> 2));
        // A horizontal edge: the short (5-row) window sees it from 2 rows
        // away, not from 7.
        let e = Frame::from_fn(30, 20, |_, y| if y < 10 { 0 } else { 100 });
        let g = guidance_stats(&e, Window::new(7, 2), 1);
        assert_eq!(g.si[7 * 30 + 15], 0);
        assert_eq!(g.si[8 * 30 + 15], 15 * 100);
    }
}
