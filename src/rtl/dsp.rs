//! A multiply-add in the shape of a DSP48E1 slice, so that yosys and Vivado
//! map it to exactly one: registered operands (AREG, BREG), a registered
//! product (MREG) and a registered sum (PREG), all on one clock enable.
//!
//! `p <= c + a * b`, three enabled cycles after `a` and `b` arrive. With
//! [`MulAdd::with_a_delay`] `a` passes two registers (AREG = 2) and arrives
//! one cycle before `b` (a free delay for an operand that is ready early).
//! Where `c` comes from depends on the mode (cycles counted from `b`):
//! - [`AddMode::Registered`]: `c` is registered too (CREG), so it is
//!   presented one cycle after `a` and `b` (it meets the product);
//! - [`AddMode::Cascade`]: `c` is the `p` of another `MulAdd`, presented in
//!   the cycle the product is registered (two cycles after `a`, `b`), as the
//!   DSP48E1's PCIN cascade takes it;
//! - [`AddMode::None`]: `p <= a * b`.
//!
//! Subtractions are written as additions of a negated operand: yosys 0.23
//! packs a post-adder `+` (C or PCIN) into the slice but not a `-`. A product
//! of up to 25 x 18 bits (signed) fits one slice; `P` must hold the full
//! product and the sum. rust-hdl only multiplies 16 x 16, hence the custom
//! Verilog.

use rust_hdl::prelude::*;

/// What is added to the product.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AddMode {
    /// Nothing: `p <= a * b`.
    None,
    /// `c`, registered in the slice (presented one cycle after `a`, `b`).
    Registered,
    /// `c` as a cascade input (presented two cycles after `a`, `b`).
    Cascade,
}

#[derive(LogicBlock)]
pub struct MulAdd<const A: usize, const B: usize, const C: usize, const P: usize> {
    pub clock: Signal<In, Clock>,
    pub enable: Signal<In, Bit>,
    pub a: Signal<In, Signed<A>>,
    pub b: Signal<In, Signed<B>>,
    pub c: Signal<In, Signed<C>>,
    pub p: Signal<Out, Signed<P>>,
    _mode: AddMode,
    _a_regs: usize,
    // The model's pipeline registers.
    _a0: Signed<A>,
    _a: Signed<A>,
    _b: Signed<B>,
    _m: num_bigint::BigInt,
    _c: Signed<C>,
}

impl<const A: usize, const B: usize, const C: usize, const P: usize> MulAdd<A, B, C, P> {
    pub fn new(mode: AddMode) -> Self {
        Self::with_a_delay(mode, 1)
    }

    /// `a_regs` registers on `a` (1 or 2).
    pub fn with_a_delay(mode: AddMode, a_regs: usize) -> Self {
        assert!((1..=2).contains(&a_regs), "MulAdd: AREG is 1 or 2");
        assert!(
            A <= 25 && B <= 18,
            "MulAdd<{A}, {B}, ..>: one DSP48E1 multiplies at most 25 x 18 bits"
        );
        assert!(
            P >= A + B && P >= C && P <= 48,
            "MulAdd<{A}, {B}, {C}, {P}>: P must hold the product and c, and fit the slice's 48 bits"
        );
        MulAdd {
            clock: Default::default(),
            enable: Default::default(),
            a: Default::default(),
            b: Default::default(),
            c: Default::default(),
            p: Default::default(),
            _mode: mode,
            _a_regs: a_regs,
            _a0: Default::default(),
            _a: Default::default(),
            _b: Default::default(),
            _m: Default::default(),
            _c: Default::default(),
        }
    }
}

impl<const A: usize, const B: usize, const C: usize, const P: usize> Logic for MulAdd<A, B, C, P> {
    fn update(&mut self) {
        if self.clock.pos_edge() && self.enable.val() {
            let c = match self._mode {
                AddMode::None => num_bigint::BigInt::default(),
                AddMode::Registered => self._c.bigint(),
                AddMode::Cascade => self.c.val().bigint(),
            };
            self.p.next = Signed::<P>::from(c + &self._m);
            self._m = self._a.bigint() * self._b.bigint();
            self._c = self.c.val();
            if self._a_regs == 2 {
                self._a = self._a0;
                self._a0 = self.a.val();
            } else {
                self._a = self.a.val();
            }
            self._b = self.b.val();
        }
    }
    fn connect(&mut self) {
        self.p.connect();
    }
    fn hdl(&self) -> Verilog {
        // One text for every mode and width: the mode and the a registers
        // are localparams, so the backend makes all instances one module
        // with parameters (as Xilinx's DSP48E1 has AREG and CREG), and the
        // generate branches keep only the registers a mode uses.
        let mode = match self._mode {
            AddMode::None => 0,
            AddMode::Registered => 1,
            AddMode::Cascade => 2,
        };
        let (a1, b1, m1, p1) = (A - 1, B - 1, A + B - 1, P - 1);
        // Sign extensions of c and the product to P bits, by a generate
        // branch: where the widths are equal the wire is the signal itself,
        // because yosys 0.23 packs no register (CREG, MREG) behind an
        // identity concatenation, and an extension of the product inside
        // the sum or by a wider m_q keeps MREG or the post-adder out of the
        // slice. The counts are at least one in either branch (Verilog-2001
        // has no zero replication).
        // `{x}_ext` is signal `sig` of `w` bits extended to P.
        let extend = |x: &str, sig: &str, w: usize| {
            format!(
                "    if ({P} > {w}) begin : {x}_sign
        assign {x}_ext = {{{{{}{{{sig}[{}]}}}}, {sig}[{}:0]}};
    end else begin : {x}_full
        assign {x}_ext = {sig};
    end
",
                P - w + 1,
                w - 1,
                w - 2
            )
        };
        let (c_extend, m_extend) = (extend("c", "c", C), extend("m", "m_q", A + B));
        Verilog::Custom(crate::hdl::named(
            "dsp_mul_add",
            format!(
                "\
localparam integer A_REGS = {a_regs};
localparam integer C_MODE = {mode};
// One DSP48E1, every register on one clock enable: AREG = A_REGS (1 or 2),
// BREG, MREG, PREG, and p <= c + a * b where C_MODE 1 registers c (CREG;
// c arrives one cycle after a and b), 2 takes c from the cascade (PCIN; c
// arrives with the product, two cycles after a and b), 0 adds nothing.
reg signed [{a1}:0] a_q;
reg signed [{b1}:0] b_q;
reg signed [{m1}:0] m_q;
wire signed [{p1}:0] c_ext;
wire signed [{p1}:0] m_ext;
wire signed [{p1}:0] c_add;

generate
    if (A_REGS == 2) begin : areg_2
        reg signed [{a1}:0] a_q0;
        always @(posedge clock) begin
            if (enable) begin
                a_q0 <= a;
                a_q <= a_q0;
            end
        end
    end else begin : areg_1
        always @(posedge clock) begin
            if (enable) begin
                a_q <= a;
            end
        end
    end
    if (C_MODE == 1) begin : creg
        reg signed [{p1}:0] c_q;
        always @(posedge clock) begin
            if (enable) begin
                c_q <= c_ext;
            end
        end
        assign c_add = c_q;
    end else if (C_MODE == 2) begin : pcin
        assign c_add = c_ext;
    end else begin : no_c
        assign c_add = {{{p}{{1'b0}}}};
        wire unused_ok = &{{1'b0, c_ext, 1'b0}};
    end
{c_extend}{m_extend}endgenerate

always @(posedge clock) begin
    if (enable) begin
        b_q <= b;
        m_q <= a_q * b_q;
        p <= c_add + m_ext;
    end
end
",
                a_regs = self._a_regs,
                p = P,
            ),
        ))
    }
}
