//! A plain register: `always @(posedge clock) q <= d;`.
//!
//! Unlike rust-hdl's `DFF`, it has no `initial` block: its power-up value is
//! the FPGA's default (0) but is *not* relied upon in simulation, so state
//! that needs a known value must be reset explicitly by the kernel. That is
//! what lets a Verilator run with `--x-initial unique` (random initial
//! values) check the reset logic. (`DFF<enum>` also prints a 64-bit initial
//! literal, a WIDTH warning.) Use it with `dff_setup!` like a `DFF`.

use rust_hdl::prelude::*;

#[derive(Clone, Debug, LogicBlock, Default)]
pub struct Reg<T: Synth> {
    pub clock: Signal<In, Clock>,
    pub d: Signal<In, T>,
    pub q: Signal<Out, T>,
}

impl<T: Synth> Logic for Reg<T> {
    fn update(&mut self) {
        if self.clock.pos_edge() {
            self.q.next = self.d.val();
        }
    }
    fn connect(&mut self) {
        self.q.connect();
    }
    fn hdl(&self) -> Verilog {
        Verilog::Custom("always @(posedge clock) begin\n    q <= d;\nend\n".into())
    }
}
