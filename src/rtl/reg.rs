//! A plain register: `always @(posedge clock) q <= d;`.
//!
//! Unlike rust-hdl's `DFF`, it has no `initial` block: its power-up value is
//! the FPGA's default (0) but is *not* relied upon in simulation, so state
//! that needs a known value must be reset explicitly by the kernel. That is
//! what lets a Verilator run with `--x-initial unique` (random initial
//! values) check the reset logic. (`DFF<enum>` also prints a 64-bit initial
//! literal, a WIDTH warning.) Use it with `dff_setup!` like a `DFF`.

use rust_hdl::prelude::*;

/// A register block `$name` whose Verilog is `$hdl` (`q <= d` on the clock).
macro_rules! register_block {
    ($(#[$doc:meta])* $name:ident, $hdl:expr) => {
        $(#[$doc])*
        #[derive(Clone, Debug, LogicBlock, Default)]
        pub struct $name<T: Synth> {
            pub clock: Signal<In, Clock>,
            pub d: Signal<In, T>,
            pub q: Signal<Out, T>,
        }

        impl<T: Synth> Logic for $name<T> {
            fn update(&mut self) {
                if self.clock.pos_edge() {
                    self.q.next = self.d.val();
                }
            }
            fn connect(&mut self) {
                self.q.connect();
            }
            fn hdl(&self) -> Verilog {
                $hdl
            }
        }
    };
}
pub(crate) use register_block;

register_block!(
    Reg,
    Verilog::Custom("always @(posedge clock) begin\n    q <= d;\nend\n".into())
);
