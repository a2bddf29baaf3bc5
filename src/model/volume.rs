//! Stages 3-5 for every disparity at once: CVC -> GIFU -> WTA with the
//! disparity as the inner, contiguous axis.
//!
//! The arithmetic is exactly that of [`cost`](super::cost),
//! [`gifu`](super::gifu) and [`wta`](super::wta) (the hardware's blocks);
//! only the order of the loops differs. The slice-at-a-time chain those
//! modules describe, [`filter_and_select_by_slice`], stays as the reference
//! this module is tested against.
//!
//! Why this order: per pixel, the guidance terms (SI, the shift, the
//! reciprocal, N*I) are the same for every disparity, so one pixel's
//! `dmax` lanes run the same shifts and multiplies by the same operands:
//! straight vector code. The frame is cut into column strips (each with the
//! 2 rx columns either side that its two box filters need), so one strip's
//! line buffers stay in the core's cache; strips run on all cores.
//!
//! Lane order: lane j of a left-referenced volume holds d = L-1-j (so lane
//! j of pixel x matches the other view at x - (L-1) + j, increasing in j,
//! and its diagonal target x - d is contiguous too); a right-referenced one
//! holds d = j (matching x + j). L is dmax rounded up to 16; the padding
//! lanes compute a valid cost and are masked out of the WTA.
//!
//! Values are carried in `i32` lanes whenever [`lanes_fit_i32`] proves every
//! intermediate fits (the presets do), else in `i64`. What is stored per
//! column (the p column sums, the a and b rows and their column sums) and the
//! window sum of p go in `i16` lanes when [`storage_fits_i16`] proves they fit
//! (the presets do): half the memory traffic and half the vector registers
//! of the widest arrays. Host types only: the values are identical.

// The lane loops index several fixed-size arrays by the same lane j: that
// is the form the vectoriser turns into one instruction per array.
#![allow(clippy::needless_range_loop)]

use super::boxfilter::{BoxSample, Window};
use super::cost::{cost_row, CostParams, ViewSamples};
use super::gifu::{b_sum_fits_i32, q_shift, GifFormat, GifuStream, C_BITS, Q_BITS};
use super::guidance::{GuidanceStats, RECIP_SHIFT};
use super::wta::Wta;
use crate::config::CoreConfig;
use rayon::prelude::*;
use std::ops::{Add, Mul, Shl, Shr, Sub};

/// A WTA entry packed as `(q << 8) + d`: the minimum is the smallest q and,
/// among equal q, the smallest d (the comparator tree's tie rule).
type Key = i32;
/// No candidate offered (the diagonal beyond the frame).
const NO_KEY: Key = Key::MAX;

/// The host type of the volume's lanes.
pub trait Lane:
    Copy
    + Default
    + Ord
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Shl<u32, Output = Self>
    + Shr<u32, Output = Self>
{
    const MIN: Self;
    const MAX: Self;
    /// Narrowing from i64; callers guarantee the range.
    fn of(v: i64) -> Self;
    fn of_u8(v: u8) -> Self;
    fn key(self) -> Key;
}

/// i32 and i16 lanes: WTA keys are their values.
macro_rules! narrow_lane {
    ($t:ty) => {
        impl Lane for $t {
            const MIN: Self = <$t>::MIN;
            const MAX: Self = <$t>::MAX;
            #[inline(always)]
            fn of(v: i64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn of_u8(v: u8) -> Self {
                v as $t
            }
            #[inline(always)]
            fn key(self) -> Key {
                self as Key
            }
        }
    };
}
narrow_lane!(i32);
narrow_lane!(i16);

/// The host type of the stored lanes, S, beside the arithmetic's T: S is T
/// itself, or i16 under an i32 T when [`storage_fits_i16`] holds.
pub trait Store<T: Lane>: Lane {
    fn widen(self) -> T;
    /// Narrowing from T; callers guarantee the range.
    fn narrow(v: T) -> Self;
}

impl Store<i32> for i16 {
    #[inline(always)]
    fn widen(self) -> i32 {
        self as i32
    }
    #[inline(always)]
    fn narrow(v: i32) -> Self {
        v as i16
    }
}

impl<T: Lane> Store<T> for T {
    #[inline(always)]
    fn widen(self) -> T {
        self
    }
    #[inline(always)]
    fn narrow(v: T) -> Self {
        v
    }
}

impl Lane for i64 {
    const MIN: Self = i64::MIN;
    const MAX: Self = i64::MAX;
    #[inline(always)]
    fn of(v: i64) -> Self {
        v
    }
    #[inline(always)]
    fn of_u8(v: u8) -> Self {
        v as i64
    }
    #[inline(always)]
    fn key(self) -> Key {
        self.min(NO_KEY as i64) as Key
    }
}

/// Does every value of the chain fit an i32 lane, with a factor 2 to spare
/// for the running sums' partial results? Bounds: |covN| <= N^2 255 Cmax,
/// |a| <= 2^(A-1), |2N b| <= Sp_max 2^FA + a_max SI_max,
/// |Sa NI| <= N^2 255 a_max, |Sb| <= N 2^(B-1).
pub fn lanes_fit_i32(n: i64, cost_max: i64, fmt: GifFormat) -> bool {
    let lim = 1i128 << 30;
    let (n, cmax) = (n as i128, cost_max as i128);
    let a_max = 1i128 << (fmt.a_bits - 1);
    let b_max = 1i128 << (fmt.b_bits - 1);
    let (sp, si) = (n * cmax, n * 255);
    let bounds = [
        n * n * 255 * cmax,
        (sp << fmt.fa) + a_max * si,
        n * n * 255 * a_max + n * b_max,
        n * 255 * cmax,
    ];
    bounds.iter().all(|&b| b < lim)
}

/// [`lanes_fit_i32`] for a config's window, cost range and formats.
pub fn config_fits_i32(cfg: &CoreConfig) -> bool {
    lanes_fit_i32(
        cfg.window_area() as i64,
        cfg.cost_max() as i64,
        GifFormat::from_config(cfg),
    )
}

/// Do the stored lanes fit i16, partial results included? A running sum
/// adds the entering value before it subtracts the leaving one, so each
/// bound has one term to spare: the p column sum and the window sum of p,
/// |(N + rows) Cmax|, and the stored a and b and their column sums,
/// (rows + 1) 2^(bits-1), with `rows` the window's height.
pub fn storage_fits_i16(n: i64, rows: i64, cost_max: i64, fmt: GifFormat) -> bool {
    let lim = 1i64 << 15;
    let stored = |bits: u32| bits <= 16 && (rows + 1) << (bits - 1) <= lim;
    (n + rows) * cost_max < lim && stored(fmt.a_bits) && stored(fmt.b_bits)
}

/// [`storage_fits_i16`] for a config (the i16 store sits under i32 lanes).
pub fn config_fits_i16(cfg: &CoreConfig) -> bool {
    config_fits_i32(cfg)
        && storage_fits_i16(
            cfg.window_area() as i64,
            (2 * cfg.window().ry + 1) as i64,
            cfg.cost_max() as i64,
            GifFormat::from_config(cfg),
        )
}

/// Filter the cost volume and run the WTA on it: the CVC -> GIFU -> WTA
/// chain for d in 0..dmax. Returns the winners at the same position and, if
/// `diagonal`, also along the diagonal q(x + d, d) (the shifted right map).
pub fn filter_and_select(
    cfg: &CoreConfig,
    refv: &ViewSamples,
    other: &ViewSamples,
    stats: &GuidanceStats,
    right_referenced: bool,
    dmax: usize,
    diagonal: bool,
) -> (Wta, Option<Wta>) {
    let strip = default_strip_width(stats.w, rayon::current_num_threads());
    filter_and_select_in_strips(
        cfg,
        refv,
        other,
        stats,
        right_referenced,
        dmax,
        diagonal,
        strip,
        simd_level(),
    )
}

/// Strip width: a multiple of the thread count of strips of about 192 columns
/// (the halo costs 4 rx columns a strip; one strip's buffers fit the cache).
pub fn default_strip_width(w: usize, threads: usize) -> usize {
    let threads = threads.max(1);
    let strips = (w / 192).max(1).div_ceil(threads) * threads;
    w.div_ceil(strips).max(1)
}

/// As [`filter_and_select`] with a given strip width and vector unit (any
/// width and any unit up to [`cpu_simd`] give the same result; the tests
/// check that).
#[allow(clippy::too_many_arguments)]
pub fn filter_and_select_in_strips(
    cfg: &CoreConfig,
    refv: &ViewSamples,
    other: &ViewSamples,
    stats: &GuidanceStats,
    right_referenced: bool,
    dmax: usize,
    diagonal: bool,
    strip: usize,
    simd: Simd,
) -> (Wta, Option<Wta>) {
    assert!((1..=256).contains(&dmax), "dmax {dmax} outside 1..=256");
    assert!(
        !(diagonal && right_referenced),
        "the diagonal is taken on a left-referenced volume"
    );
    assert_eq!(stats.win, cfg.window(), "GIFU and guidance windows differ");
    let fmt = GifFormat::from_config(cfg);
    let mut job = Job::new(
        cfg,
        refv,
        other,
        stats,
        right_referenced,
        dmax,
        diagonal,
        fmt,
    );
    job.simd = simd.min(cpu_simd());
    if config_fits_i16(cfg) {
        job.run::<i32, i16>(strip)
    } else if config_fits_i32(cfg) {
        job.run::<i32, i32>(strip)
    } else {
        job.run::<i64, i64>(strip)
    }
}

/// The other view's samples, one padded row per frame row: entry `x + j` is
/// lane j's match for pixel x (see the module doc), `valid` says whether
/// that match is inside the frame.
struct OtherRows {
    /// Padded row length, w + L - 1.
    wp: usize,
    r: Vec<u8>,
    g: Vec<u8>,
    b: Vec<u8>,
    grad: Vec<i16>,
    /// 0xff where valid, 0 elsewhere.
    valid: Vec<u8>,
}

impl OtherRows {
    fn new(other: &ViewSamples, lanes: usize, right_referenced: bool) -> Self {
        let (w, h) = (other.rgb.w, other.rgb.h);
        let wp = w + lanes - 1;
        // Padded index i holds other column i - lead.
        let lead = if right_referenced { 0 } else { lanes - 1 };
        let valid: Vec<u8> = (0..wp)
            .map(|i| if i >= lead && i - lead < w { 0xff } else { 0 })
            .collect();
        let mut rows = OtherRows {
            wp,
            r: vec![0; wp * h],
            g: vec![0; wp * h],
            b: vec![0; wp * h],
            grad: vec![0; wp * h],
            valid,
        };
        rows.r
            .par_chunks_mut(wp)
            .zip(rows.g.par_chunks_mut(wp))
            .zip(rows.b.par_chunks_mut(wp))
            .zip(rows.grad.par_chunks_mut(wp))
            .enumerate()
            .for_each(|(y, (((r, g), b), gr))| {
                let (rgb, grad) = (other.rgb.row(y), other.grad.row(y));
                for x in 0..w {
                    [r[lead + x], g[lead + x], b[lead + x]] = rgb[x];
                    gr[lead + x] = grad[x];
                }
            });
        rows
    }
}

struct Job<'a> {
    params: CostParams,
    refv: &'a ViewSamples<'a>,
    other: OtherRows,
    stats: &'a GuidanceStats,
    win: Window,
    fmt: GifFormat,
    w: usize,
    h: usize,
    /// Lanes L (dmax rounded up to a multiple of the group).
    lanes: usize,
    /// Lanes per group: 16, 32 or 64.
    group: usize,
    /// d of each lane, and the key mask: MIN on a real lane, MAX on padding.
    lane_d: Vec<i64>,
    lane_mask: Vec<i64>,
    diagonal: bool,
    /// The vector unit the strips are compiled for.
    simd: Simd,
}

/// What one strip of output columns [x0, x1) gives: the left-map keys
/// (h rows of x1 - x0) and, on the diagonal, the keys of right pixels
/// x0 - (L-1) .. x1 (h rows of x1 - x0 + L - 1).
struct StripOut {
    x0: usize,
    x1: usize,
    same: Vec<Key>,
    diag: Vec<Key>,
}

impl<'a> Job<'a> {
    #[allow(clippy::too_many_arguments)]
    fn new(
        cfg: &CoreConfig,
        refv: &'a ViewSamples<'a>,
        other: &ViewSamples,
        stats: &'a GuidanceStats,
        right_referenced: bool,
        dmax: usize,
        diagonal: bool,
        fmt: GifFormat,
    ) -> Self {
        // One group of lanes is one fixed-size array (registers); wider
        // volumes take several groups of 64.
        let group = match dmax {
            0..=16 => 16,
            17..=32 => 32,
            _ => 64,
        };
        let lanes = dmax.div_ceil(group) * group;
        let lane_d: Vec<i64> = (0..lanes)
            .map(|j| {
                if right_referenced {
                    j as i64
                } else {
                    (lanes - 1 - j) as i64
                }
            })
            .collect();
        let lane_mask = lane_d
            .iter()
            .map(|&d| if d < dmax as i64 { i64::MIN } else { i64::MAX })
            .collect();
        Job {
            params: CostParams::from_config(cfg),
            refv,
            other: OtherRows::new(other, lanes, right_referenced),
            stats,
            win: cfg.window(),
            fmt,
            w: stats.w,
            h: stats.h,
            lanes,
            group,
            lane_d,
            lane_mask,
            diagonal,
            simd: simd_level(),
        }
    }

    fn run<T: Lane, S: Store<T>>(&self, strip: usize) -> (Wta, Option<Wta>) {
        let (w, h, l) = (self.w, self.h, self.lanes);
        let strip = strip.max(1);
        let outs: Vec<StripOut> = (0..w.div_ceil(strip))
            .into_par_iter()
            .map(|s| {
                let (x0, x1) = (s * strip, ((s + 1) * strip).min(w));
                match self.group {
                    16 => self.strip_dispatch::<T, S, 16>(x0, x1),
                    32 => self.strip_dispatch::<T, S, 32>(x0, x1),
                    _ => self.strip_dispatch::<T, S, 64>(x0, x1),
                }
            })
            .collect();
        // Rows in parallel: each takes its part of every strip.
        let mut same = vec![NO_KEY; w * h];
        same.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            for o in &outs {
                let sw = o.x1 - o.x0;
                row[o.x0..o.x1].copy_from_slice(&o.same[y * sw..(y + 1) * sw]);
            }
        });
        let mut diag = vec![NO_KEY; if self.diagonal { w * h } else { 0 }];
        diag.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
            for o in &outs {
                let dw = o.x1 - o.x0 + l - 1;
                // Local k is right pixel x0 - (L-1) + k; the strips overlap.
                for (k, &key) in o.diag[y * dw..(y + 1) * dw].iter().enumerate() {
                    if let Some(xr) = (o.x0 + k).checked_sub(l - 1) {
                        row[xr] = row[xr].min(key);
                    }
                }
            }
        });
        let unpack = |keys: Vec<Key>| {
            let (best_q, best_d) = keys
                .par_iter()
                .map(|&k| {
                    if k == NO_KEY {
                        (i16::MAX, 0)
                    } else {
                        ((k >> 8) as i16, (k & 0xff) as u8)
                    }
                })
                .unzip();
            Wta { w, best_q, best_d }
        };
        let d = self.diagonal.then(|| unpack(diag));
        (unpack(same), d)
    }

    /// One strip, compiled for the widest vector unit this CPU has.
    fn strip_dispatch<T: Lane, S: Store<T>, const G: usize>(
        &self,
        x0: usize,
        x1: usize,
    ) -> StripOut {
        #[cfg(target_arch = "x86_64")]
        {
            let simd = self.simd;
            if simd >= Simd::Avx512 {
                // SAFETY: the CPU has the features the function is compiled for.
                return unsafe { self.strip_avx512::<T, S, G>(x0, x1) };
            }
            if simd >= Simd::Avx2 {
                // SAFETY: as above.
                return unsafe { self.strip_avx2::<T, S, G>(x0, x1) };
            }
        }
        self.strip::<T, S, G>(x0, x1)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512bw,avx512vl,avx512dq,avx2,bmi2")]
    unsafe fn strip_avx512<T: Lane, S: Store<T>, const G: usize>(
        &self,
        x0: usize,
        x1: usize,
    ) -> StripOut {
        self.strip::<T, S, G>(x0, x1)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,bmi2")]
    unsafe fn strip_avx2<T: Lane, S: Store<T>, const G: usize>(
        &self,
        x0: usize,
        x1: usize,
    ) -> StripOut {
        self.strip::<T, S, G>(x0, x1)
    }

    /// Output columns [x0, x1), every row, every disparity: one 16-lane
    /// chunk of disparities after the other, each with the line buffers the
    /// strip owns, merged into one strip output by the WTA's min.
    #[inline(always)]
    fn strip<T: Lane, S: Store<T>, const G: usize>(&self, x0: usize, x1: usize) -> StripOut {
        let (w, h, l) = (self.w, self.h, self.lanes);
        let Window { rx, ry } = self.win;
        let (c0, c1) = (x0.saturating_sub(2 * rx), (x1 + 2 * rx).min(w));
        let (a0, a1) = (x0.saturating_sub(rx), (x1 + rx).min(w));
        let ring = 2 * ry + 2;
        let sw = x1 - x0;
        let mut bufs = StripBufs::<T, S, G> {
            p_ring: vec![[0u8; G]; ring * (c1 - c0)],
            col_p: vec![[S::default(); G]; c1 - c0],
            col_ip: vec![[T::default(); G]; c1 - c0],
            a_ring: vec![[S::default(); G]; ring * (a1 - a0)],
            b_ring: vec![[S::default(); G]; ring * (a1 - a0)],
            col_a: vec![[S::default(); G]; a1 - a0],
            col_b: vec![[S::default(); G]; a1 - a0],
        };
        let mut out = StripOut {
            x0,
            x1,
            same: vec![NO_KEY; h * sw],
            diag: vec![NO_KEY; if self.diagonal { h * (sw + l - 1) } else { 0 }],
        };
        let geo = StripGeometry {
            x0,
            x1,
            c0,
            c1,
            a0,
            a1,
            ring,
        };
        for chunk in 0..l / G {
            self.chunk::<T, S, G>(&geo, chunk * G, &mut bufs, &mut out);
        }
        out
    }

    /// Lanes [j0, j0 + 16) of one strip, all rows.
    #[inline(always)]
    fn chunk<T: Lane, S: Store<T>, const G: usize>(
        &self,
        g: &StripGeometry,
        j0: usize,
        b: &mut StripBufs<T, S, G>,
        out: &mut StripOut,
    ) {
        let (w, h, l) = (self.w, self.h, self.lanes);
        let Window { rx, ry } = self.win;
        let st = self.stats;
        let (nc, na, ring) = (g.c1 - g.c0, g.a1 - g.a0, g.ring);
        let sw = g.x1 - g.x0;
        let dw = sw + l - 1;
        let lane_d: [T; G] = std::array::from_fn(|j| T::of(self.lane_d[j0 + j]));
        let lane_mask: [T; G] = std::array::from_fn(|j| {
            if self.lane_mask[j0 + j] < 0 {
                T::MIN
            } else {
                T::MAX
            }
        });
        let sq = q_shift(st.n, self.fmt.b_shift);
        let bsh = self.fmt.b_scale();
        let clamp_row = |y: isize| y.clamp(0, h as isize - 1) as usize;
        let mut costed = 0; // cost rows computed so far
        let mut next_out = 0; // next second-pass row
        for yy in 0..h {
            let enter = (yy + ry).min(h - 1);
            while costed <= enter {
                let slot = &mut b.p_ring[(costed % ring) * nc..][..nc];
                self.cost_row::<G>(costed, g.c0, g.c1, j0, slot);
                costed += 1;
            }
            // First pass: column sums of p and I p (one row in, one out),
            // fused with the running row sums, then a and 2N b.
            let leave = clamp_row(yy as isize - ry as isize - 1);
            let rows = if yy == 0 {
                b.col_p.fill([S::default(); G]);
                b.col_ip.fill([T::default(); G]);
                for k in -(ry as isize)..=(ry as isize) {
                    let r = clamp_row(k);
                    let (pr, ir) = (&b.p_ring[(r % ring) * nc..][..nc], &st.i[r * w + g.c0..]);
                    for c in 0..nc {
                        let i = T::of_u8(ir[c]);
                        for j in 0..G {
                            let v = pr[c][j];
                            b.col_p[c][j] = b.col_p[c][j] + S::of_u8(v);
                            b.col_ip[c][j] = b.col_ip[c][j] + T::of_u8(v) * i;
                        }
                    }
                }
                None
            } else {
                Some((enter, leave))
            };
            let a_slot = (yy % ring) * na;
            let k0 = yy * w;
            let mut first = FirstPass {
                p_ring: &b.p_ring,
                i: &st.i,
                col_p: &mut b.col_p,
                col_ip: &mut b.col_ip,
                rows: rows.map(|(e, g2)| ((e % ring) * nc, (g2 % ring) * nc, e * w, g2 * w)),
                c0: g.c0,
            };
            let (mut sp, mut sip) = ([S::default(); G], [T::default(); G]);
            // Columns of the first window (and every column before it).
            let first_right = (g.a0 + rx).min(w - 1);
            for c in g.c0..=first_right {
                first.update(c);
            }
            for k in -(rx as isize)..=(rx as isize) {
                let c = clamp_col(g.a0 as isize + k, w) - g.c0;
                add_lanes(&mut sp, &first.col_p[c]);
                add_lanes(&mut sip, &first.col_ip[c]);
            }
            let guide = k0 + g.a0..k0 + g.a1;
            let (si, shift, recip) = (
                &st.si[guide.clone()],
                &st.shift[guide.clone()],
                &st.recip[guide],
            );
            let a_row = &mut b.a_ring[a_slot..a_slot + na];
            let b_row = &mut b.b_ring[a_slot..a_slot + na];
            for (i, x) in (g.a0..g.a1).enumerate() {
                if x > g.a0 {
                    let e = clamp_col((x + rx) as isize, w);
                    let (pe, ipe) = if x + rx < w {
                        first.update(e)
                    } else {
                        first.column(e)
                    };
                    let gl = clamp_col(x as isize - rx as isize - 1, w) - g.c0;
                    add_sub_lanes(&mut sp, &pe, &first.col_p[gl]);
                    add_sub_lanes(&mut sip, &ipe, &first.col_ip[gl]);
                }
                let (a, bs) = coefficients::<T, S, G>(
                    &sp,
                    &sip,
                    st.n,
                    si[i] as i64,
                    shift[i] as i32,
                    recip[i] as i64,
                    self.fmt,
                );
                a_row[i] = a;
                b_row[i] = bs;
            }
            // Second pass for every row whose window is now complete.
            while next_out < h && (next_out + ry).min(h - 1) <= yy {
                let y2 = next_out;
                let rows = if y2 == 0 {
                    b.col_a.fill([S::default(); G]);
                    b.col_b.fill([S::default(); G]);
                    for k in -(ry as isize)..=(ry as isize) {
                        let s = (clamp_row(k) % ring) * na;
                        for c in 0..na {
                            add_lanes(&mut b.col_a[c], &b.a_ring[s + c]);
                            add_lanes(&mut b.col_b[c], &b.b_ring[s + c]);
                        }
                    }
                    None
                } else {
                    let e = clamp_row(y2 as isize + ry as isize);
                    let g2 = clamp_row(y2 as isize - ry as isize - 1);
                    Some(((e % ring) * na, (g2 % ring) * na))
                };
                let mut second = SecondPass {
                    a_ring: &b.a_ring,
                    b_ring: &b.b_ring,
                    col_a: &mut b.col_a,
                    col_b: &mut b.col_b,
                    rows,
                    a0: g.a0,
                };
                let (mut sa, mut sb) = ([T::default(); G], [T::default(); G]);
                let first_right = (g.x0 + rx).min(w - 1);
                for c in g.a0..=first_right {
                    second.update(c);
                }
                for k in -(rx as isize)..=(rx as isize) {
                    let c = clamp_col(g.x0 as isize + k, w) - g.a0;
                    add_lanes(&mut sa, &second.col_a[c]);
                    add_lanes(&mut sb, &second.col_b[c]);
                }
                let same = &mut out.same[y2 * sw..][..sw];
                for x in g.x0..g.x1 {
                    if x > g.x0 {
                        let e = clamp_col((x + rx) as isize, w);
                        let (ae, be) = if x + rx < w {
                            second.update(e)
                        } else {
                            second.column(e)
                        };
                        let gl = clamp_col(x as isize - rx as isize - 1, w) - g.a0;
                        add_sub_lanes(&mut sa, &ae, &second.col_a[gl]);
                        add_sub_lanes(&mut sb, &be, &second.col_b[gl]);
                    }
                    let ni = T::of(st.ni[y2 * w + x] as i64);
                    let key = output_keys(&sa, &sb, ni, bsh, sq, &lane_d, &lane_mask);
                    let lx = x - g.x0;
                    let best = key.iter().copied().fold(T::MAX, T::min).key();
                    same[lx] = same[lx].min(best);
                    if self.diagonal {
                        // Lane J of pixel x offers right pixel x - (L-1) + J.
                        let t: &mut [Key; G] = (&mut out.diag[y2 * dw + lx + j0..][..G])
                            .try_into()
                            .expect("16 lanes");
                        let mut v = *t;
                        for j in 0..G {
                            v[j] = v[j].min(key[j].key());
                        }
                        *t = v;
                    }
                }
                next_out += 1;
            }
        }
    }

    /// Cost row y for columns [c0, c1), lanes [j0, j0 + G), into `out`.
    /// In u8 lanes: the channel sum saturates at 255, which leaves
    /// min(M, 3 Tc) unchanged because 3 Tc <= cost_max <= 255, and both
    /// shifted terms and their sum stay within cost_max (config validation).
    #[inline(always)]
    fn cost_row<const G: usize>(
        &self,
        y: usize,
        c0: usize,
        c1: usize,
        j0: usize,
        out: &mut [[u8; G]],
    ) {
        let p = &self.params;
        let o = &self.other;
        let base = y * o.wp + j0;
        let (rgb, grad) = (self.refv.rgb.row(y), self.refv.grad.row(y));
        let (ct, gt) = (p.color_trunc as u8, p.grad_trunc as u16);
        let (cs, gs) = (p.color_shift, p.grad_shift);
        for x in c0..c1 {
            let [lr, lg, lb] = rgb[x];
            let gl = grad[x];
            let s = base + x;
            let or: &[u8; G] = o.r[s..s + G].try_into().expect("G lanes");
            let og: &[u8; G] = o.g[s..s + G].try_into().expect("G lanes");
            let ob: &[u8; G] = o.b[s..s + G].try_into().expect("G lanes");
            let ogr: &[i16; G] = o.grad[s..s + G].try_into().expect("G lanes");
            let ov: &[u8; G] = o.valid[x + j0..x + j0 + G].try_into().expect("G lanes");
            let mut dst = [0u8; G];
            // max - min, not u8::abs_diff: that one widens to 32-bit lanes.
            let ad = |a: u8, b: u8| a.max(b) - a.min(b);
            for j in 0..G {
                let m = ad(lr, or[j])
                    .saturating_add(ad(lg, og[j]))
                    .saturating_add(ad(lb, ob[j]))
                    .min(ct);
                let g = gl.abs_diff(ogr[j]).min(gt) as u8;
                let c = (m << cs).wrapping_add(g << gs);
                // valid is 0xff or 0: cost where valid, cost_max elsewhere.
                dst[j] = (c & ov[j]) | (p.cost_max & !ov[j]);
            }
            out[x - c0] = dst;
        }
    }
}

/// The vector unit the volume is compiled for at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Simd {
    Scalar,
    Avx2,
    Avx512,
}

/// The widest vector unit this CPU has, or what `DWT_STEREO_SIMD`
/// (`scalar`, `avx2`, `avx512`) asks for (benchmarks compare them); the
/// result is the same on every one.
pub fn simd_level() -> Simd {
    static LEVEL: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let asked = match std::env::var("DWT_STEREO_SIMD").as_deref() {
            Ok("scalar") => Simd::Scalar,
            Ok("avx2") => Simd::Avx2,
            _ => Simd::Avx512,
        };
        cpu_simd().min(asked)
    })
}

/// The widest vector unit this CPU has.
pub fn cpu_simd() -> Simd {
    static LEVEL: std::sync::OnceLock<Simd> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        let best = if std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx512dq")
        {
            Simd::Avx512
        } else if std::arch::is_x86_feature_detected!("avx2") {
            Simd::Avx2
        } else {
            Simd::Scalar
        };
        #[cfg(not(target_arch = "x86_64"))]
        let best = Simd::Scalar;
        best
    })
}

/// Column ranges of one strip: output [x0, x1), a and b [a0, a1), cost
/// [c0, c1), and the line buffers' ring length.
struct StripGeometry {
    x0: usize,
    x1: usize,
    c0: usize,
    c1: usize,
    a0: usize,
    a1: usize,
    ring: usize,
}

/// One strip's line buffers and column sums (one chunk's lanes): stored
/// lanes S, the I p column sums in T.
struct StripBufs<T, S, const G: usize> {
    p_ring: Vec<[u8; G]>,
    col_p: Vec<[S; G]>,
    col_ip: Vec<[T; G]>,
    a_ring: Vec<[S; G]>,
    b_ring: Vec<[S; G]>,
    col_a: Vec<[S; G]>,
    col_b: Vec<[S; G]>,
}

/// The first pass's vertical step for one row: `rows` is None on row 0
/// (its column sums are already complete), else the entering and leaving
/// p rows (ring offsets) and their I rows (frame offsets).
struct FirstPass<'a, T, S, const G: usize> {
    p_ring: &'a [[u8; G]],
    i: &'a [u8],
    col_p: &'a mut [[S; G]],
    col_ip: &'a mut [[T; G]],
    rows: Option<(usize, usize, usize, usize)>,
    c0: usize,
}

impl<T: Lane, S: Store<T>, const G: usize> FirstPass<'_, T, S, G> {
    /// Column c's (frame column) sums as they are.
    #[inline(always)]
    fn column(&self, c: usize) -> ([S; G], [T; G]) {
        (self.col_p[c - self.c0], self.col_ip[c - self.c0])
    }

    /// Bring column c (frame column) up to this row; returns its sums.
    /// The caller adds the returned values, not a reload of what was just
    /// stored: the vectoriser stores in halves, and a full-width load of
    /// them would stall on store forwarding.
    #[inline(always)]
    fn update(&mut self, c: usize) -> ([S; G], [T; G]) {
        let Some((pe, pl, ie, il)) = self.rows else {
            return self.column(c);
        };
        let k = c - self.c0;
        let (e, g) = (&self.p_ring[pe + k], &self.p_ring[pl + k]);
        let (ie, il) = (T::of_u8(self.i[ie + c]), T::of_u8(self.i[il + c]));
        // Values, not references, so that the lanes are one vector each.
        let (e, g) = (*e, *g);
        let (mut cp, mut cip) = (self.col_p[k], self.col_ip[k]);
        for j in 0..G {
            cp[j] = cp[j] + S::of_u8(e[j]) - S::of_u8(g[j]);
            let (e, g) = (T::of_u8(e[j]), T::of_u8(g[j]));
            cip[j] = cip[j] + e * ie - g * il;
        }
        self.col_p[k] = cp;
        self.col_ip[k] = cip;
        (cp, cip)
    }
}

/// The second pass's vertical step (see [`FirstPass`]): a and b rows.
struct SecondPass<'a, S, const G: usize> {
    a_ring: &'a [[S; G]],
    b_ring: &'a [[S; G]],
    col_a: &'a mut [[S; G]],
    col_b: &'a mut [[S; G]],
    rows: Option<(usize, usize)>,
    a0: usize,
}

impl<S: Lane, const G: usize> SecondPass<'_, S, G> {
    /// As [`FirstPass::column`].
    #[inline(always)]
    fn column(&self, c: usize) -> ([S; G], [S; G]) {
        (self.col_a[c - self.a0], self.col_b[c - self.a0])
    }

    /// As [`FirstPass::update`].
    #[inline(always)]
    fn update(&mut self, c: usize) -> ([S; G], [S; G]) {
        let Some((e, g)) = self.rows else {
            return self.column(c);
        };
        let k = c - self.a0;
        let (mut ca, mut cb) = (self.col_a[k], self.col_b[k]);
        add_sub_lanes(&mut ca, &self.a_ring[e + k], &self.a_ring[g + k]);
        add_sub_lanes(&mut cb, &self.b_ring[e + k], &self.b_ring[g + k]);
        self.col_a[k] = ca;
        self.col_b[k] = cb;
        (ca, cb)
    }
}

#[inline(always)]
fn clamp_col(x: isize, w: usize) -> usize {
    x.clamp(0, w as isize - 1) as usize
}

/// Lane-wise `acc += v`, v in the sum's own type or a stored (narrower)
/// one.
#[inline(always)]
fn add_lanes<T: Lane, S: Store<T>, const G: usize>(acc: &mut [T; G], v: &[S; G]) {
    for j in 0..G {
        acc[j] = acc[j] + v[j].widen();
    }
}

/// Lane-wise `acc += add - sub` (a running sum's step), as [`add_lanes`].
#[inline(always)]
fn add_sub_lanes<T: Lane, S: Store<T>, const G: usize>(
    acc: &mut [T; G],
    add: &[S; G],
    sub: &[S; G],
) {
    for j in 0..G {
        acc[j] = acc[j] + add[j].widen() - sub[j].widen();
    }
}

/// a and 2N b for one pixel's lanes (the arithmetic of `gifu`'s
/// coefficients_row). The saturating shift of covN is done without a wide
/// intermediate: for s >= 0, sat18(cov << s) = min(clamp(cov, lo, hi + 1) << s,
/// c_max) with lo = c_min >> s, hi = c_max >> s.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn coefficients<T: Lane, S: Store<T>, const G: usize>(
    sp: &[S; G],
    sip: &[T; G],
    n: i64,
    si: i64,
    sh: i32,
    recip: i64,
    fmt: GifFormat,
) -> ([S; G], [S; G]) {
    let c_max = (1i64 << (C_BITS - 1)) - 1;
    let c_min = -c_max - 1;
    let (nt, sit, rt) = (T::of(n), T::of(si), T::of(recip));
    let rs = RECIP_SHIFT - fmt.fa;
    let bsh = fmt.b_scale();
    let fa = fmt.fa;
    let (amin, amax) = (
        T::of(-(1i64 << (fmt.a_bits - 1))),
        T::of((1i64 << (fmt.a_bits - 1)) - 1),
    );
    let (bmin, bmax) = (
        T::of(-(1i64 << (fmt.b_bits - 1))),
        T::of((1i64 << (fmt.b_bits - 1)) - 1),
    );
    let (mut a_out, mut b_out) = ([S::default(); G], [S::default(); G]);
    let mut finish = |j: usize, c: T| {
        let a = ((c * rt) >> rs).clamp(amin, amax);
        a_out[j] = S::narrow(a);
        b_out[j] = S::narrow((((sp[j].widen() << fa) - a * sit) >> bsh).clamp(bmin, bmax));
    };
    if sh >= 0 {
        let s = sh as u32;
        let (lo, hi1, cmax) = (T::of(c_min >> s), T::of((c_max >> s) + 1), T::of(c_max));
        for j in 0..G {
            let cov = nt * sip[j] - sit * sp[j].widen();
            finish(j, (cov.clamp(lo, hi1) << s).min(cmax));
        }
    } else {
        let s = (-sh) as u32;
        let (cmin, cmax) = (T::of(c_min), T::of(c_max));
        for j in 0..G {
            let cov = nt * sip[j] - sit * sp[j].widen();
            finish(j, (cov >> s).clamp(cmin, cmax));
        }
    }
    (a_out, b_out)
}

/// qw for one pixel's lanes (`gifu`'s output_row), packed as WTA keys.
#[inline(always)]
fn output_keys<T: Lane, const G: usize>(
    sa: &[T; G],
    sb: &[T; G],
    ni: T,
    bsh: u32,
    sq: u32,
    lane_d: &[T; G],
    lane_mask: &[T; G],
) -> [T; G] {
    let qmax = T::of((1i64 << (Q_BITS - 1)) - 1);
    let qmin = T::of(-(1i64 << (Q_BITS - 1)));
    std::array::from_fn(|j| {
        let v = ((sa[j] * ni) >> bsh) + sb[j];
        let q = (v >> sq).clamp(qmin, qmax);
        ((q << 8) + lane_d[j]).max(lane_mask[j])
    })
}

/// The reference: one disparity slice at a time through the streaming
/// [`GifuStream`] and the [`Wta`] scan, the hardware's block order.
/// Disparities run in contiguous blocks on all cores, merged in increasing d
/// (the tree's tie rule).
pub fn filter_and_select_by_slice(
    cfg: &CoreConfig,
    refv: &ViewSamples,
    other: &ViewSamples,
    stats: &GuidanceStats,
    right_referenced: bool,
    dmax: usize,
    diagonal: bool,
) -> (Wta, Option<Wta>) {
    let job = SliceJob {
        cfg,
        params: CostParams::from_config(cfg),
        refv,
        other,
        stats,
        right_referenced,
        dmax,
        diagonal,
    };
    if b_sum_fits_i32(cfg.window_area() as i64, cfg.cost_max() as i64) {
        job.run::<i32>()
    } else {
        job.run::<i64>()
    }
}

struct SliceJob<'a> {
    cfg: &'a CoreConfig,
    params: CostParams,
    refv: &'a ViewSamples<'a>,
    other: &'a ViewSamples<'a>,
    stats: &'a GuidanceStats,
    right_referenced: bool,
    dmax: usize,
    diagonal: bool,
}

impl SliceJob<'_> {
    fn run<B: BoxSample + Send>(&self) -> (Wta, Option<Wta>) {
        let (w, h, dmax) = (self.stats.w, self.stats.h, self.dmax);
        let blocks = (rayon::current_num_threads() * 2).clamp(1, dmax);
        let per = dmax.div_ceil(blocks);
        let results: Vec<(Wta, Option<Wta>)> = (0..dmax.div_ceil(per))
            .into_par_iter()
            .map(|b| {
                let mut unit =
                    GifuStream::<B>::new(w, h, self.cfg.window(), GifFormat::from_config(self.cfg));
                let mut same = Wta::new(w, h);
                let mut diag = self.diagonal.then(|| Wta::new(w, h));
                for d in b * per..((b + 1) * per).min(dmax) {
                    // Within a block the first offer must win outright; across
                    // blocks merge_higher decides.
                    unit.run(
                        self.stats,
                        |y, row| {
                            cost_row(
                                &self.params,
                                self.refv,
                                self.other,
                                d,
                                self.right_referenced,
                                y,
                                row,
                            )
                        },
                        |y, q| {
                            same.offer_row(d, b * per, y, q);
                            if let Some(dg) = diag.as_mut() {
                                dg.offer_diagonal_row(d, b * per, y, q);
                            }
                        },
                    );
                }
                (same, diag)
            })
            .collect();
        let mut it = results.into_iter();
        let (mut same, mut diag) = it.next().expect("dmax >= 1");
        for (s, dg) in it {
            same.merge_higher(&s);
            if let (Some(a), Some(b)) = (diag.as_mut(), dg.as_ref()) {
                a.merge_higher(b);
            }
        }
        (same, diag)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RightMapMode;
    use crate::model::frame::{Frame, Rgb};
    use crate::model::grey::gradient_x;
    use crate::model::guidance::guidance_stats;

    /// A textured pair with a horizontal shift, noise and a flat patch.
    fn pair(w: usize, h: usize, seed: u64) -> (Frame<Rgb>, Frame<Rgb>) {
        let mut s = seed;
        let mut rnd = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 33) as u32
        };
        let tex = Frame::from_fn(w + 16, h, |x, y| {
            let v = ((x * 37 + y * 11) % 97 + (x / 5 + y / 3) % 7 * 20) as u32 + rnd() % 9;
            [v as u8, (v * 3 % 256) as u8, (255 - v % 256) as u8]
        });
        let left = Frame::from_fn(w, h, |x, y| tex.get(x + 5, y));
        let right = Frame::from_fn(w, h, |x, y| {
            if (x / 7 + y / 4) % 5 == 0 {
                [128, 128, 128]
            } else {
                tex.get(x + 5 + (x * 3 / w), y)
            }
        });
        (left, right)
    }

    fn grey(f: &Frame<Rgb>) -> Frame<u8> {
        f.map(|p| ((p[0] as u32 * 2 + p[1] as u32 * 5 + p[2] as u32) / 8) as u8)
    }

    /// The paper preset with another window, eps and stored formats.
    fn paper_with(win: Window, eps: u32, fmt: GifFormat) -> CoreConfig {
        CoreConfig {
            radius: win.ry,
            radius_x: Some(win.rx),
            eps,
            a_frac_bits: fmt.fa,
            a_bits: fmt.a_bits,
            b_shift: fmt.b_shift,
            b_bits: fmt.b_bits,
            ..CoreConfig::paper()
        }
    }

    fn check(cfg: &CoreConfig, w: usize, h: usize, dmax: usize, strips: &[usize]) {
        let (l, r) = pair(w, h, (w * 31 + h * 7 + dmax) as u64);
        let (lg, rg) = (grey(&l), grey(&r));
        let (lgx, rgx) = (gradient_x(&lg), gradient_x(&rg));
        let ls = ViewSamples {
            rgb: &l,
            grad: &lgx,
        };
        let rs = ViewSamples {
            rgb: &r,
            grad: &rgx,
        };
        for (refv, other, guide, right_ref, diagonal) in
            [(&ls, &rs, &lg, false, true), (&rs, &ls, &rg, true, false)]
        {
            let stats = guidance_stats(guide, cfg.window(), cfg.eps);
            let (want, want_diag) =
                filter_and_select_by_slice(cfg, refv, other, &stats, right_ref, dmax, diagonal);
            // Every strip width, and every vector unit this CPU has at the
            // first width (the others compile the same code again).
            let runs = strips.iter().map(|&s| (s, cpu_simd())).chain(
                [Simd::Scalar, Simd::Avx2]
                    .into_iter()
                    .filter(|&v| v < cpu_simd())
                    .map(|v| (strips[0], v)),
            );
            for (s, simd) in runs {
                let (got, got_diag) = filter_and_select_in_strips(
                    cfg, refv, other, &stats, right_ref, dmax, diagonal, s, simd,
                );
                let what = format!("{w}x{h} dmax {dmax} {} strip {s} {simd:?}", cfg.window());
                assert_eq!(got.best_d, want.best_d, "{what}: same-position d");
                assert_eq!(got.best_q, want.best_q, "{what}: same-position q");
                assert_eq!(got_diag.is_some(), diagonal, "{what}");
                if let (Some(g), Some(w)) = (&got_diag, &want_diag) {
                    assert_eq!(g.best_d, w.best_d, "{what}: diagonal d");
                    assert_eq!(g.best_q, w.best_q, "{what}: diagonal q");
                }
            }
        }
    }

    #[test]
    fn presets_equal_the_slice_at_a_time_chain() {
        for preset in ["paper", "best"] {
            let cfg = CoreConfig::preset(preset).unwrap();
            assert!(config_fits_i32(&cfg));
            check(&cfg, 61, 23, 16, &[61, 20, 7, 1]);
            check(&cfg, 48, 17, 20, &[48, 13]);
        }
    }

    #[test]
    fn stored_lanes_take_i16_where_the_bounds_allow() {
        for preset in ["paper", "best", "core16", "core32", "core64"] {
            let cfg = CoreConfig::preset(preset).unwrap();
            assert!(config_fits_i16(&cfg), "{preset}");
        }
        // 7 rows of b_bits 13: (7 + 1) 2^12 = 2^15, the last that fits.
        let fmt = |b_bits| GifFormat {
            fa: 6,
            a_bits: 10,
            b_shift: 6,
            b_bits,
        };
        assert!(storage_fits_i16(49, 7, 85, fmt(13)));
        assert!(!storage_fits_i16(49, 7, 85, fmt(14)));
        assert!(!storage_fits_i16(49, 9, 85, fmt(13)));
        assert!(!storage_fits_i16(380, 7, 85, fmt(13)), "window sum of p");
        // No b LSB dropped, so b saturates on most pixels and its column sums
        // reach 7 (2^(bits-1) - 1): at the bound in i16, past it in i32
        // (where an i16 store would wrap).
        let saturating = |b_bits| GifFormat {
            b_shift: 0,
            ..fmt(b_bits)
        };
        for (b_bits, i16_store) in [(13, true), (14, false)] {
            let cfg = paper_with(Window::new(3, 3), 4, saturating(b_bits));
            assert_eq!(config_fits_i16(&cfg), i16_store, "b_bits {b_bits}");
            check(&cfg, 33, 15, 16, &[33, 8]);
        }
    }

    #[test]
    fn wide_formats_take_i64_lanes_and_agree() {
        let cfg = paper_with(Window::new(9, 6), 1, GifFormat::exact(14));
        assert!(!config_fits_i32(&cfg));
        check(&cfg, 40, 19, 12, &[40, 9]);
    }

    #[test]
    fn narrow_formats_saturate_identically() {
        let narrow = GifFormat {
            fa: 8,
            a_bits: 6,
            b_shift: 2,
            b_bits: 8,
        };
        check(
            &paper_with(Window::new(4, 1), 2, narrow),
            37,
            11,
            33,
            &[37, 10, 3],
        );
        // A window taller and wider than the strip and dmax past the width.
        check(
            &paper_with(Window::new(5, 4), 2, narrow),
            12,
            9,
            17,
            &[12, 5, 2],
        );
    }

    #[test]
    fn shifted_left_right_map_is_the_diagonal() {
        assert_eq!(CoreConfig::paper().right_map, RightMapMode::ShiftedLeft);
        assert_eq!(default_strip_width(1280, 2), 214);
        assert_eq!(default_strip_width(1280, 1), 214);
        assert_eq!(default_strip_width(50, 2), 25);
    }
}
