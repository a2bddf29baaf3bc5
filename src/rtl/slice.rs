//! A register slice (skid buffer) for one stream: it cuts the ready path.
//!
//! Why: inside a block every stage moves on `en = !out_valid || out_ready`,
//! so a block's `in_ready` is a combinational function of its `out_ready`.
//! Chained block to block, backpressure would ripple through the whole core
//! in one cycle (24 LUT levels at core-16 before this slice existed). A slice
//! between two blocks gives the upstream block an `out_ready` that is a
//! register, and takes the downstream block's `in_ready` only into its own
//! registers, so every ready path ends at a block boundary.
//!
//! Structure (as verilog-axis's `axis_register`, type 1): an output register
//! (`ov`, `os`, `oe`, `od`) and a skid register (`sv`, ...).
//! - `in_ready = !sv`, a register.
//! - While the skid is empty, a beat goes to the output register when that
//!   register is empty or being read; a beat that arrives while the output is
//!   stalled goes to the skid instead (the upstream saw `in_ready = 1` in that
//!   cycle, so it must be taken).
//! - While the skid is full (so is the output register), `in_ready = 0`; when
//!   the output is read, the skid's beat moves to the output register.
//!
//! - **Latency**: 1 cycle (a beat accepted in cycle `t` is offered in `t+1`).
//! - **Throughput**: one beat per cycle in and out at once, with no bubble
//!   after a stall.
//! - **Occupancy**: `ov + sv` (0, 1 or 2 beats); `sv` implies `ov`.
//! - Every output (`out_valid`, `out_sof`, `out_eol`, `out_data`, and
//!   `in_ready`) is a register. `out_ready` and `in_valid` reach only the
//!   load enables and the data mux (one LUT per data bit).
//! - The valid bits have a synchronous active-low reset; data registers none.
//!
//! The formal proofs of these rules (`crate::flows::formal`) run on this block alone
//! and on every slice of the core.

use rust_hdl::prelude::*;

use super::reg::Reg;

#[derive(LogicBlock, Default)]
pub struct RegisterSlice<T: Synth> {
    pub clock: Signal<In, Clock>,
    pub reset_n: Signal<In, Bit>,
    pub in_valid: Signal<In, Bit>,
    pub in_ready: Signal<Out, Bit>,
    pub in_sof: Signal<In, Bit>,
    pub in_eol: Signal<In, Bit>,
    pub in_data: Signal<In, T>,
    pub out_valid: Signal<Out, Bit>,
    pub out_ready: Signal<In, Bit>,
    pub out_sof: Signal<Out, Bit>,
    pub out_eol: Signal<Out, Bit>,
    pub out_data: Signal<Out, T>,
    /// The output register loads (it is empty or being read).
    o_en: Signal<Local, Bit>,
    ov: Reg<Bit>,
    os: Reg<Bit>,
    oe: Reg<Bit>,
    od: Reg<T>,
    sv: Reg<Bit>,
    ss: Reg<Bit>,
    se: Reg<Bit>,
    sd: Reg<T>,
}

impl<T: Synth> RegisterSlice<T> {
    /// Cycles from a beat's acceptance to the cycle it is offered.
    pub const LATENCY: usize = 1;
}

impl<T: Synth> Logic for RegisterSlice<T> {
    #[hdl_gen]
    fn update(&mut self) {
        dff_setup!(self, clock, ov, os, oe, od, sv, ss, se, sd);
        self.in_ready.next = !self.sv.q.val();
        self.o_en.next = !self.ov.q.val() || self.out_ready.val();
        if self.sv.q.val() {
            // Full: the skid's beat follows the one being read.
            if self.out_ready.val() {
                self.od.d.next = self.sd.q.val();
                self.os.d.next = self.ss.q.val();
                self.oe.d.next = self.se.q.val();
                self.sv.d.next = false;
            }
        } else if self.o_en.val() {
            self.ov.d.next = self.in_valid.val();
            self.od.d.next = self.in_data.val();
            self.os.d.next = self.in_sof.val();
            self.oe.d.next = self.in_eol.val();
        } else if self.in_valid.val() {
            // Output stalled: the beat just accepted waits in the skid.
            self.sv.d.next = true;
            self.sd.d.next = self.in_data.val();
            self.ss.d.next = self.in_sof.val();
            self.se.d.next = self.in_eol.val();
        }
        if !self.reset_n.val() {
            self.ov.d.next = false;
            self.sv.d.next = false;
        }
        self.out_valid.next = self.ov.q.val();
        self.out_sof.next = self.os.q.val();
        self.out_eol.next = self.oe.q.val();
        self.out_data.next = self.od.q.val();
    }
}
