//! Stage 7a: the left-right consistency check and fill, as hardware.
//!
//! Matches [`crate::model::lrcheck::lr_check_fill`] bit for bit: a pixel is
//! valid iff `x >= dL(x)` and `|dL(x) - dR(x - dL(x))| <= 1`; an invalid
//! pixel takes `min(nearest valid to the left, nearest valid to the right)`
//! in its row, the one side if only one exists, 0 if the row has none.
//!
//! Stream: one [`DisparityPair`] (dL, dR) per beat in raster order over
//! `W x H`, `in_sof` on the first (a mid-frame `in_sof` abandons the frame
//! and restarts). Output: one disparity (u8) per beat over `W x H`,
//! `out_sof`, `out_eol`.
//!
//! Three passes over each row, on three different rows at once, through a
//! ring of three row buffers (block RAM, 9-bit words):
//! 1. forward, as the row streams in: the row's dR goes into a RAM, `dR(x -
//!    dL)` is read back three cycles later (it is at or left of `x`, so it has
//!    arrived); the word `{valid, L}` is stored, `L` being the nearest valid
//!    disparity at or left of `x`, and the row's first valid column is kept
//!    in a register per slot (no left neighbour before it);
//! 2. reversed, once the row is stored: the nearest valid at or right of `x`
//!    is carried from `W - 1` down, and the filled value replaces the word in
//!    place;
//! 3. forward again, once pass 2 has finished the row: the output.
//!
//! Pass 1 writes row `y` into the slot of row `y - 3` only behind pass 3's
//! read position on that row (an interlock the schedule reaches only for
//! rows shorter than 5 pixels). The lag is two rows and 8 cycles
//! ([`LrCheckFill::LAG_CYCLES`]); a frame costs `W*H` cycles plus its tail
//! of `2W + 6` (`in_ready = 0` then), with
//! no bubble between rows.
//!
//! Everything moves on `en = !out_valid || out_ready` (RAM reads use it as
//! read enable). Every RAM uses its output register (read latency 2, see
//! [`SimpleDualPortRam::registered`]), so each pass has one stage (R, D0,
//! E0) while the word is inside the RAM. Control registers have a synchronous active-low reset.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::disparity::DisparityPair;
use super::reg::Reg;

/// Largest supported frame width or height.
pub const MAX_DIM: usize = 4096;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LrCheckParamError {
    #[error("LR check: frame size {w}x{h} outside 1..={MAX_DIM} in each dimension")]
    Size { w: usize, h: usize },
}

#[derive(LogicBlock)]
pub struct LrCheckFill {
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
    pub out_data: Signal<Out, Bits<8>>,
    en: Signal<Local, Bit>,
    flush: Signal<Local, Bit>,
    frame_done: Signal<Local, Bit>,
    // ---- pass 1, accept: position (x1, y1) in slot s1
    x1: Reg<Bits<13>>,
    y1: Reg<Bits<13>>,
    s1: Reg<Bits<2>>,
    cx1: Signal<Local, Bits<13>>,
    cy1: Signal<Local, Bits<13>>,
    cs1: Signal<Local, Bits<2>>,
    free1: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    dram: SimpleDualPortRam<Bits<8>, 13>,
    // pass 1, stage B: dR(x - dL) is read
    vb: Reg<Bit>,
    xb: Reg<Bits<13>>,
    dlb: Reg<Bits<8>>,
    sb: Reg<Bits<2>>,
    firstb: Reg<Bit>,
    lastb: Reg<Bit>,
    dl13: Signal<Local, Bits<13>>,
    // pass 1, stage R: the word is in the RAM's own register
    vr: Reg<Bit>,
    xr: Reg<Bits<13>>,
    dlr: Reg<Bits<8>>,
    sr: Reg<Bits<2>>,
    firstr: Reg<Bit>,
    lastr: Reg<Bit>,
    ger: Reg<Bit>,
    // pass 1, stage C: check, running left neighbour, write
    vc: Reg<Bit>,
    xc: Reg<Bits<13>>,
    dlc: Reg<Bits<8>>,
    sc: Reg<Bits<2>>,
    firstc: Reg<Bit>,
    lastc: Reg<Bit>,
    gec: Reg<Bit>,
    d9: Signal<Local, Bits<9>>,
    r9: Signal<Local, Bits<9>>,
    ok: Signal<Local, Bit>,
    lval: Signal<Local, Bits<8>>,
    okbit: Signal<Local, Bits<9>>,
    word1: Signal<Local, Bits<9>>,
    fvcur: Signal<Local, Bits<13>>,
    lrun: Reg<Bits<8>>,
    fvrun: Reg<Bits<13>>,
    // first valid column of the row in each slot (W: none)
    fv0: Reg<Bits<13>>,
    fv1: Reg<Bits<13>>,
    fv2: Reg<Bits<13>>,
    y1w: Reg<Bits<13>>,
    // ---- pass 2, issue: reversed, (x2, y2) in slot s2
    x2: Reg<Bits<13>>,
    y2: Reg<Bits<13>>,
    s2: Reg<Bits<2>>,
    step2: Signal<Local, Bit>,
    fvsel: Signal<Local, Bits<13>>,
    // pass 2, stage D0: the word is in the RAM's own register
    vd0: Reg<Bit>,
    xd0: Reg<Bits<13>>,
    sd0: Reg<Bits<2>>,
    firstd0: Reg<Bit>,
    hld0: Reg<Bit>,
    // pass 2, stage D: right neighbour, fill, write back
    vd: Reg<Bit>,
    xd: Reg<Bits<13>>,
    sd: Reg<Bits<2>>,
    firstd: Reg<Bit>,
    hld: Reg<Bit>,
    wordd: Signal<Local, Bits<9>>,
    lvd: Signal<Local, Bits<8>>,
    rcur: Signal<Local, Bits<8>>,
    hasr: Signal<Local, Bit>,
    fill: Signal<Local, Bits<8>>,
    rrun: Reg<Bits<8>>,
    hasrrun: Reg<Bit>,
    y2w: Reg<Bits<13>>,
    // ---- pass 3, issue: forward, (x3, y3) in slot s3
    x3: Reg<Bits<13>>,
    y3: Reg<Bits<13>>,
    s3: Reg<Bits<2>>,
    step3: Signal<Local, Bit>,
    // pass 3, stage E0: the word is in the RAM's own register
    ve0: Reg<Bit>,
    se0: Reg<Bits<2>>,
    sofe0: Reg<Bit>,
    eole0: Reg<Bit>,
    // pass 3, stage E
    ve: Reg<Bit>,
    se: Reg<Bits<2>>,
    sofe: Reg<Bit>,
    eole: Reg<Bit>,
    worde: Signal<Local, Bits<9>>,
    // output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<Bits<8>>,
    // ring slot write selection (pass 2 has the slot of its write stage)
    p2w0: Signal<Local, Bit>,
    p2w1: Signal<Local, Bit>,
    p2w2: Signal<Local, Bit>,
    ring0: SimpleDualPortRam<Bits<9>, 13>,
    ring1: SimpleDualPortRam<Bits<9>, 13>,
    ring2: SimpleDualPortRam<Bits<9>, 13>,
    last_x: Constant<Bits<13>>,
    last_y: Constant<Bits<13>>,
    rows: Constant<Bits<13>>,
    none: Constant<Bits<13>>,
    one: Constant<Bits<13>>,
    three: Constant<Bits<13>>,
    one9: Constant<Bits<9>>,
    valid_bit: Constant<Bits<9>>,
    slot1: Constant<Bits<2>>,
    slot2: Constant<Bits<2>>,
    _w: usize,
    _h: usize,
}

impl LrCheckFill {
    /// An LR check and fill for frames of `w x h` disparity pairs.
    pub fn new(w: usize, h: usize) -> Result<Self, LrCheckParamError> {
        if !(1..=MAX_DIM).contains(&w) || !(1..=MAX_DIM).contains(&h) {
            return Err(LrCheckParamError::Size { w, h });
        }
        let c = |v: usize| Constant::new((v as u64).into());
        let depth = w.max(2);
        Ok(LrCheckFill {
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
            flush: Default::default(),
            frame_done: Default::default(),
            x1: Default::default(),
            y1: Default::default(),
            s1: Default::default(),
            cx1: Default::default(),
            cy1: Default::default(),
            cs1: Default::default(),
            free1: Default::default(),
            fire: Default::default(),
            dram: SimpleDualPortRam::registered(depth),
            vb: Default::default(),
            xb: Default::default(),
            dlb: Default::default(),
            sb: Default::default(),
            firstb: Default::default(),
            lastb: Default::default(),
            dl13: Default::default(),
            vr: Default::default(),
            xr: Default::default(),
            dlr: Default::default(),
            sr: Default::default(),
            firstr: Default::default(),
            lastr: Default::default(),
            ger: Default::default(),
            vc: Default::default(),
            xc: Default::default(),
            dlc: Default::default(),
            sc: Default::default(),
            firstc: Default::default(),
            lastc: Default::default(),
            gec: Default::default(),
            d9: Default::default(),
            r9: Default::default(),
            ok: Default::default(),
            lval: Default::default(),
            okbit: Default::default(),
            word1: Default::default(),
            fvcur: Default::default(),
            lrun: Default::default(),
            fvrun: Default::default(),
            fv0: Default::default(),
            fv1: Default::default(),
            fv2: Default::default(),
            y1w: Default::default(),
            x2: Default::default(),
            y2: Default::default(),
            s2: Default::default(),
            step2: Default::default(),
            fvsel: Default::default(),
            vd0: Default::default(),
            xd0: Default::default(),
            sd0: Default::default(),
            firstd0: Default::default(),
            hld0: Default::default(),
            vd: Default::default(),
            xd: Default::default(),
            sd: Default::default(),
            firstd: Default::default(),
            hld: Default::default(),
            wordd: Default::default(),
            lvd: Default::default(),
            rcur: Default::default(),
            hasr: Default::default(),
            fill: Default::default(),
            rrun: Default::default(),
            hasrrun: Default::default(),
            y2w: Default::default(),
            x3: Default::default(),
            y3: Default::default(),
            s3: Default::default(),
            step3: Default::default(),
            ve0: Default::default(),
            se0: Default::default(),
            sofe0: Default::default(),
            eole0: Default::default(),
            ve: Default::default(),
            se: Default::default(),
            sofe: Default::default(),
            eole: Default::default(),
            worde: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            p2w0: Default::default(),
            p2w1: Default::default(),
            p2w2: Default::default(),
            ring0: SimpleDualPortRam::registered(depth),
            ring1: SimpleDualPortRam::registered(depth),
            ring2: SimpleDualPortRam::registered(depth),
            last_x: c(w - 1),
            last_y: c(h - 1),
            rows: c(h),
            none: c(w),
            one: c(1),
            three: c(3),
            one9: Constant::new(1u64.into()),
            valid_bit: Constant::new(256u64.into()),
            slot1: Constant::new(1u64.into()),
            slot2: Constant::new(2u64.into()),
            _w: w,
            _h: h,
        })
    }

    /// Cycles beyond two rows from a frame's first input to its first
    /// output, with no stall.
    pub const LAG_CYCLES: usize = 8;

    pub fn width(&self) -> usize {
        self._w
    }
    pub fn height(&self) -> usize {
        self._h
    }
    /// Output samples per frame.
    pub fn outputs_per_frame(&self) -> usize {
        self._w * self._h
    }
}

impl Logic for LrCheckFill {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(
            self, clock, x1, y1, s1, vb, xb, dlb, sb, firstb, lastb, vr, xr, dlr, sr, firstr,
            lastr, ger, vc, xc, dlc, sc, firstc, lastc, gec, lrun, fvrun, fv0, fv1, fv2, y1w, x2,
            y2, s2, vd0, xd0, sd0, firstd0, hld0, vd, xd, sd, firstd, hld, rrun, hasrrun, y2w, x3,
            y3, s3, ve0, se0, sofe0, eole0, ve, se, sofe, eole, ov, osof, oeol, od
        );
        self.dram.clock.next = self.clock.val();
        self.ring0.clock.next = self.clock.val();
        self.ring1.clock.next = self.clock.val();
        self.ring2.clock.next = self.clock.val();

        self.en.next = !self.ov.q.val() || self.out_ready.val();

        // ---------------------------------------------------------- pass 1
        self.cx1.next = self.x1.q.val();
        self.cy1.next = self.y1.q.val();
        self.cs1.next = self.s1.q.val();
        if self.in_sof.val() {
            self.cx1.next = 0.into();
            self.cy1.next = 0.into();
            self.cs1.next = 0.into();
        }
        // Row y1 overwrites the slot of row y1 - 3: only where pass 3 has
        // read it. y1 = H: the frame is in, wait for it to leave.
        self.free1.next = (self.y1.q.val() != self.rows.val())
            && ((self.y1.q.val() < self.y3.q.val() + self.three.val())
                || ((self.y1.q.val() == self.y3.q.val() + self.three.val())
                    && (self.x1.q.val() < self.x3.q.val())));
        self.in_ready.next = self.en.val() && self.free1.val();
        self.fire.next = self.en.val() && self.free1.val() && self.in_valid.val();
        // A frame start drops whatever of the frame before is still inside
        // (a no-op after a complete frame).
        self.flush.next = self.fire.val() && self.in_sof.val();
        if self.fire.val() {
            if self.cx1.val() == self.last_x.val() {
                self.x1.d.next = 0.into();
                self.y1.d.next = self.cy1.val() + self.one.val();
                if self.cs1.val() == self.slot2.val() {
                    self.s1.d.next = 0.into();
                } else {
                    self.s1.d.next = self.cs1.val() + 1;
                }
            } else {
                self.x1.d.next = self.cx1.val() + self.one.val();
                self.y1.d.next = self.cy1.val();
                self.s1.d.next = self.cs1.val();
            }
        }
        // dR of the row, by column; read back at x - dL by stage B.
        self.dram.write_enable.next = self.fire.val();
        self.dram.write_address.next = self.cx1.val();
        self.dram.write_data.next = self.in_data.val().r;
        self.dl13.next = bit_cast::<13, 8>(self.dlb.q.val());
        self.dram.read_enable.next = self.en.val();
        self.dram.read_address.next = self.xb.q.val() - self.dl13.val();

        // Stage C: the check and the running left neighbour.
        self.d9.next = bit_cast::<9, 8>(self.dlc.q.val());
        self.r9.next = bit_cast::<9, 8>(self.dram.read_data.val());
        self.ok.next = self.gec.q.val()
            && (self.d9.val() <= self.r9.val() + self.one9.val())
            && (self.r9.val() <= self.d9.val() + self.one9.val());
        self.lval.next = self.lrun.q.val();
        if self.ok.val() {
            self.lval.next = self.dlc.q.val();
        }
        self.okbit.next = 0.into();
        if self.ok.val() {
            self.okbit.next = self.valid_bit.val();
        }
        self.word1.next = bit_cast::<9, 8>(self.lval.val()) | self.okbit.val();
        self.fvcur.next = self.fvrun.q.val();
        if self.firstc.q.val() || (self.fvrun.q.val() == self.none.val()) {
            if self.ok.val() {
                self.fvcur.next = self.xc.q.val();
            } else {
                self.fvcur.next = self.none.val();
            }
        }

        // ---------------------------------------------------------- pass 2
        // Row y2 is read from W - 1 down once pass 1 has stored it.
        self.step2.next = self.en.val() && (self.y2.q.val() < self.y1w.q.val());
        if self.s2.q.val() == 0 {
            self.fvsel.next = self.fv0.q.val();
        } else if self.s2.q.val() == self.slot1.val() {
            self.fvsel.next = self.fv1.q.val();
        } else {
            self.fvsel.next = self.fv2.q.val();
        }
        if self.step2.val() {
            if self.x2.q.val() == 0 {
                self.x2.d.next = self.last_x.val();
                self.y2.d.next = self.y2.q.val() + self.one.val();
                if self.s2.q.val() == self.slot2.val() {
                    self.s2.d.next = 0.into();
                } else {
                    self.s2.d.next = self.s2.q.val() + 1;
                }
            } else {
                self.x2.d.next = self.x2.q.val() - self.one.val();
            }
        }
        // Stage D: nearest valid at or right of x, and the fill.
        if self.sd.q.val() == 0 {
            self.wordd.next = self.ring0.read_data.val();
        } else if self.sd.q.val() == self.slot1.val() {
            self.wordd.next = self.ring1.read_data.val();
        } else {
            self.wordd.next = self.ring2.read_data.val();
        }
        self.lvd.next = self.wordd.val().get_bits::<8>(0);
        self.rcur.next = self.rrun.q.val();
        self.hasr.next = self.hasrrun.q.val() && !self.firstd.q.val();
        if self.wordd.val().get_bit(8) {
            self.rcur.next = self.lvd.val();
            self.hasr.next = true;
        }
        self.fill.next = 0.into();
        if self.hld.q.val() && self.hasr.val() {
            self.fill.next = self.lvd.val();
            if self.rcur.val() < self.lvd.val() {
                self.fill.next = self.rcur.val();
            }
        } else if self.hld.q.val() {
            self.fill.next = self.lvd.val();
        } else if self.hasr.val() {
            self.fill.next = self.rcur.val();
        }

        // ---------------------------------------------------------- pass 3
        self.step3.next = self.en.val() && (self.y3.q.val() < self.y2w.q.val());
        self.frame_done.next = self.step3.val()
            && (self.x3.q.val() == self.last_x.val())
            && (self.y3.q.val() == self.last_y.val());
        if self.step3.val() {
            if self.x3.q.val() == self.last_x.val() {
                self.x3.d.next = 0.into();
                self.y3.d.next = self.y3.q.val() + self.one.val();
                if self.s3.q.val() == self.slot2.val() {
                    self.s3.d.next = 0.into();
                } else {
                    self.s3.d.next = self.s3.q.val() + 1;
                }
            } else {
                self.x3.d.next = self.x3.q.val() + self.one.val();
            }
        }
        if self.se.q.val() == 0 {
            self.worde.next = self.ring0.read_data.val();
        } else if self.se.q.val() == self.slot1.val() {
            self.worde.next = self.ring1.read_data.val();
        } else {
            self.worde.next = self.ring2.read_data.val();
        }

        // ------------------------------------------------------ the ring
        // Writes: pass 2's stage D or pass 1's stage C (never the same
        // slot). Reads: pass 2's issue or pass 3's (never the same slot).
        self.p2w0.next = self.vd.q.val() && (self.sd.q.val() == 0);
        self.p2w1.next = self.vd.q.val() && (self.sd.q.val() == self.slot1.val());
        self.p2w2.next = self.vd.q.val() && (self.sd.q.val() == self.slot2.val());
        self.ring0.write_enable.next =
            self.en.val() && (self.p2w0.val() || (self.vc.q.val() && (self.sc.q.val() == 0)));
        self.ring1.write_enable.next = self.en.val()
            && (self.p2w1.val() || (self.vc.q.val() && (self.sc.q.val() == self.slot1.val())));
        self.ring2.write_enable.next = self.en.val()
            && (self.p2w2.val() || (self.vc.q.val() && (self.sc.q.val() == self.slot2.val())));
        self.ring0.write_address.next = self.xc.q.val();
        self.ring0.write_data.next = self.word1.val();
        if self.p2w0.val() {
            self.ring0.write_address.next = self.xd.q.val();
            self.ring0.write_data.next = bit_cast::<9, 8>(self.fill.val());
        }
        self.ring1.write_address.next = self.xc.q.val();
        self.ring1.write_data.next = self.word1.val();
        if self.p2w1.val() {
            self.ring1.write_address.next = self.xd.q.val();
            self.ring1.write_data.next = bit_cast::<9, 8>(self.fill.val());
        }
        self.ring2.write_address.next = self.xc.q.val();
        self.ring2.write_data.next = self.word1.val();
        if self.p2w2.val() {
            self.ring2.write_address.next = self.xd.q.val();
            self.ring2.write_data.next = bit_cast::<9, 8>(self.fill.val());
        }
        self.ring0.read_enable.next = self.en.val();
        self.ring1.read_enable.next = self.en.val();
        self.ring2.read_enable.next = self.en.val();
        self.ring0.read_address.next = self.x3.q.val();
        if self.step2.val() && (self.s2.q.val() == 0) {
            self.ring0.read_address.next = self.x2.q.val();
        }
        self.ring1.read_address.next = self.x3.q.val();
        if self.step2.val() && (self.s2.q.val() == self.slot1.val()) {
            self.ring1.read_address.next = self.x2.q.val();
        }
        self.ring2.read_address.next = self.x3.q.val();
        if self.step2.val() && (self.s2.q.val() == self.slot2.val()) {
            self.ring2.read_address.next = self.x2.q.val();
        }

        // ------------------------------------------------ pipeline registers
        if self.en.val() {
            // pass 1
            self.vb.d.next = self.fire.val();
            self.xb.d.next = self.cx1.val();
            self.dlb.d.next = self.in_data.val().l;
            self.sb.d.next = self.cs1.val();
            self.firstb.d.next = self.cx1.val() == 0;
            self.lastb.d.next = self.cx1.val() == self.last_x.val();
            self.vr.d.next = self.vb.q.val();
            self.xr.d.next = self.xb.q.val();
            self.dlr.d.next = self.dlb.q.val();
            self.sr.d.next = self.sb.q.val();
            self.firstr.d.next = self.firstb.q.val();
            self.lastr.d.next = self.lastb.q.val();
            self.ger.d.next = self.xb.q.val() >= self.dl13.val();
            self.vc.d.next = self.vr.q.val();
            self.xc.d.next = self.xr.q.val();
            self.dlc.d.next = self.dlr.q.val();
            self.sc.d.next = self.sr.q.val();
            self.firstc.d.next = self.firstr.q.val();
            self.lastc.d.next = self.lastr.q.val();
            self.gec.d.next = self.ger.q.val();
            if self.vc.q.val() {
                self.lrun.d.next = self.lval.val();
                self.fvrun.d.next = self.fvcur.val();
                if self.lastc.q.val() {
                    self.y1w.d.next = self.y1w.q.val() + self.one.val();
                    if self.sc.q.val() == 0 {
                        self.fv0.d.next = self.fvcur.val();
                    } else if self.sc.q.val() == self.slot1.val() {
                        self.fv1.d.next = self.fvcur.val();
                    } else {
                        self.fv2.d.next = self.fvcur.val();
                    }
                }
            }
            // pass 2
            self.vd0.d.next = self.step2.val();
            self.xd0.d.next = self.x2.q.val();
            self.sd0.d.next = self.s2.q.val();
            self.firstd0.d.next = self.x2.q.val() == self.last_x.val();
            self.hld0.d.next = self.x2.q.val() >= self.fvsel.val();
            self.vd.d.next = self.vd0.q.val();
            self.xd.d.next = self.xd0.q.val();
            self.sd.d.next = self.sd0.q.val();
            self.firstd.d.next = self.firstd0.q.val();
            self.hld.d.next = self.hld0.q.val();
            if self.vd.q.val() {
                self.rrun.d.next = self.rcur.val();
                self.hasrrun.d.next = self.hasr.val();
                if self.xd.q.val() == 0 {
                    self.y2w.d.next = self.y2w.q.val() + self.one.val();
                }
            }
            // pass 3 and the output register
            self.ve0.d.next = self.step3.val();
            self.se0.d.next = self.s3.q.val();
            self.sofe0.d.next = (self.x3.q.val() == 0) && (self.y3.q.val() == 0);
            self.eole0.d.next = self.x3.q.val() == self.last_x.val();
            self.ve.d.next = self.ve0.q.val();
            self.se.d.next = self.se0.q.val();
            self.sofe.d.next = self.sofe0.q.val();
            self.eole.d.next = self.eole0.q.val();
            self.ov.d.next = self.ve.q.val();
            self.osof.d.next = self.sofe.q.val();
            self.oeol.d.next = self.eole.q.val();
            self.od.d.next = self.worde.val().get_bits::<8>(0);
        }

        // End of a frame (its last output read) or a frame start: every pass
        // restarts on row 0. A frame start's own beat enters stage B now;
        // older pass 1 and pass 2 work in flight is dropped.
        if self.frame_done.val() || self.flush.val() {
            self.y1w.d.next = 0.into();
            self.x2.d.next = self.last_x.val();
            self.y2.d.next = 0.into();
            self.s2.d.next = 0.into();
            self.y2w.d.next = 0.into();
            self.x3.d.next = 0.into();
            self.y3.d.next = 0.into();
            self.s3.d.next = 0.into();
        }
        if self.frame_done.val() {
            self.x1.d.next = 0.into();
            self.y1.d.next = 0.into();
            self.s1.d.next = 0.into();
        }
        if self.flush.val() {
            self.vr.d.next = false;
            self.vc.d.next = false;
            self.vd0.d.next = false;
            self.vd.d.next = false;
        }

        if !self.reset_n.val() {
            self.x1.d.next = 0.into();
            self.y1.d.next = 0.into();
            self.s1.d.next = 0.into();
            self.vb.d.next = false;
            self.vr.d.next = false;
            self.vc.d.next = false;
            self.y1w.d.next = 0.into();
            self.x2.d.next = self.last_x.val();
            self.y2.d.next = 0.into();
            self.s2.d.next = 0.into();
            self.vd0.d.next = false;
            self.vd.d.next = false;
            self.y2w.d.next = 0.into();
            self.x3.d.next = 0.into();
            self.y3.d.next = 0.into();
            self.s3.d.next = 0.into();
            self.ve0.d.next = false;
            self.ve.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}
