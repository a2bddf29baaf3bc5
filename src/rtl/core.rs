//! The whole stereo core: AXI4-Stream video in (left and right RGB of the
//! same pixel), disparity out. The blocks follow `ARCHITECTURE.md`, in the
//! order of the paper's Fig. 4:
//!
//! frame sync -> vertical DWT -> grey + x-gradient -> cost volume (dmax CCUs)
//! -> cost-volume filter (guidance + dmax GIFUs) -> WTA (left and right maps)
//! -> IDWT up-sampling -> LR check + fill -> 3x3 median -> out.
//!
//! With `right_map = "right-guided"` a view multiplexer after the grey +
//! gradient block sends every half-resolution row twice, the second time
//! reversed with the views swapped, so the same CCUs and GIFUs filter the
//! right-guided volume in the cycles the DWT leaves idle; the WTA keeps only
//! its left (same-position) search, and a demultiplexer pairs the two maps
//! again (`rtl::viewmux`, `rtl::viewdemux`). With `upsample = "edge-aware"`
//! (right-guided only) the DWT's half- and full-resolution greys travel to
//! the up-sampler in a side channel of the demultiplexer (`rtl::greyring`).
//!
//! Ports (Xilinx AXI4-Stream video convention):
//! - `aclk`, `aresetn` (synchronous, active low, registered once inside:
//!   the blocks leave reset one cycle after `aresetn` rises, and
//!   `s_axis_video_tready` stays low until they have);
//! - `s_axis_video_*`: tdata[47:0] = {right R, B, G, left R, B, G}: each
//!   view a UG934 RGB pixel (G in its bits 7:0, B in 15:8, R in 23:16), the
//!   left view in bits 23:0 (`rtl::pixel`); tuser = start of frame, tlast =
//!   end of line;
//! - `m_axis_video_*`: tdata[7:0] = disparity, tuser on the first pixel of a
//!   frame, tlast on the last pixel of each row;
//! - `framing_errors`: the count of input beats whose `tlast` does not match
//!   the row end (set early, or clear at a row's last pixel: a `tlast` moved
//!   within a row counts two), as `model::framing` says; wraps.

use rust_hdl::prelude::*;

use super::cvc::{cost_vector_bits, Cvc, CvcParamError};
use super::disparity::DisparityPair;
use super::dwt::{DwtParamError, VerticalDwt};
use super::fifo::{pacer_depth, FifoParamError, StreamFifo};
use super::framesync::{FrameParamError, FrameSync};
use super::gif::{volume_shape, CostVolumeFilter, GifParamError};
use super::grey::SideGreys;
use super::grey_grad::{GreyGrad, GreyGradParamError, GreyGradSample};
use super::lrcheck::{LrCheckFill, LrCheckParamError};
use super::median::{Median3, MedianParamError};
use super::pack::Pack;
use super::pixel::StereoPixel;
use super::slice::RegisterSlice;
use super::upsample::{EdgeAwareSample, UpsampleAverage, UpsampleEdgeAware, UpsampleParamError};
use super::viewdemux::{ViewDemux, ViewDemuxParamError};
use super::viewmux::{ViewMux, ViewMuxParamError};
use super::wta::{q_vector_bits, WinnerTakeAll, WtaParamError};
use crate::config::{ConfigError, CoreConfig, RightMapMode, UpsampleMode};
use crate::hdl::ModuleName;
use crate::model::cost::CostParams;

#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("frame sync: {0}")]
    Frame(#[from] FrameParamError),
    #[error("DWT: {0}")]
    Dwt(#[from] DwtParamError),
    #[error("pacer: {0}")]
    Pacer(#[from] FifoParamError),
    #[error("grey/gradient: {0}")]
    GreyGrad(#[from] GreyGradParamError),
    #[error("cost volume: {0}")]
    Cvc(#[from] CvcParamError),
    #[error("cost-volume filter: {0}")]
    Gif(#[from] GifParamError),
    #[error("WTA: {0}")]
    Wta(#[from] WtaParamError),
    #[error("up-sampler: {0}")]
    Upsample(#[from] UpsampleParamError),
    #[error("LR check: {0}")]
    LrCheck(#[from] LrCheckParamError),
    #[error("median: {0}")]
    Median(#[from] MedianParamError),
    #[error("view multiplexer: {0}")]
    ViewMux(#[from] ViewMuxParamError),
    #[error("view demultiplexer: {0}")]
    ViewDemux(#[from] ViewDemuxParamError),
    #[error("internal: StereoCore vector widths do not match dmax = {dmax}")]
    VectorWidths { dmax: usize },
    #[error("the RTL generator is built for dmax in {list:?}; dmax = {dmax} needs one more line in rtl::core::with_core!")]
    UnsupportedDmax { dmax: usize, list: &'static [usize] },
}

/// The dmax values the generator is built for (each is one monomorphised core).
pub const SUPPORTED_DMAX: &[usize] = &[4, 8, 16, 20, 24, 32, 48, 60, 64, 96, 128];

/// Run `$body` with `$core` bound to a `StereoCore` for `$cfg`'s dmax.
#[macro_export]
macro_rules! with_core {
    ($cfg:expr, |$core:ident| $body:expr) => {{
        use $crate::rtl::core::{CoreError, StereoCore, SUPPORTED_DMAX};
        let cfg: &$crate::config::CoreConfig = $cfg;
        macro_rules! arm {
            ($d:expr) => {{
                #[allow(unused_mut)]
                let mut $core = StereoCore::<{ 8 * $d }, { 8 * $d + 8 }, { 16 * $d }>::new(cfg)?;
                Ok($body)
            }};
        }
        match cfg.dmax {
            4 => arm!(4),
            8 => arm!(8),
            16 => arm!(16),
            20 => arm!(20),
            24 => arm!(24),
            32 => arm!(32),
            48 => arm!(48),
            60 => arm!(60),
            64 => arm!(64),
            96 => arm!(96),
            128 => arm!(128),
            d => Err(CoreError::UnsupportedDmax {
                dmax: d,
                list: SUPPORTED_DMAX,
            }
            .into()),
        }
    }};
}

/// A stream block's header sentence: what it is, then the port contract
/// every stream block shares.
macro_rules! stream_doc {
    ($what:literal) => {
        concat!(
            $what,
            " Stream ports: valid/ready with sof/eol, outputs registered (src/rtl/ARCHITECTURE.md)."
        )
    };
}

/// The emitted modules' names: a field path of the core (indices dropped,
/// joined with `_`), the name of the block type it holds, and a header line,
/// so that the Verilog says what a module is (`core16_register_slice`), not
/// where it was first found (`core16_s_in`). The custom-Verilog primitives
/// (RAMs, DSPs, delay lines) name themselves (`hdl::named`).
pub const MODULE_FUNCTIONS: &[ModuleName] = &[
    ModuleName {
        path: "s_in",
        function: "register_slice",
        doc: "Two-entry skid buffer at a block boundary (as verilog-axis's axis_register): in_ready is a register, latency 1, no bubble; the payload passes unchanged.",
    },
    ModuleName {
        path: "sync",
        function: "frame_sync",
        doc: "Counts columns and rows against the configured frame size: completes a cut frame, drops beats outside a frame, counts misplaced tlasts. Model: model::framing::frame_beats.",
    },
    ModuleName {
        path: "dwt",
        function: "vertical_dwt",
        doc: stream_doc!("Vertical Haar approximation of each row pair (W x ceil(H/2)). Model: model::dwt::dwt_vertical. Latency: 3 enabled cycles."),
    },
    ModuleName {
        path: "pacer",
        function: "stream_fifo",
        doc: stream_doc!("FIFO that paces the DWT's row bursts into lanes shared by two disparities. Latency: 3 cycles (no bypass), one beat in and out per cycle."),
    },
    ModuleName {
        path: "grey_grad",
        function: "grey_grad",
        doc: stream_doc!("Grey level and x gradient of both views. Model: model::grey::grey_frame, gradient_x. Latency: a beat's output is registered 3 enabled cycles after beat x+1 (its gradient needs x+1) is accepted."),
    },
    ModuleName {
        path: "greys",
        function: "side_greys",
        doc: "The greys edge-aware up-sampling compares: the DWT's output pixel and the odd row's pixel, both views. Model: model::grey::grey.",
    },
    ModuleName {
        path: "greys_half_l",
        function: "grey",
        doc: "Grey level of one RGB pixel. Model: model::grey::grey.",
    },
    ModuleName {
        path: "greys_half_r",
        function: "grey",
        doc: "Grey level of one RGB pixel. Model: model::grey::grey.",
    },
    ModuleName {
        path: "greys_full_l",
        function: "grey",
        doc: "Grey level of one RGB pixel. Model: model::grey::grey.",
    },
    ModuleName {
        path: "greys_full_r",
        function: "grey",
        doc: "Grey level of one RGB pixel. Model: model::grey::grey.",
    },
    ModuleName {
        path: "viewmux",
        function: "view_mux",
        doc: stream_doc!("Turns each half-resolution row into a super-row of 2W beats: the row forward, then reversed with the views swapped, so that one cost volume, filter and WTA serve the left- and the right-guided volume."),
    },
    ModuleName {
        path: "demux",
        function: "view_demux",
        doc: stream_doc!("The inverse of view_mux after the WTA: from super-rows of 2W disparities to one (dL, dR) pair a beat, forward."),
    },
    ModuleName {
        path: "demux_side",
        function: "grey_ring",
        doc: "Line buffer of greys for the edge-aware up-sampler.",
    },
    ModuleName {
        path: "cvc",
        function: "cost_volume",
        doc: stream_doc!("Truncated colour + gradient matching cost for every disparity. Model: model::cost::cost_row. Latency: 3 enabled cycles."),
    },
    ModuleName {
        path: "cvc_ccu",
        function: "cost_unit",
        doc: "The matching cost of one disparity. Model: model::cost::cost_row (one lane).",
    },
    ModuleName {
        path: "cvf",
        function: "cost_volume_filter",
        doc: stream_doc!("Guided image filter of every disparity's cost slice, two box-filter passes over packed row buffers. Model: model::gifu::gifu, all disparities at once in model::volume."),
    },
    ModuleName {
        path: "cvf_guidance",
        function: "guidance_unit",
        doc: "Window mean and variance of the guide image and 1/(var + eps) from the ROM. Model: model::guidance::guidance_stats.",
    },
    ModuleName {
        path: "cvf_col",
        function: "column_sums",
        doc: "First pass, vertical: running column sums of p and I*p of one lane. Model: model::gifu::gifu (box sums of model::boxfilter).",
    },
    ModuleName {
        path: "cvf_col_g",
        function: "column_sums",
        doc: "First pass, vertical: running column sums of the guide. Model: model::guidance::guidance_stats.",
    },
    ModuleName {
        path: "cvf_row1",
        function: "prefix_window",
        doc: "Horizontal window sums as differences of running prefix sums. Model: model::boxfilter::box_sum.",
    },
    ModuleName {
        path: "cvf_row1_g",
        function: "prefix_window",
        doc: "Horizontal window sums as differences of running prefix sums. Model: model::boxfilter::box_sum.",
    },
    ModuleName {
        path: "cvf_coef",
        function: "coef_unit",
        doc: "The coefficients a = cov(I, p) / (var(I) + eps) and b = mean(p) - a mean(I) of one lane. Model: model::gifu::gifu. Latency: 17 enabled stages (COEF_LATENCY).",
    },
    ModuleName {
        path: "cvf_col2",
        function: "column_taps",
        doc: "Second pass, vertical: column sums of a and b of one lane. Model: model::gifu::gifu.",
    },
    ModuleName {
        path: "cvf_row2_a",
        function: "prefix_window",
        doc: "Horizontal window sums as differences of running prefix sums. Model: model::boxfilter::box_sum.",
    },
    ModuleName {
        path: "cvf_row2_b",
        function: "prefix_window",
        doc: "Horizontal window sums as differences of running prefix sums. Model: model::boxfilter::box_sum.",
    },
    ModuleName {
        path: "cvf_outs",
        function: "output_unit",
        doc: "The filtered cost q = mean(a) I + mean(b) of one lane. Model: model::gifu::gifu. Latency: 4 enabled stages (OUTPUT_LATENCY).",
    },
    ModuleName {
        path: "wta",
        function: "winner_take_all",
        doc: stream_doc!("The smallest filtered cost and its disparity (ties: the smaller d), and the diagonal minimum for the right map. Model: model::wta::argmin. Latency: ceil(log2 dmax) + 2 enabled cycles."),
    },
    ModuleName {
        path: "wta_skew",
        function: "skew_delay",
        doc: "Delays lane d by d samples, so that the diagonal of the volume (the right map) lines up.",
    },
    ModuleName {
        path: "upsample",
        function: "upsample_average",
        doc: stream_doc!("Back to full height from the half-height disparity map. Model: model::upsample::upsample_rows. Latency: 3 enabled cycles from the read step."),
    },
    ModuleName {
        path: "upsample_ea",
        function: "upsample_edge_aware",
        doc: stream_doc!("Back to full height, choosing the neighbour of the closest grey. Model: model::upsample::upsample_rows (edge-aware)."),
    },
    ModuleName {
        path: "upsample_ctrl",
        function: "upsample_ctrl",
        doc: "Position counters and line-buffer addressing of the up-sampler.",
    },
    ModuleName {
        path: "upsample_ea_ctrl",
        function: "upsample_ctrl",
        doc: "Position counters and line-buffer addressing of the up-sampler.",
    },
    ModuleName {
        path: "lrcheck",
        function: "lr_check_fill",
        doc: stream_doc!("Left-right consistency check and the fill of inconsistent pixels. Model: model::lrcheck::lr_check_fill."),
    },
    ModuleName {
        path: "median",
        function: "median3",
        doc: stream_doc!("3x3 median. Model: model::median::median. Latency: 6 enabled cycles after the step that emits a sample; output (0, 0) leaves W + 7 cycles after the first beat."),
    },
];

/// `CV` and `QV` are the widths of the cost and filtered-cost vectors
/// (`cost_vector_bits(dmax)`, `q_vector_bits(dmax)`), `CG = CV + 8` the cost
/// vector with the guidance grey below it (the CVC -> CVF slice's word);
/// [`with_core!`] picks them from the config's dmax.
///
/// Every block boundary, and both AXI4-Stream ports, has a [`RegisterSlice`]
/// (the pacer FIFO is one already): every `ready` is a register where it
/// leaves a block, so no ready path crosses a block.
#[derive(LogicBlock)]
pub struct StereoCore<const CV: usize, const CG: usize, const QV: usize> {
    pub aclk: Signal<In, Clock>,
    pub aresetn: Signal<In, Bit>,
    pub s_axis_video_tvalid: Signal<In, Bit>,
    pub s_axis_video_tready: Signal<Out, Bit>,
    pub s_axis_video_tdata: Signal<In, StereoPixel>,
    pub s_axis_video_tuser: Signal<In, Bit>,
    pub s_axis_video_tlast: Signal<In, Bit>,
    pub m_axis_video_tvalid: Signal<Out, Bit>,
    pub m_axis_video_tready: Signal<In, Bit>,
    pub m_axis_video_tdata: Signal<Out, Bits<8>>,
    pub m_axis_video_tuser: Signal<Out, Bit>,
    pub m_axis_video_tlast: Signal<Out, Bit>,
    pub framing_errors: Signal<Out, Bits<16>>,
    /// `aresetn` one clock later: the reset every block sees. No block logic
    /// starts at the reset pin (its fan-out is the whole core), and the
    /// simulator's input-driven logic stays small.
    resetn_q: DFF<Bit>,
    // Register slices, named for the block they follow.
    s_in: RegisterSlice<StereoPixel>,
    s_sync: RegisterSlice<StereoPixel>,
    s_dwt: RegisterSlice<StereoPixel>,
    s_grey_grad: RegisterSlice<GreyGradSample>,
    s_viewmux: Vec<RegisterSlice<GreyGradSample>>,
    cost_pack: Pack<8, CG>,
    s_cvc: RegisterSlice<Bits<CG>>,
    s_cvf: RegisterSlice<Bits<QV>>,
    s_wta: Vec<RegisterSlice<DisparityPair>>,
    s_up_in: RegisterSlice<EdgeAwareSample>,
    s_upsample: RegisterSlice<DisparityPair>,
    s_lrcheck: RegisterSlice<Bits<8>>,
    s_out: RegisterSlice<Bits<8>>,
    sync: FrameSync,
    dwt: VerticalDwt,
    // With 2-way guided-filter lanes: the DWT's row bursts, paced.
    pacer: Vec<StreamFifo>,
    grey_grad: GreyGrad,
    cvc: Cvc<CV>,
    cvf: CostVolumeFilter,
    q_pack: Pack<16, QV>,
    wta: WinnerTakeAll<QV>,
    upsample: Vec<UpsampleAverage>,
    lrcheck: LrCheckFill,
    median: Median3,
    // Right-guided volume: the views time-share the CVC, CVF and WTA.
    viewmux: Vec<ViewMux>,
    demux: Vec<ViewDemux>,
    // Edge-aware up-sampling: greys of the DWT's output (half-resolution)
    // and odd input row (full-resolution), left and right.
    greys: Vec<SideGreys>,
    upsample_ea: Vec<UpsampleEdgeAware>,
    // What the up-sampler sees (the WTA's or the demultiplexer's output).
    up_valid: Signal<Local, Bit>,
    up_sof: Signal<Local, Bit>,
    up_pair: Signal<Local, DisparityPair>,
    up_greys: Signal<Local, Bits<32>>,
    up_sample: Signal<Local, EdgeAwareSample>,
    up_ready: Signal<Local, Bit>,
    // The averaging up-sampler's input: the pair out of `s_up_in`.
    up_slice_pair: Signal<Local, DisparityPair>,
    side_greys: Signal<Local, Bits<32>>,
}

/// Row slots of the grey side channel. Between the DWT's output and the
/// demultiplexer's reader at most `2r + 4` rows are in flight, however the
/// output stalls: the view multiplexer's row, the two box passes' lag of `r`
/// rows each, the WTA's lag and the pipeline registers (under a row), and the
/// demultiplexer's two banks. Two rows of margin on top.
fn side_rows(radius: usize) -> usize {
    2 * radius + 6
}

impl<const CV: usize, const CG: usize, const QV: usize> StereoCore<CV, CG, QV> {
    /// The core for `cfg` (checked with `validate_for_rtl`).
    pub fn new(cfg: &CoreConfig) -> Result<Self, CoreError> {
        cfg.validate_for_rtl()?;
        if CV != cost_vector_bits(cfg.dmax) || CG != CV + 8 || QV != q_vector_bits(cfg.dmax) {
            return Err(CoreError::VectorWidths { dmax: cfg.dmax });
        }
        let (w, h) = (cfg.width, cfg.height);
        let right_guided = cfg.right_map == RightMapMode::RightGuided;
        let edge_aware = cfg.upsample == UpsampleMode::EdgeAware;
        // After the DWT one sample arrives at most every second cycle: with
        // one view, each guided-filter lane serves two disparities.
        let (_, share) = volume_shape(right_guided);
        // (An invalid part is the cost-volume filter's error, below.)
        let ecp5 = matches!(cfg.family(), Ok(crate::vendor::part::Family::Ecp5(_)));
        Ok(StereoCore {
            aclk: Default::default(),
            aresetn: Default::default(),
            s_axis_video_tvalid: Default::default(),
            s_axis_video_tready: Default::default(),
            s_axis_video_tdata: Default::default(),
            s_axis_video_tuser: Default::default(),
            s_axis_video_tlast: Default::default(),
            m_axis_video_tvalid: Default::default(),
            m_axis_video_tready: Default::default(),
            m_axis_video_tdata: Default::default(),
            m_axis_video_tuser: Default::default(),
            m_axis_video_tlast: Default::default(),
            framing_errors: Default::default(),
            resetn_q: Default::default(),
            s_in: Default::default(),
            s_sync: Default::default(),
            s_dwt: Default::default(),
            s_grey_grad: Default::default(),
            s_viewmux: if right_guided {
                vec![Default::default()]
            } else {
                vec![]
            },
            cost_pack: Default::default(),
            s_cvc: Default::default(),
            s_cvf: Default::default(),
            s_wta: if right_guided {
                vec![Default::default()]
            } else {
                vec![]
            },
            s_up_in: Default::default(),
            s_upsample: Default::default(),
            s_lrcheck: Default::default(),
            s_out: Default::default(),
            sync: FrameSync::new(w, h)?,
            dwt: VerticalDwt::new(w, h)?,
            pacer: if share == 2 {
                vec![StreamFifo::new(pacer_depth(w))?]
            } else {
                vec![]
            },
            grey_grad: GreyGrad::new(w)?,
            cvc: Cvc::new(w, cfg.dmax, &CostParams::from_config(cfg))?,
            cvf: CostVolumeFilter::from_config(cfg)?,
            q_pack: Default::default(),
            wta: if right_guided {
                WinnerTakeAll::left_only(w, cfg.dmax)?
            } else {
                WinnerTakeAll::new(w, cfg.dmax)?
            },
            upsample: if edge_aware {
                vec![]
            } else {
                vec![UpsampleAverage::new(w, h)?]
            },
            lrcheck: LrCheckFill::new(w, h)?,
            median: {
                let m = Median3::new(w, h)?;
                if ecp5 {
                    m.one_compare_level()
                } else {
                    m
                }
            },
            viewmux: if right_guided {
                vec![ViewMux::new(w)?]
            } else {
                vec![]
            },
            demux: if right_guided {
                let rows = if edge_aware { side_rows(cfg.ry()) } else { 0 };
                vec![ViewDemux::new(w, rows)?]
            } else {
                vec![]
            },
            greys: if edge_aware {
                vec![SideGreys::default()]
            } else {
                vec![]
            },
            upsample_ea: if edge_aware {
                vec![UpsampleEdgeAware::new(w, h)?]
            } else {
                vec![]
            },
            up_valid: Default::default(),
            up_sof: Default::default(),
            up_pair: Default::default(),
            up_greys: Default::default(),
            up_sample: Default::default(),
            up_ready: Default::default(),
            up_slice_pair: Default::default(),
            side_greys: Default::default(),
        })
    }
}

impl<const CV: usize, const CG: usize, const QV: usize> Logic for StereoCore<CV, CG, QV> {
    #[hdl_gen]
    fn update(&mut self) {
        // Clock and reset to every block and slice.
        self.resetn_q.clock.next = self.aclk.val();
        self.resetn_q.d.next = self.aresetn.val();
        self.sync.clock.next = self.aclk.val();
        self.dwt.clock.next = self.aclk.val();
        self.grey_grad.clock.next = self.aclk.val();
        self.cvc.clock.next = self.aclk.val();
        self.cvf.clock.next = self.aclk.val();
        self.wta.clock.next = self.aclk.val();
        self.lrcheck.clock.next = self.aclk.val();
        self.median.clock.next = self.aclk.val();
        self.sync.reset_n.next = self.resetn_q.q.val();
        self.dwt.reset_n.next = self.resetn_q.q.val();
        self.grey_grad.reset_n.next = self.resetn_q.q.val();
        self.cvc.reset_n.next = self.resetn_q.q.val();
        self.cvf.reset_n.next = self.resetn_q.q.val();
        self.wta.reset_n.next = self.resetn_q.q.val();
        self.lrcheck.reset_n.next = self.resetn_q.q.val();
        self.median.reset_n.next = self.resetn_q.q.val();
        self.s_in.clock.next = self.aclk.val();
        self.s_sync.clock.next = self.aclk.val();
        self.s_dwt.clock.next = self.aclk.val();
        self.s_grey_grad.clock.next = self.aclk.val();
        self.s_cvc.clock.next = self.aclk.val();
        self.s_cvf.clock.next = self.aclk.val();
        self.s_up_in.clock.next = self.aclk.val();
        self.s_upsample.clock.next = self.aclk.val();
        self.s_lrcheck.clock.next = self.aclk.val();
        self.s_out.clock.next = self.aclk.val();
        self.s_in.reset_n.next = self.resetn_q.q.val();
        self.s_sync.reset_n.next = self.resetn_q.q.val();
        self.s_dwt.reset_n.next = self.resetn_q.q.val();
        self.s_grey_grad.reset_n.next = self.resetn_q.q.val();
        self.s_cvc.reset_n.next = self.resetn_q.q.val();
        self.s_cvf.reset_n.next = self.resetn_q.q.val();
        self.s_up_in.reset_n.next = self.resetn_q.q.val();
        self.s_upsample.reset_n.next = self.resetn_q.q.val();
        self.s_lrcheck.reset_n.next = self.resetn_q.q.val();
        self.s_out.reset_n.next = self.resetn_q.q.val();
        for i in 0..self.upsample.len() {
            self.upsample[i].clock.next = self.aclk.val();
            self.upsample[i].reset_n.next = self.resetn_q.q.val();
        }
        for i in 0..self.upsample_ea.len() {
            self.upsample_ea[i].clock.next = self.aclk.val();
            self.upsample_ea[i].reset_n.next = self.resetn_q.q.val();
        }
        for i in 0..self.viewmux.len() {
            self.viewmux[i].clock.next = self.aclk.val();
            self.viewmux[i].reset_n.next = self.resetn_q.q.val();
            self.s_viewmux[i].clock.next = self.aclk.val();
            self.s_viewmux[i].reset_n.next = self.resetn_q.q.val();
        }
        for i in 0..self.demux.len() {
            self.demux[i].clock.next = self.aclk.val();
            self.demux[i].reset_n.next = self.resetn_q.q.val();
            self.s_wta[i].clock.next = self.aclk.val();
            self.s_wta[i].reset_n.next = self.resetn_q.q.val();
        }

        // AXI4-Stream video in -> slice -> frame sync.
        self.s_in.in_valid.next = self.s_axis_video_tvalid.val();
        self.s_in.in_data.next = self.s_axis_video_tdata.val();
        self.s_in.in_sof.next = self.s_axis_video_tuser.val();
        self.s_in.in_eol.next = self.s_axis_video_tlast.val();
        // No beat is taken while the blocks are still in reset.
        self.s_axis_video_tready.next = self.s_in.in_ready.val() & self.resetn_q.q.val();
        self.sync.s_tvalid.next = self.s_in.out_valid.val();
        self.sync.s_tdata.next = self.s_in.out_data.val();
        self.sync.s_tuser.next = self.s_in.out_sof.val();
        self.sync.s_tlast.next = self.s_in.out_eol.val();
        self.s_in.out_ready.next = self.sync.s_tready.val();
        self.framing_errors.next = self.sync.tlast_errors.val();

        // frame sync -> slice -> DWT
        self.s_sync.in_valid.next = self.sync.out_valid.val();
        self.s_sync.in_sof.next = self.sync.out_sof.val();
        self.s_sync.in_eol.next = false;
        self.s_sync.in_data.next = self.sync.out_data.val();
        self.sync.out_ready.next = self.s_sync.in_ready.val();
        self.dwt.in_valid.next = self.s_sync.out_valid.val();
        self.dwt.in_sof.next = self.s_sync.out_sof.val();
        self.dwt.in_data.next = self.s_sync.out_data.val();
        self.s_sync.out_ready.next = self.dwt.in_ready.val();

        // DWT -> slice -> grey + gradient. With edge-aware up-sampling the
        // DWT's output also feeds the grey side channel (in the
        // demultiplexer), which always takes it (see `side_rows`).
        self.s_dwt.in_valid.next = self.dwt.out_valid.val();
        self.s_dwt.in_sof.next = self.dwt.out_sof.val();
        self.s_dwt.in_eol.next = self.dwt.out_eol.val();
        self.s_dwt.in_data.next = self.dwt.out_data.val();
        self.dwt.out_ready.next = self.s_dwt.in_ready.val();
        self.side_greys.next = 0.into();
        for i in 0..self.greys.len() {
            self.greys[i].half.next = self.dwt.out_data.val();
            self.greys[i].full.next = self.dwt.out_odd.val();
            self.side_greys.next = self.greys[i].greys.val();
        }
        for i in 0..self.demux.len() {
            self.demux[i].side_valid.next = self.dwt.out_valid.val() && self.s_dwt.in_ready.val();
            self.demux[i].side_sof.next = self.dwt.out_sof.val();
            self.demux[i].side_data.next = self.side_greys.val();
        }
        // (2-way lanes: through the pacer, which takes the DWT's row in a
        // burst and hands it on at the filter's rate. Its `in_ready` is a
        // register, so it needs no slice in front.)
        for i in 0..self.pacer.len() {
            self.pacer[i].clock.next = self.aclk.val();
            self.pacer[i].reset_n.next = self.resetn_q.q.val();
            self.pacer[i].in_valid.next = self.dwt.out_valid.val();
            self.pacer[i].in_sof.next = self.dwt.out_sof.val();
            self.pacer[i].in_data.next = self.dwt.out_data.val();
            self.dwt.out_ready.next = self.pacer[i].in_ready.val();
            self.s_dwt.in_valid.next = self.pacer[i].out_valid.val();
            self.s_dwt.in_sof.next = self.pacer[i].out_sof.val();
            self.s_dwt.in_eol.next = false;
            self.s_dwt.in_data.next = self.pacer[i].out_data.val();
            self.pacer[i].out_ready.next = self.s_dwt.in_ready.val();
        }
        self.grey_grad.in_valid.next = self.s_dwt.out_valid.val();
        self.grey_grad.in_sof.next = self.s_dwt.out_sof.val();
        self.grey_grad.in_data.next = self.s_dwt.out_data.val();
        self.s_dwt.out_ready.next = self.grey_grad.in_ready.val();

        // grey + gradient -> slice -> cost volume, or through the view
        // multiplexer and its slice (right-guided: each row twice, the
        // second time reversed and swapped)
        self.s_grey_grad.in_valid.next = self.grey_grad.out_valid.val();
        self.s_grey_grad.in_sof.next = self.grey_grad.out_sof.val();
        self.s_grey_grad.in_eol.next = self.grey_grad.out_eol.val();
        self.s_grey_grad.in_data.next = self.grey_grad.out_data.val();
        self.grey_grad.out_ready.next = self.s_grey_grad.in_ready.val();
        self.cvc.in_valid.next = self.s_grey_grad.out_valid.val();
        self.cvc.in_sof.next = self.s_grey_grad.out_sof.val();
        self.cvc.in_data.next = self.s_grey_grad.out_data.val();
        self.s_grey_grad.out_ready.next = self.cvc.in_ready.val();
        for i in 0..self.viewmux.len() {
            self.viewmux[i].in_valid.next = self.s_grey_grad.out_valid.val();
            self.viewmux[i].in_sof.next = self.s_grey_grad.out_sof.val();
            self.viewmux[i].in_data.next = self.s_grey_grad.out_data.val();
            self.s_grey_grad.out_ready.next = self.viewmux[i].in_ready.val();
            self.s_viewmux[i].in_valid.next = self.viewmux[i].out_valid.val();
            self.s_viewmux[i].in_sof.next = self.viewmux[i].out_sof.val();
            self.s_viewmux[i].in_eol.next = self.viewmux[i].out_eol.val();
            self.s_viewmux[i].in_data.next = self.viewmux[i].out_data.val();
            self.viewmux[i].out_ready.next = self.s_viewmux[i].in_ready.val();
            self.cvc.in_valid.next = self.s_viewmux[i].out_valid.val();
            self.cvc.in_sof.next = self.s_viewmux[i].out_sof.val();
            self.cvc.in_data.next = self.s_viewmux[i].out_data.val();
            self.s_viewmux[i].out_ready.next = self.cvc.in_ready.val();
        }

        // cost volume -> slice -> filter. The slice's word is the cost
        // vector above the guidance grey (the reference view's grey).
        self.cost_pack.parts[0].next = self.cvc.out_guide.val();
        for d in 0..self.cvf.in_cost.len() {
            self.cost_pack.parts[d + 1].next = self.cvc.out_data.val().get_bits::<8>(8 * d);
        }
        self.s_cvc.in_valid.next = self.cvc.out_valid.val();
        self.s_cvc.in_sof.next = self.cvc.out_sof.val();
        self.s_cvc.in_eol.next = self.cvc.out_eol.val();
        self.s_cvc.in_data.next = self.cost_pack.y.val();
        self.cvc.out_ready.next = self.s_cvc.in_ready.val();
        self.cvf.in_valid.next = self.s_cvc.out_valid.val();
        self.cvf.in_sof.next = self.s_cvc.out_sof.val();
        self.cvf.in_i.next = self.s_cvc.out_data.val().get_bits::<8>(0);
        for d in 0..self.cvf.in_cost.len() {
            self.cvf.in_cost[d].next = self.s_cvc.out_data.val().get_bits::<8>(8 * d + 8);
        }
        self.s_cvc.out_ready.next = self.cvf.in_ready.val();

        // filter -> slice -> WTA
        for d in 0..self.cvf.out_q.len() {
            self.q_pack.parts[d].next = self.cvf.out_q[d].val();
        }
        self.s_cvf.in_valid.next = self.cvf.out_valid.val();
        self.s_cvf.in_sof.next = self.cvf.out_sof.val();
        self.s_cvf.in_eol.next = self.cvf.out_eol.val();
        self.s_cvf.in_data.next = self.q_pack.y.val();
        self.cvf.out_ready.next = self.s_cvf.in_ready.val();
        self.wta.in_valid.next = self.s_cvf.out_valid.val();
        self.wta.in_sof.next = self.s_cvf.out_sof.val();
        self.wta.in_data.next = self.s_cvf.out_data.val();
        self.s_cvf.out_ready.next = self.wta.in_ready.val();

        // WTA (or WTA -> slice -> demultiplexer: left map row, then right
        // map row reversed, back to pairs) -> slice -> up-sampling
        self.up_valid.next = self.wta.out_valid.val();
        self.up_sof.next = self.wta.out_sof.val();
        self.up_pair.next = self.wta.out_data.val();
        self.up_greys.next = 0.into();
        self.wta.out_ready.next = self.s_up_in.in_ready.val();
        for i in 0..self.demux.len() {
            self.s_wta[i].in_valid.next = self.wta.out_valid.val();
            self.s_wta[i].in_sof.next = self.wta.out_sof.val();
            self.s_wta[i].in_eol.next = self.wta.out_eol.val();
            self.s_wta[i].in_data.next = self.wta.out_data.val();
            self.wta.out_ready.next = self.s_wta[i].in_ready.val();
            self.demux[i].in_valid.next = self.s_wta[i].out_valid.val();
            self.demux[i].in_sof.next = self.s_wta[i].out_sof.val();
            self.demux[i].in_data.next = self.s_wta[i].out_data.val();
            self.s_wta[i].out_ready.next = self.demux[i].in_ready.val();
            self.up_valid.next = self.demux[i].out_valid.val();
            self.up_sof.next = self.demux[i].out_sof.val();
            self.up_pair.next = self.demux[i].out_data.val();
            self.up_greys.next = self.demux[i].out_greys.val();
            self.demux[i].out_ready.next = self.s_up_in.in_ready.val();
        }
        self.up_sample.next.dl = self.up_pair.val().l;
        self.up_sample.next.dr = self.up_pair.val().r;
        self.up_sample.next.hgl = self.up_greys.val().get_bits::<8>(0);
        self.up_sample.next.hgr = self.up_greys.val().get_bits::<8>(8);
        self.up_sample.next.fgl = self.up_greys.val().get_bits::<8>(16);
        self.up_sample.next.fgr = self.up_greys.val().get_bits::<8>(24);
        self.s_up_in.in_valid.next = self.up_valid.val();
        self.s_up_in.in_sof.next = self.up_sof.val();
        self.s_up_in.in_eol.next = false;
        self.s_up_in.in_data.next = self.up_sample.val();
        self.up_ready.next = false;
        for i in 0..self.upsample.len() {
            self.up_ready.next = self.upsample[i].in_ready.val();
        }
        for i in 0..self.upsample_ea.len() {
            self.up_ready.next = self.upsample_ea[i].in_ready.val();
        }
        self.s_up_in.out_ready.next = self.up_ready.val();
        self.up_slice_pair.next.l = self.s_up_in.out_data.val().dl;
        self.up_slice_pair.next.r = self.s_up_in.out_data.val().dr;
        for i in 0..self.upsample.len() {
            self.upsample[i].in_valid.next = self.s_up_in.out_valid.val();
            self.upsample[i].in_sof.next = self.s_up_in.out_sof.val();
            self.upsample[i].in_data.next = self.up_slice_pair.val();
        }
        for i in 0..self.upsample_ea.len() {
            self.upsample_ea[i].in_valid.next = self.s_up_in.out_valid.val();
            self.upsample_ea[i].in_sof.next = self.s_up_in.out_sof.val();
            self.upsample_ea[i].in_data.next = self.s_up_in.out_data.val();
        }

        // up-sampling -> slice -> LR check + fill
        self.s_upsample.in_valid.next = false;
        self.s_upsample.in_sof.next = false;
        self.s_upsample.in_eol.next = false;
        self.s_upsample.in_data.next = self.up_pair.val();
        for i in 0..self.upsample.len() {
            self.s_upsample.in_valid.next = self.upsample[i].out_valid.val();
            self.s_upsample.in_sof.next = self.upsample[i].out_sof.val();
            self.s_upsample.in_eol.next = self.upsample[i].out_eol.val();
            self.s_upsample.in_data.next = self.upsample[i].out_data.val();
            self.upsample[i].out_ready.next = self.s_upsample.in_ready.val();
        }
        for i in 0..self.upsample_ea.len() {
            self.s_upsample.in_valid.next = self.upsample_ea[i].out_valid.val();
            self.s_upsample.in_sof.next = self.upsample_ea[i].out_sof.val();
            self.s_upsample.in_eol.next = self.upsample_ea[i].out_eol.val();
            self.s_upsample.in_data.next = self.upsample_ea[i].out_data.val();
            self.upsample_ea[i].out_ready.next = self.s_upsample.in_ready.val();
        }
        self.lrcheck.in_valid.next = self.s_upsample.out_valid.val();
        self.lrcheck.in_sof.next = self.s_upsample.out_sof.val();
        self.lrcheck.in_data.next = self.s_upsample.out_data.val();
        self.s_upsample.out_ready.next = self.lrcheck.in_ready.val();

        // LR check -> slice -> median
        self.s_lrcheck.in_valid.next = self.lrcheck.out_valid.val();
        self.s_lrcheck.in_sof.next = self.lrcheck.out_sof.val();
        self.s_lrcheck.in_eol.next = self.lrcheck.out_eol.val();
        self.s_lrcheck.in_data.next = self.lrcheck.out_data.val();
        self.lrcheck.out_ready.next = self.s_lrcheck.in_ready.val();
        self.median.in_valid.next = self.s_lrcheck.out_valid.val();
        self.median.in_sof.next = self.s_lrcheck.out_sof.val();
        self.median.in_data.next = self.s_lrcheck.out_data.val();
        self.s_lrcheck.out_ready.next = self.median.in_ready.val();

        // median -> slice -> AXI4-Stream video out
        self.s_out.in_valid.next = self.median.out_valid.val();
        self.s_out.in_sof.next = self.median.out_sof.val();
        self.s_out.in_eol.next = self.median.out_eol.val();
        self.s_out.in_data.next = self.median.out_data.val();
        self.median.out_ready.next = self.s_out.in_ready.val();
        self.m_axis_video_tvalid.next = self.s_out.out_valid.val();
        self.m_axis_video_tdata.next = self.s_out.out_data.val();
        self.m_axis_video_tuser.next = self.s_out.out_sof.val();
        self.m_axis_video_tlast.next = self.s_out.out_eol.val();
        self.s_out.out_ready.next = self.m_axis_video_tready.val();
    }
}

#[cfg(test)]
mod tests {
    use super::MODULE_FUNCTIONS;

    fn doc(function: &str) -> &'static str {
        MODULE_FUNCTIONS
            .iter()
            .find(|m| m.function == function)
            .map(|m| m.doc)
            .unwrap_or_else(|| panic!("no module function {function}"))
    }

    /// The latencies the module headers quote are the blocks' own constants.
    #[test]
    fn header_latencies_are_the_blocks_constants() {
        use crate::rtl::coefficients::COEF_LATENCY;
        use crate::rtl::dwt::VerticalDwt;
        use crate::rtl::fifo::StreamFifo;
        use crate::rtl::gif_output::OUTPUT_LATENCY;
        use crate::rtl::median::Median3;
        use crate::rtl::slice::RegisterSlice;
        use rust_hdl::prelude::Bits;
        let cases = [
            (
                "vertical_dwt",
                format!("Latency: {} enabled cycles", VerticalDwt::LATENCY),
            ),
            (
                "stream_fifo",
                format!("Latency: {} cycles", StreamFifo::LATENCY),
            ),
            (
                "coef_unit",
                format!("Latency: {COEF_LATENCY} enabled stages"),
            ),
            (
                "output_unit",
                format!("Latency: {OUTPUT_LATENCY} enabled stages"),
            ),
            (
                "median3",
                format!("Latency: {} enabled cycles", Median3::LATENCY),
            ),
            (
                "register_slice",
                format!("latency {}", RegisterSlice::<Bits<8>>::LATENCY),
            ),
        ];
        for (function, text) in cases {
            assert!(
                doc(function).contains(&text),
                "{function}: `{}` lacks `{text}`",
                doc(function)
            );
        }
    }
}
