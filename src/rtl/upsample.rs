//! Stage 6: the IDWT up-sampler of the left and right disparity maps, as
//! hardware.
//!
//! Matches [`crate::model::upsample::upsample_rows`] bit for bit, for both
//! maps at once: full row `2k` = `d'(k)`; full row `2k+1` =
//! `(d'(k) + d'(k+1)) >> 1` ([`UpsampleMode::Average`](crate::config::UpsampleMode::Average), paper eq. 9), or
//! whichever of `d'(k)`, `d'(k+1)` has the half-resolution grey closest to
//! the pixel's full-resolution grey, ties to `d'(k)`
//! ([`UpsampleMode::EdgeAware`](crate::config::UpsampleMode::EdgeAware)); `d'(H2) = d'(H2-1)`, and for odd `H` the
//! last full row is a copy of `d'(H2-1)`.
//!
//! Stream: one half-resolution sample per input beat, raster order over
//! `W x H2` (`H2 = ceil(H/2)`), `in_sof` on the first (a mid-frame `in_sof`
//! abandons the frame: it restarts both sides). Average: `in_data` is a
//! [`DisparityPair`]. Edge-aware: `in_data` is an [`EdgeAwareSample`], which
//! also carries the half-resolution greys of row `k` and the full-resolution
//! greys of row `2k+1` (the only full rows that need one). Output: one
//! [`DisparityPair`] per beat over `W x H`, `out_sof`, `out_eol`.
//!
//! Rate change (ARCHITECTURE.md): half-resolution rows go into a ring of
//! three row buffers (block RAM). A writer stores row `k` in slot `k % 3` as
//! it arrives; a reader emits full rows at one sample per enabled cycle,
//! reading column `x` of row `k` (and `k + 1`) as soon as the writer has
//! stored it. The writer only stalls (`in_ready = 0`) when its next row would
//! overwrite a row the reader still needs (`k >= reader's k + 3`), and after
//! the frame's last row until the reader has emitted the frame (the tail).
//!
//! Pipeline on `en = !out_valid || out_ready`: reader step (ring read) ->
//! stage 1 (the ring's read data) -> stage 2 (the three ring words in
//! registers) -> output register (average or pick). The ring words are
//! registered before the slot mux and the adder because a block RAM's read
//! data arrives late (5.8 ns after the clock on an ECP5 DP16KD without its
//! output register). Latency: 3 enabled cycles from the read step; the first
//! output leaves 4 cycles after the first input beat. Between frames: 3 cycles (the next frame's first
//! beat is taken after the last read of the frame before).

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::disparity::DisparityPair;
use super::reg::Reg;

/// Largest supported frame width or height.
pub const MAX_DIM: usize = 4096;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum UpsampleParamError {
    #[error("up-sampler: frame size {w}x{h} outside 1..={MAX_DIM} in each dimension")]
    Size { w: usize, h: usize },
}

fn check_size(w: usize, h: usize) -> Result<(), UpsampleParamError> {
    if !(1..=MAX_DIM).contains(&w) || !(1..=MAX_DIM).contains(&h) {
        return Err(UpsampleParamError::Size { w, h });
    }
    Ok(())
}

/// One half-resolution input sample of the edge-aware up-sampler (48 bits).
///
/// | bits    | field | meaning |
/// |---------|-------|---------|
/// | `[7:0]` | `dl`  | left disparity `d'_L(x, k)` |
/// | `[15:8]`| `dr`  | right disparity `d'_R(x, k)` |
/// | `[23:16]`| `hgl` | left grey of half-resolution row `k` |
/// | `[31:24]`| `hgr` | right grey of half-resolution row `k` |
/// | `[39:32]`| `fgl` | left grey of full-resolution row `2k+1` (any value if `2k+1 = H`) |
/// | `[47:40]`| `fgr` | right grey of full-resolution row `2k+1` |
#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct EdgeAwareSample {
    pub dl: Bits<8>,
    pub dr: Bits<8>,
    pub hgl: Bits<8>,
    pub hgr: Bits<8>,
    pub fgl: Bits<8>,
    pub fgr: Bits<8>,
}

/// Packs an [`EdgeAwareSample`] into its stream word.
pub fn pack_edge_aware(dl: u8, dr: u8, hgl: u8, hgr: u8, fgl: u8, fgr: u8) -> u64 {
    [dl, dr, hgl, hgr, fgl, fgr]
        .iter()
        .enumerate()
        .map(|(k, v)| (*v as u64) << (8 * k))
        .sum()
}

/// Position control of the ring: writer (half-resolution input) and reader
/// (full-resolution output) counters, slot selection and the stall rules.
/// Every output is combinational from the registered positions, the inputs
/// and `en`; the parent registers them with its datapath.
#[derive(LogicBlock)]
pub struct UpsampleCtrl {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    /// The parent's pipeline enable.
    pub en: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    /// Ring write port: slot enables, column.
    pub we0: Signal<Out, Bit>,
    pub we1: Signal<Out, Bit>,
    pub we2: Signal<Out, Bit>,
    pub waddr: Signal<Out, Bits<13>>,
    /// Ring read column (all three slots are read at it).
    pub raddr: Signal<Out, Bits<13>>,
    /// A full-resolution sample is read this cycle.
    pub rstep: Signal<Out, Bit>,
    /// It is on an odd full row (interpolated).
    pub odd: Signal<Out, Bit>,
    /// Slots of half rows k and k' = min(k + 1, H2 - 1).
    pub sa: Signal<Out, Bits<2>>,
    pub sb: Signal<Out, Bits<2>>,
    pub sof: Signal<Out, Bit>,
    pub eol: Signal<Out, Bit>,
    // writer
    wx: Reg<Bits<13>>,
    wy: Reg<Bits<13>>,
    ws: Reg<Bits<2>>,
    cwx: Signal<Local, Bits<13>>,
    cwy: Signal<Local, Bits<13>>,
    cws: Signal<Local, Bits<2>>,
    wfree: Signal<Local, Bit>,
    wfire: Signal<Local, Bit>,
    // reader: full row ry, half row ra = ry / 2 in slot rs
    rx: Reg<Bits<13>>,
    ry: Reg<Bits<13>>,
    ra: Reg<Bits<13>>,
    /// ra + 1, kept in its own register so that the availability test
    /// compares against ra and ra + 1 in parallel (no adder before the
    /// compare on the stall path).
    ra1: Reg<Bits<13>>,
    rs: Reg<Bits<2>>,
    rs_next: Signal<Local, Bits<2>>,
    a_last: Signal<Local, Bit>,
    avail_a: Signal<Local, Bit>,
    avail_a1: Signal<Local, Bit>,
    avail: Signal<Local, Bit>,
    step: Signal<Local, Bit>,
    frame_done: Signal<Local, Bit>,
    last_x: Constant<Bits<13>>,
    last_ry: Constant<Bits<13>>,
    last_a: Constant<Bits<13>>,
    h2: Constant<Bits<13>>,
    one: Constant<Bits<13>>,
    three: Constant<Bits<13>>,
    slot1: Constant<Bits<2>>,
    slot2: Constant<Bits<2>>,
}

impl UpsampleCtrl {
    fn new(w: usize, h: usize) -> Self {
        let c = |v: usize| Constant::new((v as u64).into());
        let h2 = h.div_ceil(2);
        UpsampleCtrl {
            clock: Default::default(),
            reset_n: Default::default(),
            en: Default::default(),
            in_valid: Default::default(),
            in_sof: Default::default(),
            in_ready: Default::default(),
            we0: Default::default(),
            we1: Default::default(),
            we2: Default::default(),
            waddr: Default::default(),
            raddr: Default::default(),
            rstep: Default::default(),
            odd: Default::default(),
            sa: Default::default(),
            sb: Default::default(),
            sof: Default::default(),
            eol: Default::default(),
            wx: Default::default(),
            wy: Default::default(),
            ws: Default::default(),
            cwx: Default::default(),
            cwy: Default::default(),
            cws: Default::default(),
            wfree: Default::default(),
            wfire: Default::default(),
            rx: Default::default(),
            ry: Default::default(),
            ra: Default::default(),
            ra1: Default::default(),
            rs: Default::default(),
            rs_next: Default::default(),
            a_last: Default::default(),
            avail_a: Default::default(),
            avail_a1: Default::default(),
            avail: Default::default(),
            step: Default::default(),
            frame_done: Default::default(),
            last_x: c(w - 1),
            last_ry: c(h - 1),
            last_a: c(h2 - 1),
            h2: c(h2),
            one: c(1),
            three: c(3),
            slot1: Constant::new(1u64.into()),
            slot2: Constant::new(2u64.into()),
        }
    }
}

impl Logic for UpsampleCtrl {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, wx, wy, ws, rx, ry, ra, ra1, rs);

        // Writer. A frame start restarts it (and the reader, below).
        self.cwx.next = self.wx.q.val();
        self.cwy.next = self.wy.q.val();
        self.cws.next = self.ws.q.val();
        if self.in_sof.val() {
            self.cwx.next = 0.into();
            self.cwy.next = 0.into();
            self.cws.next = 0.into();
        }
        // Row wy goes into the slot of row wy - 3: the reader must be past
        // it (reading rows ra and ra + 1 only). wy = H2: frame stored.
        self.wfree.next = (self.wy.q.val() != self.h2.val())
            && (self.wy.q.val() < self.ra.q.val() + self.three.val());
        self.in_ready.next = self.en.val() && self.wfree.val();
        self.wfire.next = self.en.val() && self.wfree.val() && self.in_valid.val();
        self.we0.next = self.wfire.val() && (self.cws.val() == 0);
        self.we1.next = self.wfire.val() && (self.cws.val() == self.slot1.val());
        self.we2.next = self.wfire.val() && (self.cws.val() == self.slot2.val());
        self.waddr.next = self.cwx.val();
        if self.wfire.val() {
            if self.cwx.val() == self.last_x.val() {
                self.wx.d.next = 0.into();
                self.wy.d.next = self.cwy.val() + self.one.val();
                if self.cws.val() == self.slot2.val() {
                    self.ws.d.next = 0.into();
                } else {
                    self.ws.d.next = self.cws.val() + 1;
                }
            } else {
                self.wx.d.next = self.cwx.val() + self.one.val();
                self.wy.d.next = self.cwy.val();
                self.ws.d.next = self.cws.val();
            }
        }

        // Reader: full row ry needs half row ra, and for odd ry also
        // ra + 1 (ra itself at the bottom); column rx of the later one must
        // have been written in an earlier cycle.
        if self.rs.q.val() == self.slot2.val() {
            self.rs_next.next = 0.into();
        } else {
            self.rs_next.next = self.rs.q.val() + 1;
        }
        self.a_last.next = self.ra.q.val() == self.last_a.val();
        // Is the needed row (ra, or ra + 1 on an odd row above the bottom)
        // written up to column rx? Both tests run in parallel; the row's
        // parity and a_last only select.
        self.avail_a.next = (self.wy.q.val() > self.ra.q.val())
            || ((self.wy.q.val() == self.ra.q.val()) && (self.wx.q.val() > self.rx.q.val()));
        self.avail_a1.next = (self.wy.q.val() > self.ra1.q.val())
            || ((self.wy.q.val() == self.ra1.q.val()) && (self.wx.q.val() > self.rx.q.val()));
        self.avail.next = self.avail_a.val();
        if self.ry.q.val().get_bit(0) && !self.a_last.val() {
            self.avail.next = self.avail_a1.val();
        }
        self.step.next = self.en.val() && self.avail.val();
        self.frame_done.next = self.step.val()
            && (self.rx.q.val() == self.last_x.val())
            && (self.ry.q.val() == self.last_ry.val());
        self.rstep.next = self.step.val();
        self.raddr.next = self.rx.q.val();
        self.odd.next = self.ry.q.val().get_bit(0);
        self.sa.next = self.rs.q.val();
        self.sb.next = self.rs_next.val();
        if self.a_last.val() {
            self.sb.next = self.rs.q.val();
        }
        self.sof.next = (self.rx.q.val() == 0) && (self.ry.q.val() == 0);
        self.eol.next = self.rx.q.val() == self.last_x.val();
        if self.step.val() {
            if self.rx.q.val() == self.last_x.val() {
                self.rx.d.next = 0.into();
                self.ry.d.next = self.ry.q.val() + self.one.val();
                if self.ry.q.val().get_bit(0) {
                    self.ra.d.next = self.ra.q.val() + self.one.val();
                    self.ra1.d.next = self.ra1.q.val() + self.one.val();
                    self.rs.d.next = self.rs_next.val();
                }
            } else {
                self.rx.d.next = self.rx.q.val() + self.one.val();
            }
        }
        // The frame's last output read: both sides start the next frame. (The
        // writer is idle then: it stored the last row before that read.)
        if self.frame_done.val() || (self.wfire.val() && self.in_sof.val()) {
            self.rx.d.next = 0.into();
            self.ry.d.next = 0.into();
            self.ra.d.next = 0.into();
            self.ra1.d.next = self.one.val();
            self.rs.d.next = 0.into();
        }
        if self.frame_done.val() {
            self.wx.d.next = 0.into();
            self.wy.d.next = 0.into();
            self.ws.d.next = 0.into();
        }

        if !self.reset_n.val() {
            self.wx.d.next = 0.into();
            self.wy.d.next = 0.into();
            self.ws.d.next = 0.into();
            self.rx.d.next = 0.into();
            self.ry.d.next = 0.into();
            self.ra.d.next = 0.into();
            self.ra1.d.next = self.one.val();
            self.rs.d.next = 0.into();
        }
    }
}

/// The up-sampler in [`UpsampleMode::Average`](crate::config::UpsampleMode::Average): both maps, `(a + b) >> 1`.
#[derive(LogicBlock)]
pub struct UpsampleAverage {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, DisparityPair>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, DisparityPair>,
    en: Signal<Local, Bit>,
    ctrl: UpsampleCtrl,
    ring0: SimpleDualPortRam<DisparityPair, 13>,
    ring1: SimpleDualPortRam<DisparityPair, 13>,
    ring2: SimpleDualPortRam<DisparityPair, 13>,
    // stage 1: the ring's read data
    v1: Reg<Bit>,
    odd1: Reg<Bit>,
    sa1: Reg<Bits<2>>,
    sb1: Reg<Bits<2>>,
    sof1: Reg<Bit>,
    eol1: Reg<Bit>,
    // stage 2: the ring words in registers
    v2: Reg<Bit>,
    odd2: Reg<Bit>,
    sa2: Reg<Bits<2>>,
    sb2: Reg<Bits<2>>,
    sof2: Reg<Bit>,
    eol2: Reg<Bit>,
    word0: Reg<DisparityPair>,
    word1: Reg<DisparityPair>,
    word2: Reg<DisparityPair>,
    a: Signal<Local, DisparityPair>,
    b: Signal<Local, DisparityPair>,
    sum_l: Signal<Local, Bits<9>>,
    sum_r: Signal<Local, Bits<9>>,
    // output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<DisparityPair>,
    slot1: Constant<Bits<2>>,
    _w: usize,
    _h: usize,
}

impl UpsampleAverage {
    /// An averaging up-sampler for full-resolution frames of `w x h`.
    pub fn new(w: usize, h: usize) -> Result<Self, UpsampleParamError> {
        check_size(w, h)?;
        let depth = w.max(2);
        Ok(UpsampleAverage {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_data: Default::default(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_eol: Default::default(),
            out_data: Default::default(),
            en: Default::default(),
            ctrl: UpsampleCtrl::new(w, h),
            ring0: SimpleDualPortRam::new(depth),
            ring1: SimpleDualPortRam::new(depth),
            ring2: SimpleDualPortRam::new(depth),
            v1: Default::default(),
            odd1: Default::default(),
            sa1: Default::default(),
            sb1: Default::default(),
            sof1: Default::default(),
            eol1: Default::default(),
            v2: Default::default(),
            odd2: Default::default(),
            sa2: Default::default(),
            sb2: Default::default(),
            sof2: Default::default(),
            eol2: Default::default(),
            word0: Default::default(),
            word1: Default::default(),
            word2: Default::default(),
            a: Default::default(),
            b: Default::default(),
            sum_l: Default::default(),
            sum_r: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            slot1: Constant::new(1u64.into()),
            _w: w,
            _h: h,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn height(&self) -> usize {
        self._h
    }
    /// Input (half-resolution) samples per frame.
    pub fn inputs_per_frame(&self) -> usize {
        self._w * self._h.div_ceil(2)
    }
    /// Output samples per frame.
    pub fn outputs_per_frame(&self) -> usize {
        self._w * self._h
    }
}

impl Logic for UpsampleAverage {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, v1, odd1, sa1, sb1, sof1, eol1, v2, odd2, sa2, sb2, sof2, eol2, word0,
            word1, word2, ov, osof, oeol, od
        );
        self.ctrl.clock.next = self.clock.val();
        self.ring0.clock.next = self.clock.val();
        self.ring1.clock.next = self.clock.val();
        self.ring2.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.ctrl.reset_n.next = self.reset_n.val();
        // Straight from the registers, not through `en`: Verilator orders a
        // child's combinational path through this always block only when
        // the child's inputs do not come from locals the block also reads.
        self.ctrl.en.next = !self.ov.q.val() || self.out_ready.val();
        self.ctrl.in_valid.next = self.in_valid.val();
        self.ctrl.in_sof.next = self.in_sof.val();
        self.in_ready.next = self.ctrl.in_ready.val();

        self.ring0.write_enable.next = self.ctrl.we0.val();
        self.ring1.write_enable.next = self.ctrl.we1.val();
        self.ring2.write_enable.next = self.ctrl.we2.val();
        self.ring0.write_address.next = self.ctrl.waddr.val();
        self.ring1.write_address.next = self.ctrl.waddr.val();
        self.ring2.write_address.next = self.ctrl.waddr.val();
        self.ring0.write_data.next = self.in_data.val();
        self.ring1.write_data.next = self.in_data.val();
        self.ring2.write_data.next = self.in_data.val();
        // every slot is read at the reader's column; stage 1 picks two
        self.ring0.read_enable.next = self.en.val();
        self.ring1.read_enable.next = self.en.val();
        self.ring2.read_enable.next = self.en.val();
        self.ring0.read_address.next = self.ctrl.raddr.val();
        self.ring1.read_address.next = self.ctrl.raddr.val();
        self.ring2.read_address.next = self.ctrl.raddr.val();

        // stage 1: rows k (a) and k' (b) from their slots
        if self.sa2.q.val() == 0 {
            self.a.next = self.word0.q.val();
        } else if self.sa2.q.val() == self.slot1.val() {
            self.a.next = self.word1.q.val();
        } else {
            self.a.next = self.word2.q.val();
        }
        if self.sb2.q.val() == 0 {
            self.b.next = self.word0.q.val();
        } else if self.sb2.q.val() == self.slot1.val() {
            self.b.next = self.word1.q.val();
        } else {
            self.b.next = self.word2.q.val();
        }
        self.sum_l.next = bit_cast::<9, 8>(self.a.val().l) + bit_cast::<9, 8>(self.b.val().l);
        self.sum_r.next = bit_cast::<9, 8>(self.a.val().r) + bit_cast::<9, 8>(self.b.val().r);

        if self.en.val() {
            self.v1.d.next = self.ctrl.rstep.val();
            self.odd1.d.next = self.ctrl.odd.val();
            self.sa1.d.next = self.ctrl.sa.val();
            self.sb1.d.next = self.ctrl.sb.val();
            self.sof1.d.next = self.ctrl.sof.val();
            self.eol1.d.next = self.ctrl.eol.val();
            self.v2.d.next = self.v1.q.val();
            self.odd2.d.next = self.odd1.q.val();
            self.sa2.d.next = self.sa1.q.val();
            self.sb2.d.next = self.sb1.q.val();
            self.sof2.d.next = self.sof1.q.val();
            self.eol2.d.next = self.eol1.q.val();
            self.word0.d.next = self.ring0.read_data.val();
            self.word1.d.next = self.ring1.read_data.val();
            self.word2.d.next = self.ring2.read_data.val();
            self.ov.d.next = self.v2.q.val();
            self.osof.d.next = self.sof2.q.val();
            self.oeol.d.next = self.eol2.q.val();
            if self.odd2.q.val() {
                self.od.d.next.l = self.sum_l.val().get_bits::<8>(1);
                self.od.d.next.r = self.sum_r.val().get_bits::<8>(1);
            } else {
                self.od.d.next = self.a.val();
            }
        }

        if !self.reset_n.val() {
            self.v1.d.next = false;
            self.v2.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}

/// The up-sampler in `UpsampleMode::EdgeAware`: odd full rows take, per map,
/// whichever of `d'(k)`, `d'(k')` has the half-resolution grey closer to the
/// pixel's full-resolution grey (ties: `d'(k)`).
#[derive(LogicBlock)]
pub struct UpsampleEdgeAware {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, EdgeAwareSample>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, DisparityPair>,
    en: Signal<Local, Bit>,
    ctrl: UpsampleCtrl,
    ring0: SimpleDualPortRam<EdgeAwareSample, 13>,
    ring1: SimpleDualPortRam<EdgeAwareSample, 13>,
    ring2: SimpleDualPortRam<EdgeAwareSample, 13>,
    // stage 1: the ring's read data
    v1: Reg<Bit>,
    odd1: Reg<Bit>,
    sa1: Reg<Bits<2>>,
    sb1: Reg<Bits<2>>,
    sof1: Reg<Bit>,
    eol1: Reg<Bit>,
    // stage 2: the ring words in registers
    v2: Reg<Bit>,
    odd2: Reg<Bit>,
    sa2: Reg<Bits<2>>,
    sb2: Reg<Bits<2>>,
    sof2: Reg<Bit>,
    eol2: Reg<Bit>,
    word0: Reg<EdgeAwareSample>,
    word1: Reg<EdgeAwareSample>,
    word2: Reg<EdgeAwareSample>,
    a: Signal<Local, EdgeAwareSample>,
    b: Signal<Local, EdgeAwareSample>,
    // |half grey - full grey| of rows k (a) and k' (b), per view
    ea_l: Signal<Local, Bits<8>>,
    eb_l: Signal<Local, Bits<8>>,
    ea_r: Signal<Local, Bits<8>>,
    eb_r: Signal<Local, Bits<8>>,
    // output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<DisparityPair>,
    slot1: Constant<Bits<2>>,
    _w: usize,
    _h: usize,
}

impl UpsampleEdgeAware {
    /// An edge-aware up-sampler for full-resolution frames of `w x h`.
    pub fn new(w: usize, h: usize) -> Result<Self, UpsampleParamError> {
        check_size(w, h)?;
        let depth = w.max(2);
        Ok(UpsampleEdgeAware {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_data: Default::default(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_eol: Default::default(),
            out_data: Default::default(),
            en: Default::default(),
            ctrl: UpsampleCtrl::new(w, h),
            ring0: SimpleDualPortRam::new(depth),
            ring1: SimpleDualPortRam::new(depth),
            ring2: SimpleDualPortRam::new(depth),
            v1: Default::default(),
            odd1: Default::default(),
            sa1: Default::default(),
            sb1: Default::default(),
            sof1: Default::default(),
            eol1: Default::default(),
            v2: Default::default(),
            odd2: Default::default(),
            sa2: Default::default(),
            sb2: Default::default(),
            sof2: Default::default(),
            eol2: Default::default(),
            word0: Default::default(),
            word1: Default::default(),
            word2: Default::default(),
            a: Default::default(),
            b: Default::default(),
            ea_l: Default::default(),
            eb_l: Default::default(),
            ea_r: Default::default(),
            eb_r: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            slot1: Constant::new(1u64.into()),
            _w: w,
            _h: h,
        })
    }

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn height(&self) -> usize {
        self._h
    }
    /// Input (half-resolution) samples per frame.
    pub fn inputs_per_frame(&self) -> usize {
        self._w * self._h.div_ceil(2)
    }
    /// Output samples per frame.
    pub fn outputs_per_frame(&self) -> usize {
        self._w * self._h
    }
}

impl Logic for UpsampleEdgeAware {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, v1, odd1, sa1, sb1, sof1, eol1, v2, odd2, sa2, sb2, sof2, eol2, word0,
            word1, word2, ov, osof, oeol, od
        );
        self.ctrl.clock.next = self.clock.val();
        self.ring0.clock.next = self.clock.val();
        self.ring1.clock.next = self.clock.val();
        self.ring2.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.ctrl.reset_n.next = self.reset_n.val();
        // from the registers, not through `en` (see UpsampleAverage)
        self.ctrl.en.next = !self.ov.q.val() || self.out_ready.val();
        self.ctrl.in_valid.next = self.in_valid.val();
        self.ctrl.in_sof.next = self.in_sof.val();
        self.in_ready.next = self.ctrl.in_ready.val();

        self.ring0.write_enable.next = self.ctrl.we0.val();
        self.ring1.write_enable.next = self.ctrl.we1.val();
        self.ring2.write_enable.next = self.ctrl.we2.val();
        self.ring0.write_address.next = self.ctrl.waddr.val();
        self.ring1.write_address.next = self.ctrl.waddr.val();
        self.ring2.write_address.next = self.ctrl.waddr.val();
        self.ring0.write_data.next = self.in_data.val();
        self.ring1.write_data.next = self.in_data.val();
        self.ring2.write_data.next = self.in_data.val();
        self.ring0.read_enable.next = self.en.val();
        self.ring1.read_enable.next = self.en.val();
        self.ring2.read_enable.next = self.en.val();
        self.ring0.read_address.next = self.ctrl.raddr.val();
        self.ring1.read_address.next = self.ctrl.raddr.val();
        self.ring2.read_address.next = self.ctrl.raddr.val();

        if self.sa2.q.val() == 0 {
            self.a.next = self.word0.q.val();
        } else if self.sa2.q.val() == self.slot1.val() {
            self.a.next = self.word1.q.val();
        } else {
            self.a.next = self.word2.q.val();
        }
        if self.sb2.q.val() == 0 {
            self.b.next = self.word0.q.val();
        } else if self.sb2.q.val() == self.slot1.val() {
            self.b.next = self.word1.q.val();
        } else {
            self.b.next = self.word2.q.val();
        }
        // The full-resolution grey of row 2k+1 travels with half row k (a).
        if self.a.val().hgl < self.a.val().fgl {
            self.ea_l.next = self.a.val().fgl - self.a.val().hgl;
        } else {
            self.ea_l.next = self.a.val().hgl - self.a.val().fgl;
        }
        if self.b.val().hgl < self.a.val().fgl {
            self.eb_l.next = self.a.val().fgl - self.b.val().hgl;
        } else {
            self.eb_l.next = self.b.val().hgl - self.a.val().fgl;
        }
        if self.a.val().hgr < self.a.val().fgr {
            self.ea_r.next = self.a.val().fgr - self.a.val().hgr;
        } else {
            self.ea_r.next = self.a.val().hgr - self.a.val().fgr;
        }
        if self.b.val().hgr < self.a.val().fgr {
            self.eb_r.next = self.a.val().fgr - self.b.val().hgr;
        } else {
            self.eb_r.next = self.b.val().hgr - self.a.val().fgr;
        }

        if self.en.val() {
            self.v1.d.next = self.ctrl.rstep.val();
            self.odd1.d.next = self.ctrl.odd.val();
            self.sa1.d.next = self.ctrl.sa.val();
            self.sb1.d.next = self.ctrl.sb.val();
            self.sof1.d.next = self.ctrl.sof.val();
            self.eol1.d.next = self.ctrl.eol.val();
            self.v2.d.next = self.v1.q.val();
            self.odd2.d.next = self.odd1.q.val();
            self.sa2.d.next = self.sa1.q.val();
            self.sb2.d.next = self.sb1.q.val();
            self.sof2.d.next = self.sof1.q.val();
            self.eol2.d.next = self.eol1.q.val();
            self.word0.d.next = self.ring0.read_data.val();
            self.word1.d.next = self.ring1.read_data.val();
            self.word2.d.next = self.ring2.read_data.val();
            self.ov.d.next = self.v2.q.val();
            self.osof.d.next = self.sof2.q.val();
            self.oeol.d.next = self.eol2.q.val();
            self.od.d.next.l = self.a.val().dl;
            self.od.d.next.r = self.a.val().dr;
            if self.odd2.q.val() && (self.eb_l.val() < self.ea_l.val()) {
                self.od.d.next.l = self.b.val().dl;
            }
            if self.odd2.q.val() && (self.eb_r.val() < self.ea_r.val()) {
                self.od.d.next.r = self.b.val().dr;
            }
        }

        if !self.reset_n.val() {
            self.v1.d.next = false;
            self.v2.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
