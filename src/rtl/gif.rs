//! Cost-volume filtering: the guided filter for every disparity, bit-exact
//! with `model::guidance` and `model::gifu` (formats in
//! `src/model/FIXED_POINT.md`).
//!
//! [`CostVolumeFilter`] takes, per volume sample, the guidance grey I and the
//! dmax costs, and gives the dmax filtered costs qw. Inside, a *lane* is
//! datapath only (DSP48E1s, adders, registers): one set of counters per
//! segment drives every lane, and the lanes' row buffers are packed side by
//! side in a few wide block RAMs ([`super::lane_ram`]). Five elastic
//! segments in series, each with one enable:
//!
//! - A, first pass, columns ([`ColumnSums`]): running column sums of p and
//!   I p over 2 ry + 1 rows; the p history and the column sums are the row
//!   buffers. Below the frame A makes ry rows by itself (the entering row is
//!   the last real one) and then repeats its last output row ry times, which
//!   is the second pass's bottom edge.
//! - B, first pass, rows ([`PrefixWindow`]): window sums over 2 rx + 1
//!   columns, the end columns fed rx extra times (edge replication).
//! - C, coefficients ([`CoefUnit`], shared [`GuidanceUnit`]) and the second
//!   pass's columns ([`ColumnTaps`]): 2 ry row buffers of a and bs.
//! - D, second pass, rows (as B).
//! - E, output ([`OutputUnit`]): qw.
//!
//! The guidance statistics SI and SII come from one more first-pass lane
//! whose p is I itself (`I (2^k + I) = I 2^k + I^2`); the centre I of each
//! window travels in two small delay memories.
//!
//! Time sharing: after the vertical DWT the volume arrives at most one
//! sample every second cycle. With `t = 2` every lane serves two
//! disparities, lane `l` disparity `2l` in the sample's first beat and
//! `2l + 1` in its second (`ceil(dmax / 2)` lanes), and the filter takes one
//! sample per two cycles. With `views = 2` (the right-guided volume, `rtl::viewmux`) the
//! rows of the two views come interleaved and the row buffers hold both.
//! In both cases a row buffer is `D = views * t * W` words deep (2560 at
//! 1280 wide), which the banked RAMs fill exactly.

use rust_hdl::prelude::*;

use super::coefficients::{CoefFormat, CoefUnit, COEF_LATENCY};
use super::column_sums::{bits_for, ColumnSums, Pass1Packing, PACKED_BITS};
use super::column_taps::{ColumnTaps, SUM_BITS};
use super::delay::ShiftDelay;
use super::dsp::Multipliers;
use super::gif_output::{OutputUnit, OUTPUT_LATENCY};
use super::guidance::{GuidanceFormat, GuidanceUnit, ONEHOT_SPAN};
use super::lane_ram::{PackedRam, PackedTdpRam, LANE_PORT_BITS};
use super::prefix_window::{low_mask, PrefixWindow};
use super::reg::Reg;
use super::stall::{lanes_per_copy, spare_before_d, StallCopy};
pub use crate::model::boxfilter::Window;
use crate::model::gifu::{q_shift, GifFormat};

/// Largest window area N the generator is built and tested for.
pub const GIF_MAX_WINDOW_AREA: usize = 81;
/// Largest a_frac_bits the coefficient unit supports.
pub const GIF_MAX_FA: u32 = 12;
/// Largest eps supported.
pub const GIF_MAX_EPS: u32 = 65535;
/// Largest radius (either direction).
pub const MAX_RADIUS: usize = 15;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GifParamError {
    #[error("the RTL guided filter supports a window area N <= {GIF_MAX_WINDOW_AREA}; the {0} window has N = {n}", n = .0.area())]
    WindowArea(Window),
    #[error("the RTL guided filter supports radii 1..={MAX_RADIUS}, got the {0} window")]
    Radius(Window),
    #[error("the RTL guided filter supports a_frac_bits 1..={GIF_MAX_FA}, got {0}")]
    FracBits(u32),
    #[error("the RTL guided filter supports eps 1..={GIF_MAX_EPS}, got {0}")]
    Eps(u32),
    #[error("dmax must be 1..=256, got {0}")]
    Dmax(usize),
    #[error("the RTL stores a and bs in at most 16 bits each (a_bits {0}, b_bits {1})")]
    Widths(u32, u32),
    #[error("frame {w}x{h}, views {views}, sharing {t}: {why}")]
    Shape {
        w: usize,
        h: usize,
        views: usize,
        t: usize,
        why: &'static str,
    },
    #[error("the {0} window with costs up to {1} does not fit the first pass's 25-bit multiplicand / 32-bit column sums")]
    Pass1(Window, u64),
    /// The config's part (its family picks the multipliers).
    #[error("{0}")]
    Part(String),
    #[error("eps {eps} with N = {n}: the normalisation shifts need a one-hot of {span} bits (at most {ONEHOT_SPAN})")]
    Shifts { eps: u32, n: u64, span: usize },
}

/// Everything fixed at generation, derived from the parameters.
#[derive(Clone, Debug)]
struct Plan {
    rx: usize,
    ry: usize,
    lanes: usize,
    /// Beats per (super-)row: the row buffers' depth.
    d: usize,
    pk: Pass1Packing,
    pkg: Pass1Packing,
    coef: CoefFormat,
    guide: GuidanceFormat,
    fmt: GifFormat,
    n: u64,
}

/// On an ECP5 (`cd` 1, see [`spare_before_d`]) a row buffer whose reader
/// never reads the word being written maps without yosys's read-first
/// emulation ([`PackedRam::disjoint`]); on a Xilinx part it stays as it is.
fn disjoint_on(ram: PackedRam, cd: usize) -> PackedRam {
    if cd == 1 {
        ram.disjoint()
    } else {
        ram
    }
}

/// `len` default-built signals or blocks: pipeline registers, one per lane.
fn stage<T: Default>(len: usize) -> Vec<T> {
    (0..len).map(|_| T::default()).collect()
}

impl Plan {
    #[allow(clippy::too_many_arguments)]
    fn new(
        w: usize,
        h: usize,
        dmax: usize,
        win: Window,
        eps: u32,
        fmt: GifFormat,
        cost_max: u64,
        views: usize,
        t: usize,
    ) -> Result<Self, GifParamError> {
        let shape = |why| GifParamError::Shape {
            w,
            h,
            views,
            t,
            why,
        };
        if !(1..=256).contains(&dmax) {
            return Err(GifParamError::Dmax(dmax));
        }
        if win.area() > GIF_MAX_WINDOW_AREA {
            return Err(GifParamError::WindowArea(win));
        }
        if !(1..=MAX_RADIUS).contains(&win.rx) || !(1..=MAX_RADIUS).contains(&win.ry) {
            return Err(GifParamError::Radius(win));
        }
        if !(1..=GIF_MAX_FA).contains(&fmt.fa) {
            return Err(GifParamError::FracBits(fmt.fa));
        }
        if !(1..=GIF_MAX_EPS).contains(&eps) {
            return Err(GifParamError::Eps(eps));
        }
        if fmt.a_bits > 16 || fmt.b_bits > 16 || fmt.a_bits < 2 || fmt.b_bits < 2 {
            return Err(GifParamError::Widths(fmt.a_bits, fmt.b_bits));
        }
        if !(1..=2).contains(&views) || !(1..=2).contains(&t) || views * t > 2 {
            return Err(shape("views and sharing are 1 or 2, and not both 2"));
        }
        if w < win.cols() || h < win.rows() {
            return Err(shape("the window does not fit the frame"));
        }
        let d = views * t * w;
        let ry = win.ry;
        // Row buffers must turn over before a column comes back, and the
        // first pass's p history (2 ry + 1 rows, and a spare on an ECP5)
        // must be addressable in 16 bits.
        if d < 2 * ry + 8 || (2 * ry + 2) * d > 1 << 16 || h + 2 * ry >= 1 << 12 || w >= 1 << 12 {
            return Err(shape("row buffers of this depth are not supported"));
        }
        let n = win.area() as u64;
        let rows = win.rows() as u64;
        let pk = Pass1Packing::new(cost_max, rows, n);
        let pkg = Pass1Packing::new(255, rows, n);
        for p in [pk, pkg] {
            let k_max = rows * ((1u64 << p.kv) + 255);
            if k_max >= 1 << 24 || p.column_bits() > LANE_PORT_BITS || p.window_bits() > PACKED_BITS
            {
                return Err(GifParamError::Pass1(win, cost_max));
            }
        }
        // The shift s = 12 - bitlen(den) over den's range; covN's pre-shift.
        let n2 = n * n;
        let den_min = eps as u64 * n2;
        let den_max = den_min + n2 * 65025 / 4;
        let s_of = |den: u64| 12 - bits_for(den) as i32;
        let (s_max, s_min) = (s_of(den_min), s_of(den_max));
        let cov_max = n2 * 255 * cost_max / 4;
        let kc = (bits_for(cov_max) + 1).saturating_sub(25);
        // c = covN * 2^s as (covN >> kc) * 2^e >> E when s <= -kc, and (for
        // larger s, where any covN outside 25 bits saturates c anyway) as
        // sat25(covN) * 2^e >> E; e(s) >= 0 is the one-hot's exponent.
        let kci = kc as i32;
        let dual = kc > 0 && s_max > -kci;
        let mut c_shift = (-(s_min + kci)).max(0);
        if dual {
            c_shift = c_shift.max(kci - 1);
        }
        let exps: Vec<usize> = (s_min..=s_max)
            .map(|s| (s + c_shift + if s <= -kci { kci } else { 0 }) as usize)
            .collect();
        let span = exps.iter().max().copied().unwrap_or(0) + 1;
        if span > ONEHOT_SPAN {
            return Err(GifParamError::Shifts { eps, n, span });
        }
        let c_shift = c_shift as usize;
        Ok(Plan {
            rx: win.rx,
            ry,
            lanes: dmax.div_ceil(t),
            d,
            pk,
            pkg,
            coef: CoefFormat {
                n,
                kh: pk.kh,
                sp_bits: pk.sp_win_bits,
                kc,
                dual,
                c_shift,
                fa: fmt.fa,
                a_bits: fmt.a_bits,
                b_shift: fmt.b_shift,
                b_bits: fmt.b_bits,
            },
            guide: GuidanceFormat {
                n,
                eps: eps as u64,
                kh: pkg.kh,
                si_bits: pkg.sp_win_bits,
                s_min,
                exps,
                big_at: 11 + kc,
            },
            fmt,
            n,
        })
    }

    /// Width of the second pass's window sums of a and bs.
    fn window2_bits(&self) -> (usize, usize) {
        let g = bits_for(self.n);
        (self.fmt.a_bits as usize + g, self.fmt.b_bits as usize + g)
    }

    /// Pipeline registers of segment C after its stage 0 (the first row
    /// pass's output): stages 1 .. COEF_LATENCY + 2 ry.
    fn c_stages(&self) -> usize {
        COEF_LATENCY + 2 * self.ry
    }
}

/// Checks that a filter with these parameters can be generated (the same
/// checks as [`CostVolumeFilter::new`], without building it).
#[allow(clippy::too_many_arguments)]
pub fn check(
    w: usize,
    h2: usize,
    dmax: usize,
    win: Window,
    eps: u32,
    fmt: GifFormat,
    cost_max: u64,
    views: usize,
    t: usize,
) -> Result<(), GifParamError> {
    Plan::new(w, h2, dmax, win, eps, fmt, cost_max, views, t).map(|_| ())
}

/// How a core's volume reaches the filter: `(views, t)`. A right-guided
/// volume interleaves two views at full rate (1-way lanes); otherwise the
/// DWT leaves every second cycle free and each lane serves two disparities.
pub fn volume_shape(right_guided: bool) -> (usize, usize) {
    if right_guided {
        (2, 1)
    } else {
        (1, 2)
    }
}

/// Segment A's stages after the issue: 1 .. 6 (register k holds stage k+1).
const A_STAGES: usize = 6;
// The controllers index the coefficient and output pipelines by literal.
const _: () = assert!(COEF_LATENCY == 17 && OUTPUT_LATENCY == 4);

#[derive(LogicBlock)]
pub struct CostVolumeFilter {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    /// Guidance grey I.
    pub in_i: Signal<In, Bits<8>>,
    /// Cost of disparity d (d = index).
    pub in_cost: Vec<Signal<In, Bits<8>>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    /// Filtered cost qw of disparity d (two's complement).
    pub out_q: Vec<Signal<Out, Bits<16>>>,

    // ---- segment A: first pass, columns -------------------------------
    en_a: Signal<Local, Bit>,
    issue: Signal<Local, Bit>,
    live: Signal<Local, Bit>,
    /// A frame start on a live row: the position restarts at 0.
    resync: Signal<Local, Bit>,
    /// Row-buffer addresses from the registers directly (the resync forces
    /// them to 0 after the add, so that no add waits for it).
    hist_new: Signal<Local, Bits<16>>,
    hist_last: Signal<Local, Bits<16>>,
    centre_w: Signal<Local, Bits<16>>,
    virt: Signal<Local, Bit>,
    rep: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    cph: Signal<Local, Bit>,
    cv: Signal<Local, Bit>,
    cy: Signal<Local, Bits<12>>,
    cxa: Signal<Local, Bits<16>>,
    c_new: Signal<Local, Bits<16>>,
    c_cw: Signal<Local, Bits<16>>,
    /// The centre row's slot base after a resync, and the read address of
    /// the first pass's centre greys (a register plus the column).
    c_crb: Signal<Local, Bits<16>>,
    cr_base: Signal<Local, Bits<16>>,
    centre_r: Signal<Local, Bits<16>>,
    c_pm: Signal<Local, Bits<6>>,
    c_cm: Signal<Local, Bits<6>>,
    i_new: Signal<Local, Bits<8>>,
    g_last: Signal<Local, Bits<8>>,
    g_old: Signal<Local, Bits<8>>,
    k_base: Signal<Local, Bits<25>>,
    k_base_g: Signal<Local, Bits<25>>,
    k_sum: Vec<Signal<Local, Bits<25>>>,
    k_sum_g: Vec<Signal<Local, Bits<25>>>,
    k_new: Signal<Local, Bits<25>>,
    k_new_g: Signal<Local, Bits<25>>,
    k_old: Signal<Local, Bits<25>>,
    k_old_g: Signal<Local, Bits<25>>,
    ax: Reg<Bits<12>>,
    /// `ax == W - 1`, kept beside `ax`: the row's end from registers.
    ax_last: Reg<Bit>,
    aph: Reg<Bit>,
    av: Reg<Bit>,
    ay: Reg<Bits<12>>,
    /// `ay < H` and `H <= ay < H + ry`, kept beside `ay` so that no path
    /// starts with a row comparison.
    alive: Reg<Bit>,
    avirt: Reg<Bit>,
    axa: Reg<Bits<16>>,
    /// (y mod 2ry+1) * D and (y mod ry+1) * D, and the residues.
    base_new: Reg<Bits<16>>,
    /// ECP5 only (`_cd` 1, else empty): the leaving row's slot times D, read
    /// on port B: row 0's (0) while the window reaches above the frame,
    /// slot 1 on row 0 itself (nothing leaves; not the slot A writes).
    base_lv: Vec<Reg<Bits<16>>>,
    c_lv: Vec<Signal<Local, Bits<16>>>,
    hist_leave: Vec<Signal<Local, Bits<16>>>,
    base_cw: Reg<Bits<16>>,
    /// ((y mod ry+1) + 1 mod ry+1) * D: the centre row's slot, kept beside
    /// `base_cw` so that the centre read address is one add from registers.
    base_cr: Reg<Bits<16>>,
    pmod: Reg<Bits<6>>,
    cmod: Reg<Bits<6>>,
    va: Vec<Reg<Bit>>,
    row0a: Vec<Reg<Bit>>,
    /// The leaving row is row 0 (rows 0 ..= 2 ry: the window reaches above
    /// the frame), read on the history's port B.
    lowa: Vec<Reg<Bit>>,
    virta: Vec<Reg<Bit>>,
    repa: Vec<Reg<Bit>>,
    outa: Vec<Reg<Bit>>,
    sofa: Vec<Reg<Bit>>,
    xaa: Vec<Reg<Bits<16>>>,
    ia: Vec<Reg<Bits<8>>>,
    /// Stage 2: the entering row's I (the history's data arrives at 2).
    ie: Reg<Bits<8>>,
    ko: Reg<Bits<25>>,
    ko_g: Reg<Bits<25>>,
    history: PackedTdpRam,
    colsums: PackedRam,
    centre1: PackedRam,
    col: Vec<ColumnSums>,
    col_g: ColumnSums,

    // ---- enables: the controller's, and a copy per group of lanes --------
    stall: Vec<StallCopy>,
    /// The copies of the controller, and of the row buffers and the
    /// guidance lane (what the latter gives: the `_s` locals).
    _gc: usize,
    _gs: usize,
    /// Lanes with a copy of their own (`stall::lanes_per_copy` is 1: lane l
    /// takes `stall[l]`), or sharing one by four (lane l takes copy l / 4);
    /// one of the two is 0.
    _own: usize,
    _shared: usize,
    // Lane l's enables and flags, from its copy.
    lane_en_a: Vec<Signal<Local, Bit>>,
    lane_fire_b: Vec<Signal<Local, Bit>>,
    lane_b_replay: Vec<Signal<Local, Bit>>,
    lane_b_phase: Vec<Signal<Local, Bit>>,
    lane_b_last: Vec<Signal<Local, Bit>>,
    lane_b_first: Vec<Signal<Local, Bit>>,
    lane_en_c: Vec<Signal<Local, Bit>>,
    lane_fire_d: Vec<Signal<Local, Bit>>,
    lane_d_replay: Vec<Signal<Local, Bit>>,
    lane_d_phase: Vec<Signal<Local, Bit>>,
    lane_d_last: Vec<Signal<Local, Bit>>,
    lane_d_first: Vec<Signal<Local, Bit>>,
    lane_en_e: Vec<Signal<Local, Bit>>,
    lane_e_hold: Vec<Signal<Local, Bit>>,
    lane_a_spare: Vec<Signal<Local, Bit>>,
    en_a_s: Signal<Local, Bit>,
    issue_s: Signal<Local, Bit>,
    fire_b_s: Signal<Local, Bit>,
    en_c_s: Signal<Local, Bit>,
    b_replay_s: Signal<Local, Bit>,
    b_phase_s: Signal<Local, Bit>,
    b_last_s: Signal<Local, Bit>,
    b_first_s: Signal<Local, Bit>,
    a_spare_s: Signal<Local, Bit>,

    // ---- the spare between A and B (`rtl::stall`) ----------------------
    /// The controller's copy of the spare's flag.
    a_spare: Signal<Local, Bit>,
    /// A's last beat, kept while B holds it: each lane's column sums, the
    /// guidance lane's, the centre I and the start-of-frame flag.
    spare_col: Vec<Reg<Bits<PACKED_BITS>>>,
    spare_col_g: Reg<Bits<PACKED_BITS>>,
    spare_i: Reg<Bits<8>>,
    spare_sof: Reg<Bit>,
    /// What B reads of A: the spare's, or A's last stage's.
    b_i: Signal<Local, Bits<8>>,
    b_sof_in: Signal<Local, Bit>,

    // ---- the spare between C and D (`stall::spare_before_d`) -----------
    /// Where there is one (`_cd` is 1, else these are empty): the flag's
    /// copies (each lane's, the controller's), and C's last beat kept while
    /// D holds it: each lane's column sums of a and bs, the centre I and the
    /// start-of-frame flag.
    lane_c_spare: Vec<Signal<Local, Bit>>,
    c_spare: Vec<Signal<Local, Bit>>,
    spare_sum_a: Vec<Reg<Bits<SUM_BITS>>>,
    spare_sum_bs: Vec<Reg<Bits<SUM_BITS>>>,
    spare_i2: Vec<Reg<Bits<8>>>,
    spare_sof2: Vec<Reg<Bit>>,
    _cd: usize,

    // ---- segment B: first pass, rows ----------------------------------
    en_b: Signal<Local, Bit>,
    fire_b: Signal<Local, Bit>,
    /// The controller's copy of B's entry flags.
    b_zero: Signal<Local, Bit>,
    b_out: Signal<Local, Bit>,
    b_first: Signal<Local, Bit>,
    bph: Reg<Bit>,
    bsof: Reg<Bit>,
    vb: Reg<Bit>,
    sofb: Reg<Bit>,
    ib: Reg<Bits<8>>,
    b_centre: ShiftDelay<8>,
    row1: Vec<PrefixWindow<PACKED_BITS>>,
    row1_g: PrefixWindow<PACKED_BITS>,

    // ---- segment C: coefficients and second pass, columns -------------
    en_c: Signal<Local, Bit>,
    c_valid: Signal<Local, Bit>,
    c_out: Signal<Local, Bit>,
    c_sof: Signal<Local, Bit>,
    cx2: Signal<Local, Bits<16>>,
    cy2: Signal<Local, Bits<12>>,
    x2: Reg<Bits<16>>,
    /// `x2 == D - 1`, kept beside `x2` so that the row's end is known from
    /// registers (no compare before the row counters' wide fan-out).
    x2_last: Reg<Bit>,
    y2: Reg<Bits<12>>,
    smod: Reg<Bits<6>>,
    base2_w: Reg<Bits<16>>,
    c2mod: Reg<Bits<6>>,
    base2_r: Reg<Bits<16>>,
    vc: Vec<Reg<Bit>>,
    sofc: Vec<Reg<Bit>>,
    row0c: Vec<Reg<Bit>>,
    outc: Vec<Reg<Bit>>,
    slotc: Vec<Reg<Bits<6>>>,
    xac: Vec<Reg<Bits<16>>>,
    rbc: Vec<Reg<Bits<16>>>,
    wbc: Vec<Reg<Bits<16>>>,
    c_late: ShiftDelay<8>,
    guidance: GuidanceUnit,
    coef: Vec<CoefUnit>,
    col2: Vec<ColumnTaps>,
    col2_ram: Vec<PackedRam>,
    centre2: PackedRam,

    // ---- segment D: second pass, rows ---------------------------------
    en_d: Signal<Local, Bit>,
    fire_d: Signal<Local, Bit>,
    /// The controller's copy of D's entry flags.
    d_zero: Signal<Local, Bit>,
    d_out: Signal<Local, Bit>,
    d_first: Signal<Local, Bit>,
    d_last: Signal<Local, Bit>,
    dph: Reg<Bit>,
    dsof: Reg<Bit>,
    vd: Reg<Bit>,
    sofd: Reg<Bit>,
    eold: Reg<Bit>,
    phd: Reg<Bit>,
    id: Reg<Bits<8>>,
    d_centre: ShiftDelay<8>,
    row2_a: Vec<PrefixWindow<SUM_BITS>>,
    row2_b: Vec<PrefixWindow<SUM_BITS>>,

    // ---- segment E: output ---------------------------------------------
    en_e: Signal<Local, Bit>,
    ni: Signal<Local, Bits<16>>,
    i16: Signal<Local, Bits<16>>,
    ni_sum: Vec<Signal<Local, Bits<16>>>,
    ve: Vec<Reg<Bit>>,
    sofe: Vec<Reg<Bit>>,
    eole: Vec<Reg<Bit>>,
    phe: Vec<Reg<Bit>>,
    outs: Vec<OutputUnit>,
    held: Vec<Reg<Bits<16>>>,

    // ---- constants --------------------------------------------------------
    last_x: Constant<Bits<12>>,
    last_x_m1: Constant<Bits<12>>,
    last_v: Constant<Bit>,
    last_ph: Constant<Bit>,
    shared: Constant<Bit>,
    two_views: Constant<Bit>,
    rows_h: Constant<Bits<12>>,
    rows_end: Constant<Bits<12>>,
    last_live_row: Constant<Bits<12>>,
    last_virt_row: Constant<Bits<12>>,
    has_virt: Constant<Bit>,
    radius_y: Constant<Bits<12>>,
    two_ry: Constant<Bits<12>>,
    depth: Constant<Bits<16>>,
    last_xa: Constant<Bits<16>>,
    last_xa_m1: Constant<Bits<16>>,
    pmod_last: Constant<Bits<6>>,
    cmod_last: Constant<Bits<6>>,
    hist_size: Constant<Bits<16>>,
    cen_size: Constant<Bits<16>>,
    base_last: Constant<Bits<16>>,
    /// The history's last slot (ECP5 only, as `base_lv`).
    base_lv_last: Vec<Constant<Bits<16>>>,
    base_cen_last: Constant<Bits<16>>,
    /// The centre read slot of row 0 (1 mod ry+1) * D, and the last slot ry * D.
    base_cr_first: Constant<Bits<16>>,
    base_cr_last: Constant<Bits<16>>,
    kv_one: Constant<Bits<25>>,
    kvg_one: Constant<Bits<25>>,
    row_bits: Vec<Constant<Bits<25>>>,
    row_shift: Vec<Constant<Bits<5>>>,
    rows2_end: Constant<Bits<12>>,
    smod_last: Constant<Bits<6>>,
    c2mod_last: Constant<Bits<6>>,
    ni_bits: Vec<Constant<Bits<16>>>,
    slot_id: Vec<Constant<Bits<6>>>,
    ni_shift: Vec<Constant<Bits<4>>>,
    _plan: Plan,
    /// Generation-time loop bounds: the guidance lane's index, the last
    /// register of segment C, and the lanes by how they map to disparities
    /// (t = 1: lane l is d = l; t = 2: lanes 0 .. pairs serve 2l and 2l + 1,
    /// a last lane of an odd dmax only 2l).
    _g: usize,
    _c_last: usize,
    _single: usize,
    _pairs: usize,
    _odd: usize,
}

/// One row-buffer memory of the filter as built: the words its banks
/// allocate, each disparity lane's width, and the width shared by all lanes
/// (the guidance lane, or the centre greys).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RowStore {
    pub name: &'static str,
    pub words: usize,
    pub lane_bits: Vec<usize>,
    pub shared_bits: usize,
}

impl CostVolumeFilter {
    /// Every row buffer of the filter, read from the memories it builds
    /// (the `2 ry` a, bs memories as one store of `2 ry` times the words).
    pub fn row_stores(&self) -> Vec<RowStore> {
        let l = self.col.len();
        let store = |name, (words, widths): (usize, &[usize]), lanes: usize| RowStore {
            name,
            words,
            lane_bits: widths[..lanes].to_vec(),
            shared_bits: widths[lanes..].iter().sum(),
        };
        let mut ab = store("a, bs rows", self.col2_ram[0].shape(), l);
        ab.words *= self.col2_ram.len();
        vec![
            store("p history", self.history.shape(), l),
            store("first-pass column sums", self.colsums.shape(), l),
            store("first-pass centre greys", self.centre1.shape(), 0),
            ab,
            store("second-pass centre greys", self.centre2.shape(), 0),
        ]
    }

    /// The filter of the core `cfg` describes: its half-height volume, window,
    /// formats and [`volume_shape`].
    pub fn from_config(cfg: &crate::config::CoreConfig) -> Result<Self, GifParamError> {
        let rg = cfg.right_map == crate::config::RightMapMode::RightGuided;
        let (views, t) = volume_shape(rg);
        Self::new(
            cfg.width,
            cfg.height.div_ceil(2),
            cfg.dmax,
            cfg.window(),
            cfg.eps,
            GifFormat::from_config(cfg),
            cfg.cost_max() as u64,
            views,
            t,
            Multipliers::of(
                &cfg.family()
                    .map_err(|e| GifParamError::Part(e.to_string()))?,
            ),
        )
    }

    /// A filter for a `w x h2` volume over the box window `win`, costs up to
    /// `cost_max`, stored formats `fmt`; `views` interleaved volumes
    /// (`rtl::viewmux`) and lanes shared by `t` disparities (1 or 2); `mul`
    /// the family's multiplier blocks.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        w: usize,
        h2: usize,
        dmax: usize,
        win: impl Into<Window>,
        eps: u32,
        fmt: GifFormat,
        cost_max: u64,
        views: usize,
        t: usize,
        mul: Multipliers,
    ) -> Result<Self, GifParamError> {
        let p = Plan::new(w, h2, dmax, win.into(), eps, fmt, cost_max, views, t)?;
        let l = p.lanes;
        let lpg = lanes_per_copy(mul);
        let cd = usize::from(spare_before_d(mul));
        // The C-D spare's flags are per lane: lane l reads `stall[l]`.
        assert!(cd == 0 || lpg == 1, "a C-D spare needs a copy per lane");
        // The kernel's two distribution loops index `stall[l]` and `stall[l / 4]`.
        assert!(
            lpg == 1 || lpg == 4,
            "lanes per copy {lpg}: the kernel has 1 or 4"
        );
        let d = p.d;
        let ry = p.ry;
        let rx = p.rx;
        // The p history's slots: the window's 2 ry + 1 rows, and on an ECP5 a
        // spare, so that the new row never goes into the slot being read
        // (port A only writes on live rows, and the history is disjoint).
        let hist_rows = 2 * ry + 1 + cd;
        let (wa2, wb2) = p.window2_bits();
        let sq = q_shift(p.n as i64, fmt.b_shift) as usize;
        let c_stages = p.c_stages();
        let n_lanes_w = |bits: usize, extra: usize| {
            let mut v = vec![bits; l];
            v.push(extra);
            v
        };
        let row_factor = (2 * ry + 1) as u64;
        Ok(CostVolumeFilter {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_i: Default::default(),
            in_cost: (0..dmax).map(|_| Default::default()).collect(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_eol: Default::default(),
            out_q: (0..dmax).map(|_| Default::default()).collect(),
            en_a: Default::default(),
            issue: Default::default(),
            live: Default::default(),
            resync: Default::default(),
            hist_new: Default::default(),
            hist_last: Default::default(),
            centre_w: Default::default(),
            virt: Default::default(),
            rep: Default::default(),
            cx: Default::default(),
            cph: Default::default(),
            cv: Default::default(),
            cy: Default::default(),
            cxa: Default::default(),
            c_new: Default::default(),
            c_cw: Default::default(),
            c_crb: Default::default(),
            cr_base: Default::default(),
            centre_r: Default::default(),
            c_pm: Default::default(),
            c_cm: Default::default(),
            i_new: Default::default(),
            g_last: Default::default(),
            g_old: Default::default(),
            k_base: Default::default(),
            k_base_g: Default::default(),
            k_sum: stage(5),
            k_sum_g: stage(5),
            k_new: Default::default(),
            k_new_g: Default::default(),
            k_old: Default::default(),
            k_old_g: Default::default(),
            ax: Default::default(),
            ax_last: Default::default(),
            aph: Default::default(),
            av: Default::default(),
            ay: Default::default(),
            alive: Default::default(),
            avirt: Default::default(),
            axa: Default::default(),
            base_new: Default::default(),
            base_lv: stage(cd),
            c_lv: stage(cd),
            hist_leave: stage(cd),
            base_cw: Default::default(),
            base_cr: Default::default(),
            pmod: Default::default(),
            cmod: Default::default(),
            va: stage(A_STAGES),
            row0a: stage(A_STAGES),
            lowa: stage(A_STAGES),
            virta: stage(A_STAGES),
            repa: stage(A_STAGES),
            outa: stage(A_STAGES),
            sofa: stage(A_STAGES),
            xaa: stage(A_STAGES),
            ia: stage(A_STAGES),
            ko: Default::default(),
            ko_g: Default::default(),
            ie: Default::default(),
            history: {
                let ram = PackedTdpRam::new(hist_rows * d, &n_lanes_w(p.pk.p_bits, 8), true);
                if cd == 1 {
                    ram.disjoint()
                } else {
                    ram
                }
            },
            colsums: disjoint_on(
                PackedRam::split(d, &n_lanes_w(p.pk.column_bits(), p.pkg.column_bits())),
                cd,
            ),
            centre1: disjoint_on(PackedRam::new((ry + 1) * d, &[8], true), cd),
            col: (0..l).map(|_| ColumnSums::new(p.pk, t, mul)).collect(),
            col_g: ColumnSums::new(p.pkg, 1, mul),
            en_b: Default::default(),
            fire_b: Default::default(),
            b_zero: Default::default(),
            b_out: Default::default(),
            b_first: Default::default(),
            stall: (0..l.div_ceil(lpg) + 2)
                .map(|_| StallCopy::new(w, rx, t, cd == 1))
                .collect(),
            _gc: l.div_ceil(lpg) + 1,
            _gs: l.div_ceil(lpg),
            _own: if lpg == 1 { l } else { 0 },
            _shared: if lpg == 1 { 0 } else { l },
            lane_en_a: stage(l),
            lane_fire_b: stage(l),
            lane_b_replay: stage(l),
            lane_b_phase: stage(l),
            lane_b_last: stage(l),
            lane_b_first: stage(l),
            lane_en_c: stage(l),
            lane_fire_d: stage(l),
            lane_d_replay: stage(l),
            lane_d_phase: stage(l),
            lane_d_last: stage(l),
            lane_d_first: stage(l),
            lane_en_e: stage(l),
            lane_e_hold: stage(l),
            lane_a_spare: stage(l),
            en_a_s: Default::default(),
            issue_s: Default::default(),
            fire_b_s: Default::default(),
            en_c_s: Default::default(),
            b_replay_s: Default::default(),
            b_phase_s: Default::default(),
            b_last_s: Default::default(),
            b_first_s: Default::default(),
            a_spare_s: Default::default(),
            a_spare: Default::default(),
            lane_c_spare: stage(l * cd),
            c_spare: stage(cd),
            spare_sum_a: stage(l * cd),
            spare_sum_bs: stage(l * cd),
            spare_i2: stage(cd),
            spare_sof2: stage(cd),
            _cd: cd,
            spare_col: stage(l),
            spare_col_g: Default::default(),
            spare_i: Default::default(),
            spare_sof: Default::default(),
            b_i: Default::default(),
            b_sof_in: Default::default(),
            bph: Default::default(),
            bsof: Default::default(),
            vb: Default::default(),
            sofb: Default::default(),
            ib: Default::default(),
            b_centre: ShiftDelay::new(rx * t),
            row1: (0..l)
                .map(|_| PrefixWindow::new(rx, t, p.pk.window_bits(), cd == 1))
                .collect(),
            row1_g: PrefixWindow::new(rx, t, p.pkg.window_bits(), cd == 1),
            en_c: Default::default(),
            c_valid: Default::default(),
            c_out: Default::default(),
            c_sof: Default::default(),
            cx2: Default::default(),
            cy2: Default::default(),
            x2: Default::default(),
            x2_last: Default::default(),
            y2: Default::default(),
            smod: Default::default(),
            base2_w: Default::default(),
            c2mod: Default::default(),
            base2_r: Default::default(),
            vc: stage(c_stages),
            sofc: stage(c_stages),
            row0c: stage(c_stages),
            outc: stage(c_stages),
            slotc: stage(c_stages),
            xac: stage(c_stages),
            rbc: stage(c_stages),
            wbc: stage(c_stages),
            c_late: ShiftDelay::new(c_stages - 1),
            guidance: GuidanceUnit::new(p.guide.clone(), mul),
            coef: (0..l).map(|_| CoefUnit::new(p.coef, mul)).collect(),
            col2: (0..l)
                .map(|_| ColumnTaps::new(ry, fmt.a_bits as usize, fmt.b_bits as usize))
                .collect(),
            col2_ram: (0..2 * ry)
                .map(|_| {
                    let ram = PackedRam::split(d, &vec![(fmt.a_bits + fmt.b_bits) as usize; l]);
                    if cd == 1 {
                        ram.registered().disjoint()
                    } else {
                        ram
                    }
                })
                .collect(),
            centre2: disjoint_on(PackedRam::new((ry + 1) * d, &[8], true), cd),
            en_d: Default::default(),
            fire_d: Default::default(),
            d_zero: Default::default(),
            d_out: Default::default(),
            d_first: Default::default(),
            d_last: Default::default(),
            dph: Default::default(),
            dsof: Default::default(),
            vd: Default::default(),
            sofd: Default::default(),
            eold: Default::default(),
            phd: Default::default(),
            id: Default::default(),
            d_centre: ShiftDelay::new(rx * t),
            row2_a: (0..l)
                .map(|_| PrefixWindow::new(rx, t, wa2, cd == 1))
                .collect(),
            row2_b: (0..l)
                .map(|_| PrefixWindow::new(rx, t, wb2, cd == 1))
                .collect(),
            en_e: Default::default(),
            ni: Default::default(),
            i16: Default::default(),
            ni_sum: stage(8),
            ve: stage(OUTPUT_LATENCY),
            sofe: stage(OUTPUT_LATENCY),
            eole: stage(OUTPUT_LATENCY),
            phe: stage(OUTPUT_LATENCY),
            outs: (0..l)
                .map(|_| OutputUnit::new(wa2, wb2, fmt.b_scale() as usize, sq, mul))
                .collect(),
            held: stage(if t == 2 { l } else { 0 }),
            last_x: Constant::new((w as u64 - 1).into()),
            last_x_m1: Constant::new((w as u64 - 2).into()),
            last_v: Constant::new(views == 2),
            last_ph: Constant::new(t == 2),
            shared: Constant::new(t == 2),
            two_views: Constant::new(views == 2),
            rows_h: Constant::new((h2 as u64).into()),
            rows_end: Constant::new(((h2 + 2 * ry - 1) as u64).into()),
            last_live_row: Constant::new((h2 as u64 - 1).into()),
            last_virt_row: Constant::new(((h2 + ry).max(1) as u64 - 1).into()),
            has_virt: Constant::new(ry > 0),
            radius_y: Constant::new((ry as u64).into()),
            two_ry: Constant::new(((2 * ry) as u64).into()),
            depth: Constant::new((d as u64).into()),
            last_xa: Constant::new((d as u64 - 1).into()),
            last_xa_m1: Constant::new((d as u64 - 2).into()),
            pmod_last: Constant::new(((hist_rows - 1) as u64).into()),
            cmod_last: Constant::new((ry as u64).into()),
            hist_size: Constant::new(((hist_rows * d) as u64 & 0xffff).into()),
            cen_size: Constant::new((((ry + 1) * d) as u64 & 0xffff).into()),
            base_last: Constant::new(((((h2 - 1) % hist_rows) * d) as u64).into()),
            base_lv_last: (0..cd)
                .map(|_| Constant::new((((hist_rows - 1) * d) as u64).into()))
                .collect(),
            base_cen_last: Constant::new(((((h2 - 1) % (ry + 1)) * d) as u64).into()),
            base_cr_first: Constant::new((((1 % (ry + 1)) * d) as u64).into()),
            base_cr_last: Constant::new(((ry * d) as u64).into()),
            kv_one: Constant::new((1u64 << p.pk.kv).into()),
            kvg_one: Constant::new((1u64 << p.pkg.kv).into()),
            // (2 ry + 1) * K on row 0: the shift-adds of its set bits.
            row_bits: (0..5)
                .map(|k| {
                    Constant::new(
                        if row_factor >> k & 1 == 1 {
                            low_mask(25)
                        } else {
                            0
                        }
                        .into(),
                    )
                })
                .collect(),
            row_shift: (0..5).map(|k| Constant::new((k as u64).into())).collect(),
            rows2_end: Constant::new(((h2 + ry - 1) as u64).into()),
            smod_last: Constant::new(((2 * ry - 1) as u64).into()),
            c2mod_last: Constant::new((ry as u64).into()),
            slot_id: (0..2 * ry)
                .map(|k| Constant::new((k as u64).into()))
                .collect(),
            ni_bits: (0..8)
                .map(|k| Constant::new(if p.n >> k & 1 == 1 { 0xffffu64 } else { 0 }.into()))
                .collect(),
            ni_shift: (0..8).map(|k| Constant::new((k as u64).into())).collect(),
            _g: l,
            _c_last: c_stages - 1,
            _single: if t == 1 { l } else { 0 },
            _pairs: if t == 2 { dmax / 2 } else { 0 },
            _odd: if t == 2 { dmax % 2 } else { 0 },
            _plan: p,
        })
    }

    /// Lanes (each serving `t` disparities).
    pub fn lanes(&self) -> usize {
        self._plan.lanes
    }
}

impl Logic for CostVolumeFilter {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self,
            clock,
            ax,
            ax_last,
            aph,
            av,
            ay,
            alive,
            avirt,
            axa,
            base_new,
            base_cw,
            base_cr,
            pmod,
            cmod,
            ie,
            ko,
            ko_g,
            spare_col_g,
            spare_i,
            spare_sof,
            bph,
            bsof,
            vb,
            sofb,
            ib,
            x2,
            x2_last,
            y2,
            smod,
            base2_w,
            c2mod,
            base2_r,
            dph,
            dsof,
            vd,
            sofd,
            eold,
            phd,
            id
        );
        self.history.clock.next = self.clock.val();
        for k in 0..self._cd {
            self.base_lv[k].clock.next = self.clock.val();
            self.base_lv[k].d.next = self.base_lv[k].q.val();
        }
        self.colsums.clock.next = self.clock.val();
        self.centre1.clock.next = self.clock.val();
        self.centre2.clock.next = self.clock.val();
        self.b_centre.clock.next = self.clock.val();
        self.c_late.clock.next = self.clock.val();
        self.d_centre.clock.next = self.clock.val();
        self.guidance.clock.next = self.clock.val();
        self.col_g.clock.next = self.clock.val();
        self.row1_g.clock.next = self.clock.val();
        self.row1_g.reset_n.next = self.reset_n.val();
        for k in 0..self.va.len() {
            self.va[k].clock.next = self.clock.val();
            self.row0a[k].clock.next = self.clock.val();
            self.lowa[k].clock.next = self.clock.val();
            self.virta[k].clock.next = self.clock.val();
            self.repa[k].clock.next = self.clock.val();
            self.outa[k].clock.next = self.clock.val();
            self.sofa[k].clock.next = self.clock.val();
            self.xaa[k].clock.next = self.clock.val();
            self.ia[k].clock.next = self.clock.val();
            self.va[k].d.next = self.va[k].q.val();
            self.row0a[k].d.next = self.row0a[k].q.val();
            self.lowa[k].d.next = self.lowa[k].q.val();
            self.virta[k].d.next = self.virta[k].q.val();
            self.repa[k].d.next = self.repa[k].q.val();
            self.outa[k].d.next = self.outa[k].q.val();
            self.sofa[k].d.next = self.sofa[k].q.val();
            self.xaa[k].d.next = self.xaa[k].q.val();
            self.ia[k].d.next = self.ia[k].q.val();
        }
        for k in 0..self.vc.len() {
            self.vc[k].clock.next = self.clock.val();
            self.sofc[k].clock.next = self.clock.val();
            self.row0c[k].clock.next = self.clock.val();
            self.outc[k].clock.next = self.clock.val();
            self.slotc[k].clock.next = self.clock.val();
            self.xac[k].clock.next = self.clock.val();
            self.rbc[k].clock.next = self.clock.val();
            self.wbc[k].clock.next = self.clock.val();
            self.wbc[k].d.next = self.wbc[k].q.val();
            self.vc[k].d.next = self.vc[k].q.val();
            self.sofc[k].d.next = self.sofc[k].q.val();
            self.row0c[k].d.next = self.row0c[k].q.val();
            self.outc[k].d.next = self.outc[k].q.val();
            self.slotc[k].d.next = self.slotc[k].q.val();
            self.xac[k].d.next = self.xac[k].q.val();
            self.rbc[k].d.next = self.rbc[k].q.val();
        }
        for k in 0..self.ve.len() {
            self.ve[k].clock.next = self.clock.val();
            self.sofe[k].clock.next = self.clock.val();
            self.eole[k].clock.next = self.clock.val();
            self.phe[k].clock.next = self.clock.val();
            self.ve[k].d.next = self.ve[k].q.val();
            self.sofe[k].d.next = self.sofe[k].q.val();
            self.eole[k].d.next = self.eole[k].q.val();
            self.phe[k].d.next = self.phe[k].q.val();
        }
        for k in 0..self.held.len() {
            self.held[k].clock.next = self.clock.val();
            self.held[k].d.next = self.held[k].q.val();
        }
        for k in 0..self.col2_ram.len() {
            self.col2_ram[k].clock.next = self.clock.val();
        }

        // ================= enables, from the output back =================
        // (`rtl::stall`: the controller's copy here; each group of lanes
        // computes its own from copies of the same state, at the end.)
        // C's last stage leaves for D, or is dropped when it is above row ry.
        self.c_valid.next = false;
        self.c_out.next = false;
        self.c_sof.next = false;
        for k in self._c_last..(self._c_last + 1) {
            self.c_valid.next = self.vc[k].q.val();
            self.c_out.next = self.outc[k].q.val();
            self.c_sof.next = self.sofc[k].q.val();
        }
        // The controller's copy of the enables (and of the row passes' entry
        // flags), and the row buffers' copy.
        self.en_e.next = false;
        self.en_d.next = false;
        self.fire_d.next = false;
        self.en_c.next = false;
        self.en_b.next = false;
        self.fire_b.next = false;
        self.en_a.next = false;
        self.b_zero.next = false;
        self.b_out.next = false;
        self.b_first.next = false;
        self.d_zero.next = false;
        self.d_out.next = false;
        self.d_first.next = false;
        self.d_last.next = false;
        self.a_spare.next = false;
        for g in self._gc..(self._gc + 1) {
            self.a_spare.next = self.stall[g].a_spare.val();
            self.en_e.next = self.stall[g].en_e.val();
            self.en_d.next = self.stall[g].en_d.val();
            self.fire_d.next = self.stall[g].fire_d.val();
            self.en_c.next = self.stall[g].en_c.val();
            self.en_b.next = self.stall[g].en_b.val();
            self.fire_b.next = self.stall[g].fire_b.val();
            self.en_a.next = self.stall[g].en_a.val();
            self.b_zero.next = self.stall[g].b_zero.val();
            self.b_out.next = self.stall[g].b_out.val();
            self.b_first.next = self.stall[g].b_first.val();
            self.d_zero.next = self.stall[g].d_zero.val();
            self.d_out.next = self.stall[g].d_out.val();
            self.d_first.next = self.stall[g].d_first.val();
            self.d_last.next = self.stall[g].d_last.val();
        }
        self.en_a_s.next = false;
        self.fire_b_s.next = false;
        self.en_c_s.next = false;
        self.b_replay_s.next = false;
        self.b_phase_s.next = false;
        self.b_last_s.next = false;
        self.b_first_s.next = false;
        self.a_spare_s.next = false;
        for g in self._gs..(self._gs + 1) {
            self.a_spare_s.next = self.stall[g].a_spare.val();
            self.en_a_s.next = self.stall[g].en_a.val();
            self.fire_b_s.next = self.stall[g].fire_b.val();
            self.en_c_s.next = self.stall[g].en_c.val();
            self.b_replay_s.next = self.stall[g].b_replay.val();
            self.b_phase_s.next = self.stall[g].b_phase.val();
            self.b_last_s.next = self.stall[g].b_last.val();
            self.b_first_s.next = self.stall[g].b_first.val();
        }

        // Each lane's enables and flags, from its copy.
        for l in 0..self._own {
            self.lane_en_a[l].next = self.stall[l].en_a.val();
            self.lane_fire_b[l].next = self.stall[l].fire_b.val();
            self.lane_b_replay[l].next = self.stall[l].b_replay.val();
            self.lane_b_phase[l].next = self.stall[l].b_phase.val();
            self.lane_b_last[l].next = self.stall[l].b_last.val();
            self.lane_b_first[l].next = self.stall[l].b_first.val();
            self.lane_en_c[l].next = self.stall[l].en_c.val();
            self.lane_fire_d[l].next = self.stall[l].fire_d.val();
            self.lane_d_replay[l].next = self.stall[l].d_replay.val();
            self.lane_d_phase[l].next = self.stall[l].d_phase.val();
            self.lane_d_last[l].next = self.stall[l].d_last.val();
            self.lane_d_first[l].next = self.stall[l].d_first.val();
            self.lane_en_e[l].next = self.stall[l].en_e.val();
            self.lane_e_hold[l].next = self.stall[l].e_hold.val();
            self.lane_a_spare[l].next = self.stall[l].a_spare.val();
        }
        for k in 0..self._cd {
            for l in 0..self._own {
                self.lane_c_spare[l].next = self.stall[l].c_spare[k].val();
            }
            for g in self._gc..(self._gc + 1) {
                self.c_spare[k].next = self.stall[g].c_spare[k].val();
            }
        }
        for l in 0..self._shared {
            self.lane_en_a[l].next = self.stall[l / 4].en_a.val();
            self.lane_fire_b[l].next = self.stall[l / 4].fire_b.val();
            self.lane_b_replay[l].next = self.stall[l / 4].b_replay.val();
            self.lane_b_phase[l].next = self.stall[l / 4].b_phase.val();
            self.lane_b_last[l].next = self.stall[l / 4].b_last.val();
            self.lane_b_first[l].next = self.stall[l / 4].b_first.val();
            self.lane_en_c[l].next = self.stall[l / 4].en_c.val();
            self.lane_fire_d[l].next = self.stall[l / 4].fire_d.val();
            self.lane_d_replay[l].next = self.stall[l / 4].d_replay.val();
            self.lane_d_phase[l].next = self.stall[l / 4].d_phase.val();
            self.lane_d_last[l].next = self.stall[l / 4].d_last.val();
            self.lane_d_first[l].next = self.stall[l / 4].d_first.val();
            self.lane_en_e[l].next = self.stall[l / 4].en_e.val();
            self.lane_e_hold[l].next = self.stall[l / 4].e_hold.val();
            self.lane_a_spare[l].next = self.stall[l / 4].a_spare.val();
        }

        // ================= segment A: first pass, columns ================
        // The p history's output register moves with segment A.
        self.history.read_ce.next = self.en_a_s.val();
        self.cx.next = self.ax.q.val();
        self.cph.next = self.aph.q.val();
        self.cv.next = self.av.q.val();
        self.cy.next = self.ay.q.val();
        self.cxa.next = self.axa.q.val();
        self.c_new.next = self.base_new.q.val();
        self.c_cw.next = self.base_cw.q.val();
        self.c_pm.next = self.pmod.q.val();
        self.c_cm.next = self.cmod.q.val();
        self.c_crb.next = self.base_cr.q.val();
        for k in 0..self._cd {
            self.c_lv[k].next = self.base_lv[k].q.val();
        }
        self.live.next = self.alive.q.val();
        // A frame start resynchronises the position (live rows only).
        self.resync.next =
            self.live.val() && self.in_valid.val() && self.in_sof.val() && !self.aph.q.val();
        if self.resync.val() {
            self.cx.next = 0.into();
            self.cph.next = false;
            self.cv.next = false;
            self.cy.next = 0.into();
            self.cxa.next = 0.into();
            self.c_new.next = 0.into();
            self.c_cw.next = 0.into();
            self.c_pm.next = 0.into();
            self.c_cm.next = 0.into();
            self.c_crb.next = self.base_cr_first.val();
            for k in 0..self._cd {
                self.c_lv[k].next = self.depth.val();
            }
        }
        // (A resync happens on live rows only, so virt does not depend on it.)
        self.virt.next = self.avirt.q.val();
        self.rep.next = !self.live.val() && !self.virt.val();
        self.issue.next = self.en_a.val() && (self.in_valid.val() || !self.live.val());
        self.issue_s.next = self.en_a_s.val() && (self.in_valid.val() || !self.live.val());
        self.in_ready.next =
            self.en_a.val() && self.live.val() && (self.cph.val() == self.last_ph.val());
        // (y - ry) mod (ry + 1) = (y + 1) mod (ry + 1): the centre row's slot,
        // base_cr (the last real row's on the repeated rows). A resync
        // restarts at row 0, column 0 (a resync is on a live row, never a
        // repeated one).
        self.cr_base.next = self.base_cr.q.val();
        if self.rep.val() {
            self.cr_base.next = self.base_cen_last.val();
        }
        self.centre_r.next = self.cr_base.val() + self.axa.q.val();

        // The p history has one writing port. Port A writes every new row
        // into its slot. On a Xilinx part it reads the slot first: the
        // leaving row once the window is inside the frame (below the frame
        // it only reads); port B reads row 0 while the window reaches above
        // the frame (the leaving row is row 0 there) and the last real row
        // below it. On an ECP5 (a spare slot) port B reads the leaving row
        // (row 0's above the frame) and port A only writes, or reads the
        // last real row below the frame: no port reads the word A writes.
        self.history.a_enable.next = self.issue_s.val() && !self.rep.val();
        self.history.a_write.next = self.live.val();
        self.hist_new.next = self.base_new.q.val() + self.axa.q.val();
        self.hist_last.next = self.base_last.val() + self.axa.q.val();
        self.centre_w.next = self.base_cw.q.val() + self.axa.q.val();
        self.history.a_address.next = self.hist_new.val();
        for _k in 0..self._cd {
            if self.virt.val() {
                self.history.a_address.next = self.hist_last.val();
            }
        }
        if self.resync.val() {
            self.history.a_address.next = 0.into();
        }
        for _k in self._cd..1 {
            self.history.b_enable.next = self.issue_s.val()
                && ((self.live.val()
                    && !self.resync.val()
                    && (self.ay.q.val() != 0)
                    && (self.ay.q.val() <= self.two_ry.val()))
                    || self.virt.val());
            // Row 0's slot is slot 0: its address is the column's.
            self.history.b_address.next = self.axa.q.val();
            if self.virt.val() {
                self.history.b_address.next = self.hist_last.val();
            }
            if self.resync.val() {
                self.history.b_address.next = 0.into();
            }
        }
        // On an ECP5 port B reads on every beat: its data is taken only on
        // the rows that need it, and a row compare before 16 block RAMs'
        // enables was the preset's routed critical path. A resync is row 0,
        // column 0: B reads slot 1, not the word A writes.
        for k in 0..self._cd {
            self.hist_leave[k].next = self.base_lv[k].q.val() + self.axa.q.val();
            self.history.b_enable.next = self.issue_s.val();
            self.history.b_address.next = self.hist_leave[k].val();
            if self.resync.val() {
                self.history.b_address.next = self.depth.val();
            }
        }
        // The centre rows' I: written at y, read for the centre y - ry.
        self.centre1.write_enable.next = self.issue_s.val() && self.live.val();
        self.centre1.write_address.next = self.centre_w.val();
        if self.resync.val() {
            self.centre1.write_address.next = 0.into();
        }
        self.centre1.wd[0].next = bit_cast::<LANE_PORT_BITS, 8>(self.in_i.val());
        self.centre1.read_enable.next = self.issue_s.val();
        self.centre1.read_address.next = self.centre_r.val();
        if self.resync.val() {
            self.centre1.read_address.next = self.base_cr_first.val();
        }

        // The guidance lane's history reads: the last real row's I (below
        // the frame) and the leaving row's I, at stage 2 (the history's
        // output register).
        self.g_last.next = 0.into();
        self.g_old.next = 0.into();
        for g in self._g..(self._g + 1) {
            for _k in self._cd..1 {
                self.g_last.next = self.history.b_rd[g].val().get_bits::<8>(0);
                self.g_old.next = self.history.a_rd[g].val().get_bits::<8>(0);
                if self.lowa[1].q.val() {
                    self.g_old.next = self.history.b_rd[g].val().get_bits::<8>(0);
                }
            }
            for _k in 0..self._cd {
                self.g_last.next = self.history.a_rd[g].val().get_bits::<8>(0);
                self.g_old.next = self.history.b_rd[g].val().get_bits::<8>(0);
            }
        }
        // Stage 2: the shared multiplicands. Entering: 2^kv + I (times
        // 2 ry + 1 on row 0, 0 on the repeated rows); leaving (stage 3):
        // -(2^kv + I_old), 0 on row 0 and the repeated rows.
        self.i_new.next = self.ie.q.val();
        if self.virta[1].q.val() {
            self.i_new.next = self.g_last.val();
        }
        self.k_new.next = self.kv_one.val() + bit_cast::<25, 8>(self.i_new.val());
        self.k_new_g.next = self.kvg_one.val() + bit_cast::<25, 8>(self.i_new.val());
        // Row 0: (2 ry + 1) K as the sum of K's shifts by the factor's set bits.
        // (Row 0 is never below the frame, so its I is the entering one.)
        self.k_base.next = self.kv_one.val() + bit_cast::<25, 8>(self.ie.q.val());
        self.k_base_g.next = self.kvg_one.val() + bit_cast::<25, 8>(self.ie.q.val());
        self.k_sum[0].next = self.k_base.val() & self.row_bits[0].val();
        self.k_sum_g[0].next = self.k_base_g.val() & self.row_bits[0].val();
        for k in 1..self.row_bits.len() {
            self.k_sum[k].next = self.k_sum[k - 1].val()
                + ((self.k_base.val() << self.row_shift[k].val()) & self.row_bits[k].val());
            self.k_sum_g[k].next = self.k_sum_g[k - 1].val()
                + ((self.k_base_g.val() << self.row_shift[k].val()) & self.row_bits[k].val());
        }
        if self.row0a[1].q.val() {
            self.k_new.next = self.k_sum[4].val();
            self.k_new_g.next = self.k_sum_g[4].val();
        }
        if self.repa[1].q.val() {
            self.k_new.next = 0.into();
            self.k_new_g.next = 0.into();
        }
        self.k_old.next = (!(self.kv_one.val() + bit_cast::<25, 8>(self.g_old.val()))) + 1;
        self.k_old_g.next = (!(self.kvg_one.val() + bit_cast::<25, 8>(self.g_old.val()))) + 1;
        if self.row0a[1].q.val() || self.repa[1].q.val() {
            self.k_old.next = 0.into();
            self.k_old_g.next = 0.into();
        }
        // Lanes: lane l takes disparity l (t = 1), or 2l and 2l + 1 in a
        // sample's two beats (t = 2).
        for l in 0..self.col.len() {
            self.col[l].clock.next = self.clock.val();
            self.col[l].en.next = self.lane_en_a[l].val();
            self.col[l].hi.next = self.cph.val();
            self.history.wd[l].next = self.col[l].p_write.val();
            self.col[l].virt.next = self.virta[1].q.val();
            for _k in self._cd..1 {
                self.col[l].p_last.next = self.history.b_rd[l].val();
                self.col[l].p_leaving.next = self.history.a_rd[l].val();
                self.col[l].leaving_row0.next = self.lowa[1].q.val();
            }
            for _k in 0..self._cd {
                self.col[l].p_last.next = self.history.a_rd[l].val();
                self.col[l].p_leaving.next = self.history.b_rd[l].val();
                self.col[l].leaving_row0.next = false;
            }
            self.col[l].none_leaving.next = self.row0a[1].q.val();
            self.col[l].k_new.next = signed_cast(self.k_new.val());
            self.col[l].k_old.next = signed_cast(self.ko.q.val());
            self.col[l].sum_read.next = self.colsums.rd[l].val();
            self.col[l].sum_read_hi.next = self.colsums.rd_hi[l].val();
            self.col[l].sum_bank.next = self.colsums.rd_bank.val();
            self.col[l].row0.next = self.row0a[2].q.val();
            self.colsums.wd[l].next = self.col[l].sum_write.val();
        }
        for l in 0..self._single {
            self.col[l].cost_lo.next = self.in_cost[l].val();
            self.col[l].cost_hi.next = 0.into();
        }
        for l in 0..self._pairs {
            self.col[l].cost_lo.next = self.in_cost[2 * l].val();
            self.col[l].cost_hi.next = self.in_cost[2 * l + 1].val();
        }
        for l in self._pairs..(self._pairs + self._odd) {
            self.col[l].cost_lo.next = self.in_cost[2 * l].val();
            self.col[l].cost_hi.next = 0.into();
        }
        // The guidance lane: p = I.
        self.col_g.en.next = self.en_a_s.val();
        self.col_g.hi.next = false;
        self.col_g.cost_lo.next = self.in_i.val();
        self.col_g.cost_hi.next = 0.into();
        self.col_g.virt.next = self.virta[1].q.val();
        self.col_g.k_new.next = signed_cast(self.k_new_g.val());
        self.col_g.k_old.next = signed_cast(self.ko_g.q.val());
        self.col_g.row0.next = self.row0a[2].q.val();
        self.col_g.sum_bank.next = self.colsums.rd_bank.val();
        for g in self._g..(self._g + 1) {
            self.history.wd[g].next = self.col_g.p_write.val();
            for _k in self._cd..1 {
                self.col_g.p_last.next = self.history.b_rd[g].val();
                self.col_g.p_leaving.next = self.history.a_rd[g].val();
                self.col_g.leaving_row0.next = self.lowa[1].q.val();
            }
            for _k in 0..self._cd {
                self.col_g.p_last.next = self.history.a_rd[g].val();
                self.col_g.p_leaving.next = self.history.b_rd[g].val();
                self.col_g.leaving_row0.next = false;
            }
            self.col_g.none_leaving.next = self.row0a[1].q.val();
            self.col_g.sum_read.next = self.colsums.rd[g].val();
            self.col_g.sum_read_hi.next = self.colsums.rd_hi[g].val();
            self.colsums.wd[g].next = self.col_g.sum_write.val();
        }

        // Stage 2 reads the column sums (data at 3); stage 6 writes them back.
        self.colsums.read_enable.next = self.en_a_s.val();
        self.colsums.read_address.next = self.xaa[1].q.val();
        self.colsums.write_enable.next =
            self.en_a_s.val() && self.va[5].q.val() && !self.repa[5].q.val();
        self.colsums.write_address.next = self.xaa[5].q.val();

        // Position counters of segment A: beat, column, view, row.
        if self.issue.val() {
            self.aph.d.next = !self.cph.val() && self.shared.val();
            self.axa.d.next = self.cxa.val() + 1;
            if self.cxa.val() == self.last_xa.val() {
                self.axa.d.next = 0.into();
            }
            self.ax.d.next = self.cx.val();
            self.ax_last.d.next = self.ax_last.q.val() && !self.resync.val();
            self.av.d.next = self.cv.val();
            self.ay.d.next = self.cy.val();
            self.base_new.d.next = self.c_new.val();
            self.base_cw.d.next = self.c_cw.val();
            self.pmod.d.next = self.c_pm.val();
            self.cmod.d.next = self.c_cm.val();
            self.base_cr.d.next = self.c_crb.val();
            for k in 0..self._cd {
                self.base_lv[k].d.next = self.c_lv[k].val();
            }
            if self.cph.val() == self.last_ph.val() {
                self.ax.d.next = self.cx.val() + 1;
                self.ax_last.d.next = self.cx.val() == self.last_x_m1.val();
                // cx == W - 1 (a resync restarts at column 0, W >= 3).
                if self.ax_last.q.val() && !self.resync.val() {
                    // (No resync here: the positions are the registers'.)
                    self.ax.d.next = 0.into();
                    self.ax_last.d.next = false;
                    self.av.d.next = !self.av.q.val() && self.two_views.val();
                    if self.av.q.val() == self.last_v.val() {
                        // A new row: the slots move on.
                        self.ay.d.next = self.ay.q.val() + 1;
                        self.alive.d.next =
                            self.alive.q.val() && (self.ay.q.val() != self.last_live_row.val());
                        self.avirt.d.next = (self.alive.q.val()
                            && self.has_virt.val()
                            && (self.ay.q.val() == self.last_live_row.val()))
                            || (self.avirt.q.val()
                                && (self.ay.q.val() != self.last_virt_row.val()));
                        self.pmod.d.next = self.pmod.q.val() + 1;
                        self.base_new.d.next = self.base_new.q.val() + self.depth.val();
                        if self.pmod.q.val() == self.pmod_last.val() {
                            self.pmod.d.next = 0.into();
                            self.base_new.d.next = 0.into();
                        }
                        self.cmod.d.next = self.cmod.q.val() + 1;
                        self.base_cw.d.next = self.base_cw.q.val() + self.depth.val();
                        if self.cmod.q.val() == self.cmod_last.val() {
                            self.cmod.d.next = 0.into();
                            self.base_cw.d.next = 0.into();
                        }
                        self.base_cr.d.next = self.base_cr.q.val() + self.depth.val();
                        if self.base_cr.q.val() == self.base_cr_last.val() {
                            self.base_cr.d.next = 0.into();
                        }
                        // The leaving row: row 0 until the window has left
                        // it (rows 1 ..= 2 ry + 1), then a slot a row.
                        for k in 0..self._cd {
                            self.base_lv[k].d.next = self.base_lv[k].q.val() + self.depth.val();
                            if (self.base_lv[k].q.val() == self.base_lv_last[k].val())
                                || (self.ay.q.val() <= self.two_ry.val())
                            {
                                self.base_lv[k].d.next = 0.into();
                            }
                        }
                        if self.ay.q.val() == self.rows_end.val() {
                            self.ay.d.next = 0.into();
                            self.alive.d.next = true;
                            self.avirt.d.next = false;
                            self.pmod.d.next = 0.into();
                            self.base_new.d.next = 0.into();
                            self.cmod.d.next = 0.into();
                            self.base_cw.d.next = 0.into();
                            self.base_cr.d.next = self.base_cr_first.val();
                            for k in 0..self._cd {
                                self.base_lv[k].d.next = self.depth.val();
                            }
                        }
                    }
                }
            }
        }
        if self.en_a.val() {
            self.va[0].d.next = self.issue.val();
            // The row flags of cy (0 on a resync), compared on ay itself.
            self.row0a[0].d.next = self.resync.val() || (self.ay.q.val() == 0);
            self.lowa[0].d.next = self.resync.val() || (self.ay.q.val() <= self.two_ry.val());
            self.virta[0].d.next = self.virt.val();
            self.repa[0].d.next = self.rep.val();
            self.outa[0].d.next = !self.resync.val() && (self.ay.q.val() >= self.radius_y.val());
            self.sofa[0].d.next = !self.resync.val()
                && (self.ay.q.val() == self.radius_y.val())
                && (self.axa.q.val() == 0);
            self.xaa[0].d.next = self.cxa.val();
            self.ia[0].d.next = self.in_i.val();
            for k in 1..self.va.len() {
                self.va[k].d.next = self.va[k - 1].q.val();
                self.row0a[k].d.next = self.row0a[k - 1].q.val();
                self.lowa[k].d.next = self.lowa[k - 1].q.val();
                self.virta[k].d.next = self.virta[k - 1].q.val();
                self.repa[k].d.next = self.repa[k - 1].q.val();
                self.outa[k].d.next = self.outa[k - 1].q.val();
                self.sofa[k].d.next = self.sofa[k - 1].q.val();
                self.xaa[k].d.next = self.xaa[k - 1].q.val();
                self.ia[k].d.next = self.ia[k - 1].q.val();
            }
            // The centre I comes from its memory (read at stage 0).
            self.ia[1].d.next = self.centre1.rd[0].val().get_bits::<8>(0);
            self.ie.d.next = self.ia[0].q.val();
            self.ko.d.next = self.k_old.val();
            self.ko_g.d.next = self.k_old_g.val();
        }

        // ================= segment B: first pass, rows ===================
        // Entries of a sub-row: column 0 (e = 0) and rx repeats of it, the
        // columns 1 .. W-1, then rx repeats of column W-1; each entry t
        // beats. The held beat of segment A is consumed at its last use.
        // The spare loads A's last beat whenever A moves (it is empty then),
        // and B reads it while it is full.
        for l in 0..self.row1.len() {
            self.spare_col[l].clock.next = self.clock.val();
            self.spare_col[l].d.next = self.spare_col[l].q.val();
            if self.lane_en_a[l].val() {
                self.spare_col[l].d.next = self.col[l].column.val();
            }
            self.row1[l].clock.next = self.clock.val();
            self.row1[l].reset_n.next = self.reset_n.val();
            self.row1[l].take.next = self.lane_fire_b[l].val();
            self.row1[l].replay.next = self.lane_b_replay[l].val() && !self.lane_b_phase[l].val();
            self.row1[l].capture.next = self.lane_fire_b[l].val()
                && !self.lane_b_phase[l].val()
                && !self.lane_b_replay[l].val();
            self.row1[l].restart.next = self.lane_b_last[l].val();
            self.row1[l].first.next = self.lane_b_first[l].val();
            self.row1[l].d.next = self.col[l].column.val();
            for _k in self._cd..1 {
                if self.lane_a_spare[l].val() {
                    self.row1[l].d.next = self.spare_col[l].q.val();
                }
            }
            // On an ECP5 the window selects the spare's column itself, last.
            for k in 0..self._cd {
                self.row1[l].d_spare[k].next = self.spare_col[l].q.val();
                self.row1[l].spare[k].next = self.lane_a_spare[l].val();
            }
        }
        if self.en_a_s.val() {
            self.spare_col_g.d.next = self.col_g.column.val();
        }
        if self.en_a.val() {
            self.spare_i.d.next = self.ia[5].q.val();
            self.spare_sof.d.next = self.sofa[5].q.val();
        }
        self.b_i.next = self.ia[5].q.val();
        self.b_sof_in.next = self.sofa[5].q.val();
        if self.a_spare.val() {
            self.b_i.next = self.spare_i.q.val();
            self.b_sof_in.next = self.spare_sof.q.val();
        }
        self.row1_g.take.next = self.fire_b_s.val();
        self.row1_g.replay.next = self.b_replay_s.val() && !self.b_phase_s.val();
        self.row1_g.capture.next =
            self.fire_b_s.val() && !self.b_phase_s.val() && !self.b_replay_s.val();
        self.row1_g.restart.next = self.b_last_s.val();
        self.row1_g.first.next = self.b_first_s.val();
        self.row1_g.d.next = self.col_g.column.val();
        for _k in self._cd..1 {
            if self.a_spare_s.val() {
                self.row1_g.d.next = self.spare_col_g.q.val();
            }
        }
        for k in 0..self._cd {
            self.row1_g.d_spare[k].next = self.spare_col_g.q.val();
            self.row1_g.spare[k].next = self.a_spare_s.val();
        }
        self.b_centre.shift.next = self.fire_b.val();
        self.b_centre.d.next = self.b_i.val();
        if self.fire_b.val() {
            self.bph.d.next = !self.bph.q.val() && self.shared.val();
            if self.b_zero.val() && !self.bph.q.val() {
                self.bsof.d.next = self.b_sof_in.val();
            }
        }
        if self.en_b.val() {
            self.vb.d.next = self.fire_b.val() && (self.b_out.val());
            self.sofb.d.next = (self.b_first.val()) && !self.bph.q.val() && self.bsof.q.val();
            self.ib.d.next = self.b_centre.q.val();
        }

        // ================= segment C: coefficients, second pass columns ==
        // The second pass's rows: yc1 in 0 .. H + ry (the last ry repeated);
        // position of the beat entering stage 0.
        self.cx2.next = self.x2.q.val();
        self.cy2.next = self.y2.q.val();
        if self.sofb.q.val() {
            self.cx2.next = 0.into();
            self.cy2.next = 0.into();
        }
        self.guidance.en.next = self.en_c_s.val();
        self.guidance.window.next = self.row1_g.q.val();
        for l in 0..self.coef.len() {
            self.coef[l].clock.next = self.clock.val();
            self.coef[l].en.next = self.lane_en_c[l].val();
            self.coef[l].window.next = self.row1[l].q.val();
            self.coef[l].nsi.next = self.guidance.nsi.val();
            self.coef[l].big.next = self.guidance.big.val();
            self.coef[l].onehot.next = self.guidance.onehot.val();
            self.coef[l].recip.next = self.guidance.recip.val();
            self.coef[l].nsi2.next = self.guidance.nsi2.val();
            self.col2[l].clock.next = self.clock.val();
            self.col2[l].en.next = self.lane_en_c[l].val();
            self.col2[l].a.next = self.coef[l].a.val();
            self.col2[l].bs.next = self.coef[l].bs.val();
            for k in 0..self.col2_ram.len() {
                self.col2[l].rows[k].next = self.col2_ram[k].rd[l].val();
                self.col2[l].rows_hi[k].next = self.col2_ram[k].rd_hi[l].val();
                self.col2[l].rows_bank[k].next = self.col2_ram[k].rd_bank.val();
                self.col2_ram[k].wd[l].next = self.col2[l].write.val();
            }
        }
        // Row buffer k is read at stage COEF_LATENCY - 1 + k; the new row
        // replaces the oldest (all of them on row 0) after the last read.
        // (Register k holds stage k + 1, so stage 16 + k is register 15 + k.)
        // Where the buffers have an output register (ECP5, with the C-D
        // spare) the read is a stage earlier; the register moves with C.
        // No write lands between the two stages' reads: the writes are at
        // C's last stage, fewer beats behind than a row is long.
        for k in 0..self.col2_ram.len() {
            self.col2_ram[k].read_enable.next = self.en_c_s.val();
            for j in (15 - self._cd)..(16 - self._cd) {
                self.col2_ram[k].read_address.next = self.xac[k + j].q.val();
            }
            for j in 0..self._cd {
                self.col2_ram[k].read_ce[j].next = self.en_c_s.val();
            }
            self.col2_ram[k].write_enable.next = false;
            for j in self._c_last..(self._c_last + 1) {
                self.col2_ram[k].write_enable.next = self.en_c_s.val()
                    && self.vc[j].q.val()
                    && (self.row0c[j].q.val() || (self.slotc[j].q.val() == self.slot_id[k].val()));
                self.col2_ram[k].write_address.next = self.xac[j].q.val();
            }
        }
        // The centre I of the second pass: row yc1's I is written and the
        // centre yc1 - ry read in the same stage (the last but one), so the
        // pipeline's depth never races the slots, whatever the row length.
        self.c_late.shift.next = self.en_c.val();
        self.c_late.d.next = self.ib.q.val();
        self.centre2.wd[0].next = bit_cast::<LANE_PORT_BITS, 8>(self.c_late.q.val());
        self.centre2.write_enable.next = false;
        self.centre2.write_address.next = 0.into();
        self.centre2.read_enable.next = self.en_c_s.val();
        self.centre2.read_address.next = 0.into();
        for j in (self._c_last - 1)..self._c_last {
            self.centre2.write_enable.next = self.en_c_s.val() && self.vc[j].q.val();
            self.centre2.write_address.next = self.wbc[j].q.val() + self.xac[j].q.val();
            self.centre2.read_address.next = self.rbc[j].q.val() + self.xac[j].q.val();
        }
        if self.en_c.val() {
            self.vc[0].d.next = self.vb.q.val();
            // The first output of the second pass: centre row 0, yc1 = ry.
            self.sofc[0].d.next = (self.cy2.val() == self.radius_y.val()) && (self.cx2.val() == 0);
            self.row0c[0].d.next = self.cy2.val() == 0;
            self.outc[0].d.next = self.cy2.val() >= self.radius_y.val();
            self.slotc[0].d.next = self.smod.q.val();
            if self.sofb.q.val() {
                self.slotc[0].d.next = 0.into();
            }
            self.xac[0].d.next = self.cx2.val();
            // (yc1 - ry) mod (ry + 1) = (yc1 + 1) mod (ry + 1).
            self.rbc[0].d.next = self.base2_r.q.val();
            self.wbc[0].d.next = self.base2_w.q.val();
            if self.sofb.q.val() {
                self.rbc[0].d.next = self.depth.val();
                self.wbc[0].d.next = 0.into();
            }
            for k in 1..self.vc.len() {
                self.vc[k].d.next = self.vc[k - 1].q.val();
                self.sofc[k].d.next = self.sofc[k - 1].q.val();
                self.row0c[k].d.next = self.row0c[k - 1].q.val();
                self.outc[k].d.next = self.outc[k - 1].q.val();
                self.slotc[k].d.next = self.slotc[k - 1].q.val();
                self.xac[k].d.next = self.xac[k - 1].q.val();
                self.rbc[k].d.next = self.rbc[k - 1].q.val();
                self.wbc[k].d.next = self.wbc[k - 1].q.val();
            }
            if self.vb.q.val() {
                self.x2.d.next = self.cx2.val() + 1;
                self.x2_last.d.next = self.cx2.val() == self.last_xa_m1.val();
                self.y2.d.next = self.cy2.val();
                if self.sofb.q.val() {
                    self.smod.d.next = 0.into();
                    self.base2_w.d.next = 0.into();
                    self.c2mod.d.next = 1.into();
                    self.base2_r.d.next = self.depth.val();
                }
                // cx2 == D - 1 (a frame start restarts at column 0, D >= 8).
                if self.x2_last.q.val() && !self.sofb.q.val() {
                    self.x2.d.next = 0.into();
                    self.x2_last.d.next = false;
                    self.y2.d.next = self.cy2.val() + 1;
                    self.smod.d.next = self.smod.q.val() + 1;
                    if self.smod.q.val() == self.smod_last.val() {
                        self.smod.d.next = 0.into();
                    }
                    self.base2_w.d.next = self.base2_r.q.val();
                    self.c2mod.d.next = self.c2mod.q.val() + 1;
                    self.base2_r.d.next = self.base2_r.q.val() + self.depth.val();
                    if self.c2mod.q.val() == self.c2mod_last.val() {
                        self.c2mod.d.next = 0.into();
                        self.base2_r.d.next = 0.into();
                    }
                    if self.cy2.val() == self.rows2_end.val() {
                        self.y2.d.next = 0.into();
                    }
                }
            }
        }

        // ================= segment D: second pass, rows ==================
        for l in 0..self.row2_a.len() {
            self.row2_a[l].clock.next = self.clock.val();
            self.row2_b[l].clock.next = self.clock.val();
            self.row2_a[l].reset_n.next = self.reset_n.val();
            self.row2_b[l].reset_n.next = self.reset_n.val();
            self.row2_a[l].take.next = self.lane_fire_d[l].val();
            self.row2_b[l].take.next = self.lane_fire_d[l].val();
            self.row2_a[l].replay.next = self.lane_d_replay[l].val() && !self.lane_d_phase[l].val();
            self.row2_b[l].replay.next = self.lane_d_replay[l].val() && !self.lane_d_phase[l].val();
            self.row2_a[l].capture.next = self.lane_fire_d[l].val()
                && !self.lane_d_phase[l].val()
                && !self.lane_d_replay[l].val();
            self.row2_b[l].capture.next = self.lane_fire_d[l].val()
                && !self.lane_d_phase[l].val()
                && !self.lane_d_replay[l].val();
            self.row2_a[l].restart.next = self.lane_d_last[l].val();
            self.row2_b[l].restart.next = self.lane_d_last[l].val();
            self.row2_a[l].first.next = self.lane_d_first[l].val();
            self.row2_b[l].first.next = self.lane_d_first[l].val();
            self.row2_a[l].d.next = self.col2[l].sum_a.val();
            self.row2_b[l].d.next = self.col2[l].sum_bs.val();
        }
        self.d_centre.shift.next = self.fire_d.val();
        self.d_centre.d.next = self.centre2.rd[0].val().get_bits::<8>(0);
        // The C-D spare loads C's last beat whenever C moves (it is empty
        // then), and D reads it while it is full.
        for l in 0..self.spare_sum_a.len() {
            self.spare_sum_a[l].clock.next = self.clock.val();
            self.spare_sum_bs[l].clock.next = self.clock.val();
            self.spare_sum_a[l].d.next = self.spare_sum_a[l].q.val();
            self.spare_sum_bs[l].d.next = self.spare_sum_bs[l].q.val();
            if self.lane_en_c[l].val() {
                self.spare_sum_a[l].d.next = self.col2[l].sum_a.val();
                self.spare_sum_bs[l].d.next = self.col2[l].sum_bs.val();
            }
            // The windows select the spare's sums themselves, last.
            for k in 0..self._cd {
                self.row2_a[l].d_spare[k].next = self.spare_sum_a[l].q.val();
                self.row2_b[l].d_spare[k].next = self.spare_sum_bs[l].q.val();
                self.row2_a[l].spare[k].next = self.lane_c_spare[l].val();
                self.row2_b[l].spare[k].next = self.lane_c_spare[l].val();
            }
        }
        for k in 0..self._cd {
            self.spare_i2[k].clock.next = self.clock.val();
            self.spare_sof2[k].clock.next = self.clock.val();
            self.spare_i2[k].d.next = self.spare_i2[k].q.val();
            self.spare_sof2[k].d.next = self.spare_sof2[k].q.val();
            if self.en_c.val() {
                self.spare_i2[k].d.next = self.centre2.rd[0].val().get_bits::<8>(0);
                self.spare_sof2[k].d.next = self.c_sof.val();
            }
            if self.c_spare[k].val() {
                self.d_centre.d.next = self.spare_i2[k].q.val();
                self.c_sof.next = self.spare_sof2[k].q.val();
            }
        }
        if self.fire_d.val() {
            self.dph.d.next = !self.dph.q.val() && self.shared.val();
            if self.d_zero.val() && !self.dph.q.val() {
                self.dsof.d.next = self.c_sof.val();
            }
        }
        if self.en_d.val() {
            self.vd.d.next = self.fire_d.val() && (self.d_out.val());
            // The sample's last beat carries its flags.
            self.sofd.d.next = (self.d_first.val())
                && (self.dph.q.val() == self.last_ph.val())
                && self.dsof.q.val();
            self.eold.d.next = (self.d_last.val()) && (self.dph.q.val() == self.last_ph.val());
            self.phd.d.next = self.dph.q.val();
            self.id.d.next = self.d_centre.q.val();
        }

        // ================= segment E: output ==============================
        // N * I by the set bits of N.
        self.i16.next = bit_cast::<16, 8>(self.id.q.val());
        self.ni_sum[0].next = self.i16.val() & self.ni_bits[0].val();
        for k in 1..self.ni_bits.len() {
            self.ni_sum[k].next = self.ni_sum[k - 1].val()
                + ((self.i16.val() << self.ni_shift[k].val()) & self.ni_bits[k].val());
        }
        self.ni.next = self.ni_sum[7].val();
        for l in 0..self.outs.len() {
            self.outs[l].clock.next = self.clock.val();
            self.outs[l].en.next = self.lane_en_e[l].val();
            self.outs[l].sa.next = self.row2_a[l].q.val();
            self.outs[l].sb.next = self.row2_b[l].q.val();
            self.outs[l].ni.next = self.ni.val();
        }
        for l in 0..self.held.len() {
            if self.lane_en_e[l].val() && self.lane_e_hold[l].val() {
                self.held[l].d.next = self.outs[l].q.val();
            }
        }
        for l in 0..self._single {
            self.out_q[l].next = self.outs[l].q.val();
        }
        for l in 0..self._pairs {
            self.out_q[2 * l].next = self.held[l].q.val();
            self.out_q[2 * l + 1].next = self.outs[l].q.val();
        }
        for l in self._pairs..(self._pairs + self._odd) {
            self.out_q[2 * l].next = self.held[l].q.val();
        }
        if self.en_e.val() {
            self.ve[0].d.next = self.vd.q.val();
            self.sofe[0].d.next = self.sofd.q.val();
            self.eole[0].d.next = self.eold.q.val();
            self.phe[0].d.next = self.phd.q.val();
            for k in 1..self.ve.len() {
                self.ve[k].d.next = self.ve[k - 1].q.val();
                self.sofe[k].d.next = self.sofe[k - 1].q.val();
                self.eole[k].d.next = self.eole[k - 1].q.val();
                self.phe[k].d.next = self.phe[k - 1].q.val();
            }
        }
        self.out_valid.next = self.ve[3].q.val() && (self.phe[3].q.val() || !self.shared.val());
        self.out_sof.next = self.sofe[3].q.val();
        self.out_eol.next = self.eole[3].q.val();

        // ================= reset =========================================
        if !self.reset_n.val() {
            self.ax.d.next = 0.into();
            self.ax_last.d.next = false;
            self.aph.d.next = false;
            self.av.d.next = false;
            self.ay.d.next = 0.into();
            self.alive.d.next = true;
            self.avirt.d.next = false;
            self.axa.d.next = 0.into();
            self.base_new.d.next = 0.into();
            self.base_cw.d.next = 0.into();
            self.pmod.d.next = 0.into();
            self.cmod.d.next = 0.into();
            self.base_cr.d.next = self.base_cr_first.val();
            for k in 0..self._cd {
                self.base_lv[k].d.next = self.depth.val();
            }
            for k in 0..self.va.len() {
                self.va[k].d.next = false;
                // The "leaves the segment" flags feed the enable chain too:
                // a reset keeps them out of SRLs (see phe below).
                self.outa[k].d.next = false;
            }
            self.bph.d.next = false;
            self.vb.d.next = false;
            self.x2.d.next = 0.into();
            self.x2_last.d.next = false;
            self.y2.d.next = 0.into();
            self.smod.d.next = 0.into();
            self.base2_w.d.next = 0.into();
            self.c2mod.d.next = 1.into();
            self.base2_r.d.next = self.depth.val();
            for k in 0..self.vc.len() {
                self.vc[k].d.next = false;
                self.outc[k].d.next = false;
            }
            self.dph.d.next = false;
            self.vd.d.next = false;
            for k in 0..self.ve.len() {
                self.ve[k].d.next = false;
                // Reset, so that no SRL holds the phase: out_valid starts the
                // enable chain, and an SRL's 1.5 ns clock-to-out is too slow.
                self.phe[k].d.next = false;
            }
        }
        // The enables' copies load what the registers load (after the reset).
        for copy in 0..self.stall.len() {
            self.stall[copy].clock.next = self.clock.val();
            self.stall[copy].reset_n.next = self.reset_n.val();
            self.stall[copy].out_ready.next = self.out_ready.val();
            self.stall[copy].next_state[0].next =
                self.ve[3].d.val() && (self.phe[3].d.val() || !self.shared.val());
            self.stall[copy].next_state[1].next = self.ve[3].d.val() && !self.phe[3].d.val();
            self.stall[copy].next_state[2].next = self.vd.d.val();
            self.stall[copy].next_state[3].next = false;
            self.stall[copy].next_state[4].next = false;
            for k in self._c_last..(self._c_last + 1) {
                self.stall[copy].next_state[3].next = self.vc[k].d.val();
                self.stall[copy].next_state[4].next = self.outc[k].d.val();
            }
            self.stall[copy].next_state[5].next = self.vb.d.val();
            self.stall[copy].next_state[6].next = self.va[5].d.val();
            self.stall[copy].next_state[7].next = self.outa[5].d.val();
            self.stall[copy].next_state[8].next = self.bph.d.val();
            self.stall[copy].next_state[9].next = self.dph.d.val();
        }
    }
}
