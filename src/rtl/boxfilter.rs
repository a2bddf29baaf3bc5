//! The box filter: exact window sums over a (2rx+1) x (2ry+1) [`Window`] with
//! edge replication, matching `model::boxfilter::box_sum` (and its streaming
//! twin `BoxRows`).
//!
//! Two elastic stages in series, each following `ARCHITECTURE.md`:
//! - [`VerticalSum`] (radius ry): a chain of 2ry row buffers (block RAM). Each
//!   input sample is the newest tap and the buffers give the 2ry rows above it
//!   at the same column, so an adder tree sums the column. Rows above the frame
//!   repeat row 0 (a chain of 2:1 muxes on the taps, driven by the row counter).
//!   Rows below the frame repeat the last row. After the last real row, the
//!   stage makes ry virtual rows by itself (the tail) and feeds row buffer 0's
//!   output back as the new sample, so the chain shifts copies of the last row in.
//! - [`HorizontalSum`] (radius rx): a shift register of 2rx+1 column sums, with
//!   the same mux chain for columns left of 0 and rx virtual columns (copies of
//!   the last column) at the end of every row. During those rx cycles the stage
//!   takes no input, which in the half-resolution domain falls in the DWT's
//!   idle slots.
//!
//! Values are `Bits<B>` in two's complement: the producer sign-extends to B
//! bits, and the sums are exact as long as the true window sum fits in B bits
//! (every partial sum has at most N = window-area terms, so it does too).
//! Lag: ry rows + rx samples.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::reg::Reg;
pub use crate::model::boxfilter::Window;

/// Largest frame dimension (12-bit counters and RAM addresses).
pub const MAX_DIM: usize = 4096;
/// Largest radius supported.
pub const MAX_RADIUS: usize = 15;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BoxParamError {
    #[error("box filter frame {w}x{h}: width must be in 2..={MAX_DIM}, height in 1..={MAX_DIM}")]
    Size { w: usize, h: usize },
    #[error("box filter radius {0} outside 1..={MAX_RADIUS}")]
    Radius(usize),
}

fn check(w: usize, h: usize, r: usize) -> Result<(), BoxParamError> {
    // Width 1 would read a row buffer in the cycle its previous row is written
    // (the config never allows it: the window must fit the frame).
    if !(2..=MAX_DIM).contains(&w) || !(1..=MAX_DIM).contains(&h) {
        return Err(BoxParamError::Size { w, h });
    }
    if !(1..=MAX_RADIUS).contains(&r) {
        return Err(BoxParamError::Radius(r));
    }
    Ok(())
}

/// Column sums over 2r+1 rows (r = the window's ry), rows replicated at the
/// top and bottom.
#[derive(LogicBlock)]
pub struct VerticalSum<const B: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Bits<B>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, Bits<B>>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    cy: Signal<Local, Bits<13>>,
    /// Taps after the top-edge muxes: taps[j] is row y - j, or row 0.
    taps: Vec<Signal<Local, Bits<B>>>,
    /// Partial sums of the column (taps[0] + ... + taps[j]).
    acc: Vec<Signal<Local, Bits<B>>>,
    /// The last partial sum: the column sum.
    sum: Signal<Local, Bits<B>>,
    /// The centre tap (row y1 - r), for the delay mode.
    mid: Signal<Local, Bits<B>>,
    is_mid: Vec<Constant<Bit>>,
    delay_mode: Constant<Bit>,
    x: Reg<Bits<12>>,
    y: Reg<Bits<13>>,
    tail: Reg<Bit>,
    // stage 1: the sample at (x1, y1) and the row buffers' read data
    v1: Reg<Bit>,
    virt1: Reg<Bit>,
    x1: Reg<Bits<12>>,
    y1: Reg<Bits<13>>,
    d1: Reg<Bits<B>>,
    // stage 2: the output register
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<Bits<B>>,
    lines: Vec<SimpleDualPortRam<Bits<B>, 12>>,
    last_x: Constant<Bits<12>>,
    last_y: Constant<Bits<13>>,
    last_virtual_y: Constant<Bits<13>>,
    radius: Constant<Bits<13>>,
    tap_index: Vec<Constant<Bits<13>>>,
    _w: usize,
    _h: usize,
    _r: usize,
}

impl<const B: usize> VerticalSum<B> {
    /// `delay`: output the window's centre sample instead of its sum (a delay
    /// line with exactly the box filter's lag and tail, for side data).
    pub fn new(w: usize, h: usize, r: usize, delay: bool) -> Result<Self, BoxParamError> {
        check(w, h, r)?;
        Ok(VerticalSum {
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
            fire: Default::default(),
            cx: Default::default(),
            cy: Default::default(),
            taps: (0..=2 * r).map(|_| Default::default()).collect(),
            acc: (0..=2 * r).map(|_| Default::default()).collect(),
            sum: Default::default(),
            mid: Default::default(),
            is_mid: (0..=2 * r).map(|j| Constant::new(j == r)).collect(),
            delay_mode: Constant::new(delay),
            x: Default::default(),
            y: Default::default(),
            tail: Default::default(),
            v1: Default::default(),
            virt1: Default::default(),
            x1: Default::default(),
            y1: Default::default(),
            d1: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            lines: (0..2 * r).map(|_| SimpleDualPortRam::new(w)).collect(),
            last_x: Constant::new((w as u64 - 1).into()),
            last_y: Constant::new((h as u64 - 1).into()),
            last_virtual_y: Constant::new(((h + r) as u64 - 1).into()),
            radius: Constant::new((r as u64).into()),
            tap_index: (0..=2 * r)
                .map(|j| Constant::new((j as u64).into()))
                .collect(),
            _w: w,
            _h: h,
            _r: r,
        })
    }
}

impl<const B: usize> Logic for VerticalSum<B> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, x, y, tail, v1, virt1, x1, y1, d1, ov, osof, oeol, od);
        for j in 0..self.lines.len() {
            self.lines[j].clock.next = self.clock.val();
        }

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        // During the tail the stage makes its own (virtual) samples.
        self.in_ready.next = self.en.val() && !self.tail.q.val();
        self.fire.next = self.en.val() && (self.in_valid.val() || self.tail.q.val());

        self.cx.next = self.x.q.val();
        self.cy.next = self.y.q.val();
        if self.in_sof.val() && !self.tail.q.val() {
            self.cx.next = 0.into();
            self.cy.next = 0.into();
        }

        // Stage 0: read column x of every row buffer (held while stalled).
        for j in 0..self.lines.len() {
            self.lines[j].read_enable.next = self.en.val();
            self.lines[j].read_address.next = self.cx.val();
        }

        // Position counters: real rows 0..h, then r virtual rows.
        if self.fire.val() {
            if self.cx.val() == self.last_x.val() {
                self.x.d.next = 0.into();
                if self.cy.val() == self.last_virtual_y.val() {
                    self.y.d.next = 0.into();
                    self.tail.d.next = false;
                } else {
                    self.y.d.next = self.cy.val() + 1;
                    if self.cy.val() == self.last_y.val() {
                        self.tail.d.next = true;
                    }
                }
            } else {
                self.x.d.next = self.cx.val() + 1;
                self.y.d.next = self.cy.val();
            }
        }

        // Stage 1: newest tap is the input sample, or for a virtual row the
        // last real row (row buffer 0 holds it at this column).
        self.taps[0].next = self.d1.q.val();
        if self.virt1.q.val() {
            self.taps[0].next = self.lines[0].read_data.val();
        }
        // Rows above the frame repeat row 0: taps[j] = taps[j-1] when j > y.
        for j in 1..self.taps.len() {
            self.taps[j].next = self.lines[j - 1].read_data.val();
            if self.y1.q.val() < self.tap_index[j].val() {
                self.taps[j].next = self.taps[j - 1].val();
            }
        }
        self.acc[0].next = self.taps[0].val();
        self.sum.next = self.acc[0].val();
        self.mid.next = self.taps[0].val();
        for j in 1..self.acc.len() {
            self.acc[j].next = self.acc[j - 1].val() + self.taps[j].val();
            // The last iteration leaves the full sum (no index by len() in kernels).
            self.sum.next = self.acc[j].val();
            if self.is_mid[j].val() {
                self.mid.next = self.taps[j].val();
            }
        }
        if self.delay_mode.val() {
            self.sum.next = self.mid.val();
        }
        // Shift the column down the chain: buffer j takes tap j.
        for j in 0..self.lines.len() {
            self.lines[j].write_enable.next = self.en.val() && self.v1.q.val();
            self.lines[j].write_address.next = self.x1.q.val();
            self.lines[j].write_data.next = self.taps[j].val();
        }

        if self.en.val() {
            self.v1.d.next = self.fire.val();
            self.virt1.d.next = self.tail.q.val();
            self.x1.d.next = self.cx.val();
            self.y1.d.next = self.cy.val();
            self.d1.d.next = self.in_data.val();
            // Output row y1 - r exists once y1 >= r.
            self.ov.d.next = self.v1.q.val() && (self.y1.q.val() >= self.radius.val());
            self.osof.d.next = (self.x1.q.val() == 0) && (self.y1.q.val() == self.radius.val());
            self.oeol.d.next = self.x1.q.val() == self.last_x.val();
            self.od.d.next = self.sum.val();
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.y.d.next = 0.into();
            self.tail.d.next = false;
            self.v1.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}

/// Row sums over 2r+1 column sums (r = the window's rx), columns replicated at
/// both row ends.
///
/// A running sum, so the cost does not grow with r: the sum at column x is the
/// sum at x - 1 plus the entering column x minus the leaving column
/// x - 2r - 1 (column 0 while that is left of the row), and at x = 0 it is
/// (2r+1) times column 0 (shift-adds of the constant's bits). The columns
/// wait in a plain shift register of 2r+2 (no taps in between, so it maps to
/// SRLs). Sums are exact modulo 2^B, and the true sum fits B bits.
#[derive(LogicBlock)]
pub struct HorizontalSum<const B: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Bits<B>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, Bits<B>>,
    en: Signal<Local, Bit>,
    fire: Signal<Local, Bit>,
    cx: Signal<Local, Bits<12>>,
    cy: Signal<Local, Bits<12>>,
    leaving: Signal<Local, Bits<B>>,
    first_sum: Signal<Local, Bits<B>>,
    sum: Signal<Local, Bits<B>>,
    mid: Signal<Local, Bits<B>>,
    delay_mode: Constant<Bit>,
    /// The bits of 2r+1 (r <= 15: five bits).
    k1: Constant<Bit>,
    k2: Constant<Bit>,
    k4: Constant<Bit>,
    k8: Constant<Bit>,
    k16: Constant<Bit>,
    /// The shift register: window[j] is column x - j (window[0] the newest).
    window: Vec<Reg<Bits<B>>>,
    /// Column 0 of the current row.
    first: Reg<Bits<B>>,
    /// The running sum of the previous stage-1 column.
    run: Reg<Bits<B>>,
    x: Reg<Bits<12>>,
    y: Reg<Bits<12>>,
    row_tail: Reg<Bit>,
    v1: Reg<Bit>,
    x1: Reg<Bits<12>>,
    y1: Reg<Bits<12>>,
    ov: Reg<Bit>,
    osof: Reg<Bit>,
    oeol: Reg<Bit>,
    od: Reg<Bits<B>>,
    last_x: Constant<Bits<12>>,
    last_y: Constant<Bits<12>>,
    last_virtual_x: Constant<Bits<12>>,
    radius: Constant<Bits<12>>,
    span: Constant<Bits<12>>,
    _w: usize,
    _h: usize,
    _r: usize,
}

impl<const B: usize> HorizontalSum<B> {
    /// `delay`: output the centre sample instead of the sum (see VerticalSum).
    pub fn new(w: usize, h: usize, r: usize, delay: bool) -> Result<Self, BoxParamError> {
        check(w, h, r)?;
        if w + r > MAX_DIM {
            return Err(BoxParamError::Size { w, h });
        }
        let k = 2 * r + 1;
        Ok(HorizontalSum {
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
            fire: Default::default(),
            cx: Default::default(),
            cy: Default::default(),
            leaving: Default::default(),
            first_sum: Default::default(),
            sum: Default::default(),
            mid: Default::default(),
            delay_mode: Constant::new(delay),
            k1: Constant::new(k & 1 != 0),
            k2: Constant::new(k & 2 != 0),
            k4: Constant::new(k & 4 != 0),
            k8: Constant::new(k & 8 != 0),
            k16: Constant::new(k & 16 != 0),
            window: (0..2 * r + 2).map(|_| Default::default()).collect(),
            first: Default::default(),
            run: Default::default(),
            x: Default::default(),
            y: Default::default(),
            row_tail: Default::default(),
            v1: Default::default(),
            x1: Default::default(),
            y1: Default::default(),
            ov: Default::default(),
            osof: Default::default(),
            oeol: Default::default(),
            od: Default::default(),
            last_x: Constant::new((w as u64 - 1).into()),
            last_y: Constant::new((h as u64 - 1).into()),
            last_virtual_x: Constant::new(((w + r) as u64 - 1).into()),
            radius: Constant::new((r as u64).into()),
            span: Constant::new((k as u64).into()),
            _w: w,
            _h: h,
            _r: r,
        })
    }
}

impl<const B: usize> Logic for HorizontalSum<B> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, first, run, x, y, row_tail, v1, x1, y1, ov, osof, oeol, od);
        for j in 0..self.window.len() {
            self.window[j].clock.next = self.clock.val();
            self.window[j].d.next = self.window[j].q.val();
        }

        self.en.next = !self.ov.q.val() || self.out_ready.val();
        self.in_ready.next = self.en.val() && !self.row_tail.q.val();
        self.fire.next = self.en.val() && (self.in_valid.val() || self.row_tail.q.val());

        self.cx.next = self.x.q.val();
        self.cy.next = self.y.q.val();
        if self.in_sof.val() && !self.row_tail.q.val() {
            self.cx.next = 0.into();
            self.cy.next = 0.into();
        }

        if self.fire.val() {
            // Shift in the new column sum; a virtual column repeats the last one.
            if !self.row_tail.q.val() {
                self.window[0].d.next = self.in_data.val();
            }
            for j in 1..self.window.len() {
                self.window[j].d.next = self.window[j - 1].q.val();
            }
            if self.cx.val() == 0 {
                self.first.d.next = self.in_data.val();
            }
            if self.cx.val() == self.last_virtual_x.val() {
                self.x.d.next = 0.into();
                self.row_tail.d.next = false;
                if self.cy.val() == self.last_y.val() {
                    self.y.d.next = 0.into();
                } else {
                    self.y.d.next = self.cy.val() + 1;
                }
            } else {
                self.x.d.next = self.cx.val() + 1;
                self.y.d.next = self.cy.val();
                if self.cx.val() == self.last_x.val() {
                    self.row_tail.d.next = true;
                }
            }
        }

        // Stage 1: the window holds columns x1 - j; left of column 0 is column 0.
        self.leaving.next = self.first.q.val();
        for j in (self.window.len() - 1)..self.window.len() {
            if self.x1.q.val() >= self.span.val() {
                self.leaving.next = self.window[j].q.val();
            }
        }
        self.first_sum.next = 0.into();
        if self.k1.val() {
            self.first_sum.next = self.window[0].q.val();
        }
        if self.k2.val() {
            self.first_sum.next = self.first_sum.val() + (self.window[0].q.val() << 1);
        }
        if self.k4.val() {
            self.first_sum.next = self.first_sum.val() + (self.window[0].q.val() << 2);
        }
        if self.k8.val() {
            self.first_sum.next = self.first_sum.val() + (self.window[0].q.val() << 3);
        }
        if self.k16.val() {
            self.first_sum.next = self.first_sum.val() + (self.window[0].q.val() << 4);
        }
        self.sum.next = self.run.q.val() + self.window[0].q.val() - self.leaving.val();
        if self.x1.q.val() == 0 {
            self.sum.next = self.first_sum.val();
        }
        self.mid.next = self.first.q.val();
        for j in self._r..(self._r + 1) {
            if self.x1.q.val() >= self.radius.val() {
                self.mid.next = self.window[j].q.val();
            }
        }

        if self.en.val() {
            self.v1.d.next = self.fire.val();
            self.x1.d.next = self.cx.val();
            self.y1.d.next = self.cy.val();
            if self.v1.q.val() {
                self.run.d.next = self.sum.val();
            }
            // Output column x1 - r exists once x1 >= r.
            self.ov.d.next = self.v1.q.val() && (self.x1.q.val() >= self.radius.val());
            self.osof.d.next = (self.x1.q.val() == self.radius.val()) && (self.y1.q.val() == 0);
            self.oeol.d.next = self.x1.q.val() == self.last_virtual_x.val();
            self.od.d.next = self.sum.val();
            if self.delay_mode.val() {
                self.od.d.next = self.mid.val();
            }
        }

        if !self.reset_n.val() {
            self.x.d.next = 0.into();
            self.y.d.next = 0.into();
            self.row_tail.d.next = false;
            self.v1.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.osof.q.val();
        self.out_eol.next = self.oeol.q.val();
        self.out_data.next = self.od.q.val();
    }
}

/// The whole box filter: column sums, then row sums.
#[derive(LogicBlock)]
pub struct BoxFilter<const B: usize> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, Bits<B>>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, Bits<B>>,
    vertical: VerticalSum<B>,
    horizontal: HorizontalSum<B>,
}

impl<const B: usize> BoxFilter<B> {
    /// Window sums over `win` (a radius for a square window, or a [`Window`])
    /// on a `w x h` frame.
    pub fn new(w: usize, h: usize, win: impl Into<Window>) -> Result<Self, BoxParamError> {
        Self::build(w, h, win.into(), false, 1)
    }

    /// A delay line with the exact lag and tail of the box filter over `win`:
    /// it outputs the window's centre sample, so side data stays aligned with
    /// box outputs.
    pub fn delay(w: usize, h: usize, win: impl Into<Window>) -> Result<Self, BoxParamError> {
        Self::build(w, h, win.into(), true, 1)
    }

    /// Window sums over `views` frames of `w x h` whose rows are interleaved
    /// (row y of view 0, row y of view 1, ...; see `rtl::viewmux`): the rows
    /// above a sample are `views` rows back, so the row buffers are `views * w`
    /// long, while each row is summed on its own. `delay` as in [`Self::delay`].
    pub fn interleaved(
        w: usize,
        h: usize,
        win: impl Into<Window>,
        delay: bool,
        views: usize,
    ) -> Result<Self, BoxParamError> {
        Self::build(w, h, win.into(), delay, views)
    }

    fn build(
        w: usize,
        h: usize,
        win: Window,
        delay: bool,
        views: usize,
    ) -> Result<Self, BoxParamError> {
        Ok(BoxFilter {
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
            vertical: VerticalSum::new(views * w, h, win.ry, delay)?,
            horizontal: HorizontalSum::new(w, views * h, win.rx, delay)?,
        })
    }
}

impl<const B: usize> Logic for BoxFilter<B> {
    #[hdl_gen]
    fn update(&mut self) {
        self.vertical.clock.next = self.clock.val();
        self.horizontal.clock.next = self.clock.val();
        self.vertical.reset_n.next = self.reset_n.val();
        self.horizontal.reset_n.next = self.reset_n.val();
        self.vertical.in_valid.next = self.in_valid.val();
        self.vertical.in_sof.next = self.in_sof.val();
        self.vertical.in_data.next = self.in_data.val();
        self.in_ready.next = self.vertical.in_ready.val();
        self.horizontal.in_valid.next = self.vertical.out_valid.val();
        self.horizontal.in_sof.next = self.vertical.out_sof.val();
        self.horizontal.in_data.next = self.vertical.out_data.val();
        self.vertical.out_ready.next = self.horizontal.in_ready.val();
        self.horizontal.out_ready.next = self.out_ready.val();
        self.out_valid.next = self.horizontal.out_valid.val();
        self.out_sof.next = self.horizontal.out_sof.val();
        self.out_eol.next = self.horizontal.out_eol.val();
        self.out_data.next = self.horizontal.out_data.val();
    }
}
