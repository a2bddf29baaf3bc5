//! An elastic first-in-first-out buffer for the half-resolution pixel stream
//! (`{data, sof}`), in block RAM, that is also a register slice.
//!
//! Why: after the vertical DWT a half-resolution row of `W` samples comes
//! out in a burst of `W` cycles, followed by `W` idle cycles (the even input
//! row). In the core mode whose next stage takes one sample every second
//! cycle, the DWT would stall (and with it the core's input) for half of
//! every burst. A FIFO of about `W/2` entries ([`pacer_depth`]) takes the
//! burst at full rate and hands it on during the idle row, so the input never
//! stalls.
//!
//! Stream: one [`StereoPixel`] per beat, `in_sof`/`out_sof` carried with it.
//! It is a pure FIFO: no position counters and no `eol` (the beats leave
//! exactly as they came in).
//!
//! Structure: `depth` words of 49 bits ([`FifoWord`]) in a
//! [`SimpleDualPortRam`], then a two-entry output stage made of the RAM's own
//! registered read port (valid bit `rv`) and the output register (`ov`,
//! `od`). The RAM's read enable is what lets its read register be a stage: it
//! holds its word while the output register is stalled, so the two stages
//! move like a pipeline on
//! - `o_en = !out_valid || out_ready` (the output register loads), and
//! - `r_en = !rv || o_en` (the RAM read register loads; a word is read when
//!   the RAM holds one).
//!
//! A read never hits the word being written in the same cycle: a word is read
//! only once it is counted, one edge after its write.
//!
//! - **Latency** ([`StreamFifo::LATENCY`]): 3 cycles. A beat accepted in cycle
//!   `t` is written at the end of `t`, read at the end of `t+1`, loaded into
//!   the output register at the end of `t+2`, and offered in `t+3` (no bypass).
//! - **Throughput**: one beat in and one beat out per cycle, both at once,
//!   when neither side stalls, including while full.
//! - **Capacity**: `depth + 2` beats (the RAM and the two output stages).
//!   `in_ready` is high whenever fewer than `depth` beats are inside, because
//!   it is low only while the RAM itself holds `depth` words.
//! - `in_ready = !full`, a register: it does not depend on `out_ready`
//!   combinationally, so the FIFO also breaks the ready path (a register
//!   slice). Its cost: a full FIFO takes no beat in the cycle it frees a word,
//!   only from the next one.
//! - `out_valid`, `out_sof` and `out_data` are registers.
//!
//! Control registers (pointers, count, full, valid bits) have a synchronous
//! active-low reset; the data registers and the RAM need none.

use rust_hdl::prelude::*;

use super::bram::SimpleDualPortRam;
use super::pixel::StereoPixel;
use super::reg::Reg;

/// Largest supported depth (12-bit RAM addresses).
pub const MAX_DEPTH: usize = 4096;

/// Beats of slack [`pacer_depth`] adds to `W/2`.
pub const PACER_MARGIN: usize = 8;

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FifoParamError {
    #[error("stream FIFO: depth {depth} outside 2..={MAX_DEPTH}")]
    Depth { depth: usize },
}

/// One stored beat: the pixel in `[47:0]`, `sof` in bit 48 (49 bits).
#[derive(Clone, Copy, Debug, PartialEq, Default, LogicStruct)]
pub struct FifoWord {
    pub data: StereoPixel,
    pub sof: Bit,
}

/// Width of a [`FifoWord`] in the RAM.
pub const FIFO_WORD_BITS: usize = 49;

/// The depth the core needs for frames `w` wide when the stage after the FIFO
/// takes one sample every second cycle: `ceil(w/2) + PACER_MARGIN`, at most
/// [`MAX_DEPTH`].
///
/// Why `w/2`: during a burst of `w` beats in `w` cycles the downstream takes
/// about `w/2`, so the other `w/2` wait; the `w` idle cycles that follow give
/// the downstream just the time to take them. Measured (the `pacer`
/// regression, W = 37, 160, 1280, both phases of the downstream): at most
/// `ceil(w/2) + 2` beats are inside, two of them in the output stage, so the
/// RAM needs about `ceil(w/2)` words (the 3-cycle latency and the
/// downstream's phase leave a beat or two from the previous burst). The
/// margin of 8 words is slack for a downstream that misses a few slots: at
/// exactly half rate it cannot catch up within a row, so each missed slot
/// costs a word until the stream pauses.
pub fn pacer_depth(w: usize) -> usize {
    (w.div_ceil(2) + PACER_MARGIN).min(MAX_DEPTH)
}

#[derive(LogicBlock)]
pub struct StreamFifo {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_data: Signal<In, StereoPixel>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_data: Signal<Out, StereoPixel>,
    /// A beat is accepted (written to the RAM).
    wr: Signal<Local, Bit>,
    /// The output register loads (it is empty or being read).
    o_en: Signal<Local, Bit>,
    /// The RAM's read register loads (it is empty or moving on).
    r_en: Signal<Local, Bit>,
    /// A RAM word is read.
    rd: Signal<Local, Bit>,
    count_next: Signal<Local, Bits<13>>,
    /// Next write and read address.
    wp: Reg<Bits<12>>,
    rp: Reg<Bits<12>>,
    /// Words in the RAM not yet read (0..=depth).
    count: Reg<Bits<13>>,
    /// `count == depth`, registered.
    full: Reg<Bit>,
    /// The RAM's read register holds a beat.
    rv: Reg<Bit>,
    ov: Reg<Bit>,
    od: Reg<FifoWord>,
    ram: SimpleDualPortRam<FifoWord, 12>,
    last_addr: Constant<Bits<12>>,
    depth_c: Constant<Bits<13>>,
    _depth: usize,
}

impl StreamFifo {
    /// Cycles from a beat's acceptance to the cycle it is offered, when the
    /// FIFO is empty.
    pub const LATENCY: usize = 3;

    /// A FIFO whose RAM holds `depth` beats (2..=4096).
    pub fn new(depth: usize) -> Result<Self, FifoParamError> {
        if !(2..=MAX_DEPTH).contains(&depth) {
            return Err(FifoParamError::Depth { depth });
        }
        Ok(StreamFifo {
            clock: Default::default(),
            reset_n: Default::default(),
            in_valid: Default::default(),
            in_ready: Default::default(),
            in_sof: Default::default(),
            in_data: Default::default(),
            out_valid: Default::default(),
            out_ready: Default::default(),
            out_sof: Default::default(),
            out_data: Default::default(),
            wr: Default::default(),
            o_en: Default::default(),
            r_en: Default::default(),
            rd: Default::default(),
            count_next: Default::default(),
            wp: Default::default(),
            rp: Default::default(),
            count: Default::default(),
            full: Default::default(),
            rv: Default::default(),
            ov: Default::default(),
            od: Default::default(),
            ram: SimpleDualPortRam::new(depth),
            last_addr: Constant::new((depth as u64 - 1).into()),
            depth_c: Constant::new((depth as u64).into()),
            _depth: depth,
        })
    }

    /// Beats the RAM holds (`in_ready` is high below this).
    pub fn depth(&self) -> usize {
        self._depth
    }

    /// Most beats inside at once: the RAM and the two output stages.
    pub fn capacity(&self) -> usize {
        self._depth + 2
    }
}

impl Logic for StreamFifo {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, wp, rp, count, full, rv, ov, od);
        self.ram.clock.next = self.clock.val();

        // Handshakes: the input side sees only the registered full flag.
        self.in_ready.next = !self.full.q.val();
        self.wr.next = self.in_valid.val() && !self.full.q.val();
        self.o_en.next = !self.ov.q.val() || self.out_ready.val();
        self.r_en.next = !self.rv.q.val() || self.o_en.val();
        self.rd.next = self.r_en.val() && (self.count.q.val() != 0);

        // The RAM: write at wp; read at rp into its read register, which
        // holds (read enable low) while the output register is stalled.
        self.ram.write_enable.next = self.wr.val();
        self.ram.write_address.next = self.wp.q.val();
        self.ram.write_data.next.data = self.in_data.val();
        self.ram.write_data.next.sof = self.in_sof.val();
        self.ram.read_enable.next = self.rd.val();
        self.ram.read_address.next = self.rp.q.val();

        if self.wr.val() {
            if self.wp.q.val() == self.last_addr.val() {
                self.wp.d.next = 0.into();
            } else {
                self.wp.d.next = self.wp.q.val() + 1;
            }
        }
        if self.rd.val() {
            if self.rp.q.val() == self.last_addr.val() {
                self.rp.d.next = 0.into();
            } else {
                self.rp.d.next = self.rp.q.val() + 1;
            }
        }
        self.count_next.next = self.count.q.val();
        if self.wr.val() && !self.rd.val() {
            self.count_next.next = self.count.q.val() + 1;
        }
        if self.rd.val() && !self.wr.val() {
            self.count_next.next = self.count.q.val() - 1;
        }
        self.count.d.next = self.count_next.val();
        self.full.d.next = self.count_next.val() == self.depth_c.val();

        // The two output stages.
        if self.r_en.val() {
            self.rv.d.next = self.rd.val();
        }
        if self.o_en.val() {
            self.ov.d.next = self.rv.q.val();
            self.od.d.next = self.ram.read_data.val();
        }

        // Synchronous active-low reset of the control state.
        if !self.reset_n.val() {
            self.wp.d.next = 0.into();
            self.rp.d.next = 0.into();
            self.count.d.next = 0.into();
            self.full.d.next = false;
            self.rv.d.next = false;
            self.ov.d.next = false;
        }

        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.od.q.val().sof;
        self.out_data.next = self.od.q.val().data;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_checked() {
        for d in [0, 1, MAX_DEPTH + 1] {
            assert_eq!(
                StreamFifo::new(d).err(),
                Some(FifoParamError::Depth { depth: d })
            );
        }
        for d in [2, 3, 640, MAX_DEPTH] {
            let f = StreamFifo::new(d).expect("valid depth");
            assert_eq!((f.depth(), f.capacity()), (d, d + 2));
        }
    }

    #[test]
    fn pacer_depth_is_half_a_row_plus_margin_and_always_valid() {
        assert_eq!(pacer_depth(1280), 640 + PACER_MARGIN);
        assert_eq!(pacer_depth(37), 19 + PACER_MARGIN);
        for w in 0..=4 * MAX_DEPTH {
            let d = pacer_depth(w);
            assert!((2..=MAX_DEPTH).contains(&d), "w {w}: depth {d}");
            assert!(d >= w.div_ceil(2).min(MAX_DEPTH));
        }
    }

    #[test]
    fn the_word_is_49_bits_with_sof_on_top() {
        assert_eq!(FifoWord::BITS, FIFO_WORD_BITS);
        let w = FifoWord {
            data: StereoPixel::from(0x0102_0304_0506),
            sof: true,
        };
        assert_eq!(w.get_my_offset_sof(), 48);
        let b: Bits<49> = w.into();
        assert_eq!(b.to_u64(), 0x0102_0304_0506 | 1 << 48);
    }
}
