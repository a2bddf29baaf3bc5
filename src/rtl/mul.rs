//! Registered signed multiply of any widths: `p <= a * b` on the clock edge
//! when `enable` is high. `P` must be `A + B` (the full product). At up to
//! 25x18 bits it is one DSP48E1 (product register absorbed as PREG, enable
//! as CEP) under `synth_xilinx -flatten`; rust-hdl itself only multiplies
//! 16x16. The enable is there so a stalling pipeline can hold the product.

use rust_hdl::prelude::*;

#[derive(LogicBlock)]
pub struct SignedMul<const A: usize, const B: usize, const P: usize> {
    pub clock: Signal<In, Clock>,
    pub enable: Signal<In, Bit>,
    pub a: Signal<In, Signed<A>>,
    pub b: Signal<In, Signed<B>>,
    pub p: Signal<Out, Signed<P>>,
}

impl<const A: usize, const B: usize, const P: usize> Default for SignedMul<A, B, P> {
    fn default() -> Self {
        assert_eq!(P, A + B, "SignedMul<A, B, P>: P must be A + B");
        Self {
            clock: Default::default(),
            enable: Default::default(),
            a: Default::default(),
            b: Default::default(),
            p: Default::default(),
        }
    }
}

impl<const A: usize, const B: usize, const P: usize> Logic for SignedMul<A, B, P> {
    fn update(&mut self) {
        if self.clock.pos_edge() && self.enable.val() {
            self.p.next = Signed::<P>::from(self.a.val().bigint() * self.b.val().bigint());
        }
    }
    fn connect(&mut self) {
        self.p.connect();
    }
    fn hdl(&self) -> Verilog {
        // Both operands are declared signed, so Verilog sign-extends them to
        // the P-bit context before multiplying: the full signed product.
        Verilog::Custom(crate::hdl::named(
            "mul_signed",
            "always @(posedge clock) begin\n    if (enable) begin\n        p <= a * b;\n    end\nend\n",
        ))
    }
}
