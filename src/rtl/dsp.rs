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
//! On a family whose multipliers are 18 x 18 (Lattice ECP5's MULT18X18D,
//! [`Multipliers::Mult18x18`]) the products are instantiated MULT18X18Ds
//! with their own input and output registers (`vendor::lattice::mult18`:
//! yosys would infer them with every register off), and an `a` wider than
//! 18 bits is split: its low 17 bits and its high bits are two products,
//! each registered on its own (the product stage holds no adder), and their
//! sum joins `c` in the `p` stage. Same latency and the same integer, so
//! the core does not change around it; a synthesis for a DSP48E1 keeps the
//! one inferred product.
//!
//! Subtractions are written as additions of a negated operand: yosys 0.23
//! packs a post-adder `+` (C or PCIN) into the slice but not a `-`. A product
//! of up to 25 x 18 bits (signed) fits one slice; `P` must hold the full
//! product and the sum. rust-hdl only multiplies 16 x 16, hence the custom
//! Verilog.

use rust_hdl::prelude::*;

/// The multiplier blocks of the family the core is built for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Multipliers {
    /// Xilinx 7-series DSP48E1: 25 x 18 bits in one block.
    #[default]
    Dsp48e1,
    /// Lattice ECP5 MULT18X18D: 18 x 18 bits; a wider `a` is two products.
    Mult18x18,
}

impl Multipliers {
    /// The multipliers of a config's family.
    pub fn of(family: &crate::vendor::part::Family) -> Self {
        match family {
            crate::vendor::part::Family::Xilinx7 => Multipliers::Dsp48e1,
            crate::vendor::part::Family::Ecp5(_) => Multipliers::Mult18x18,
        }
    }

    /// Where an `a` of `a_bits` is split into two products (0: one product).
    pub fn split(self, a_bits: usize) -> usize {
        match self {
            Multipliers::Mult18x18 if a_bits > 18 => SPLIT_LOW_BITS,
            _ => 0,
        }
    }
}

/// The low part of a split `a`: 17 bits and a zero sign, 18 bits signed.
pub const SPLIT_LOW_BITS: usize = 17;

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
    /// The family's multipliers (`split` derives where `a` is split).
    _mul: Multipliers,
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
            _mul: Multipliers::Dsp48e1,
            _a0: Default::default(),
            _a: Default::default(),
            _b: Default::default(),
            _m: Default::default(),
            _c: Default::default(),
        }
    }
}

impl<const A: usize, const B: usize, const C: usize, const P: usize> MulAdd<A, B, C, P> {
    /// Where `a` is split into two products (0: one product).
    fn split(&self) -> usize {
        self._mul.split(A)
    }

    /// The same multiply-add, its product shaped for `mul`'s blocks.
    pub fn on(mut self, mul: Multipliers) -> Self {
        self._mul = mul;
        self
    }
}

/// The `c` operand's generate branches (in the `generate` block): CREG,
/// the cascade, or nothing, by C_MODE; `c_add` is what `p` adds.
fn c_path(p: usize) -> String {
    let p1 = p - 1;
    format!(
        "    if (C_MODE == 1) begin : creg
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
"
    )
}

/// A signed value (its sign bit `sign`, the bits below it `low`) sign-
/// extended to the 18 bits of a MULT18X18D operand, as the wire `name`:
/// `copies` of the sign, an expression of the width that is at least 1
/// (`(19 - w)` for `w` bits). One text for every width up to 18, so that
/// the backend makes the widths a module's parameters.
fn operand18(name: &str, sign: &str, low: &str, copies: &str) -> String {
    format!("wire signed [17:0] {name} = {{{{{copies}{{{sign}}}}}, {low}}};\n")
}

impl<const A: usize, const B: usize, const C: usize, const P: usize> MulAdd<A, B, C, P> {
    /// The ECP5 text: the products in MULT18X18Ds with their own input and
    /// output registers (`vendor::lattice::mult18`), the sum in the fabric.
    fn mult18_hdl(&self, mode: usize, c_extend: &str, m_extend: &str) -> Verilog {
        use crate::vendor::lattice::mult18;
        let (a1, m1, p1) = (A - 1, A + B - 1, P - 1);
        let mut decl = String::new();
        let mut unused: Vec<&str> = vec![];
        let b_op = operand18(
            "mul_b",
            &format!("b[{}]", B - 1),
            &format!("b[{}:0]", B - 2),
            &format!("(19 - {B})"),
        );
        // The products' 36 bits are the blocks'; the core uses the low ones.
        let products = if self.split() == 0 {
            decl.push_str(&operand18(
                "mul_a",
                &format!("a_in[{a1}]"),
                &format!("a_in[{}:0]", A - 2),
                &format!("(19 - {A})"),
            ));
            decl.push_str(&b_op);
            decl.push_str("wire [35:0] prod;\n");
            decl.push_str(&mult18::instance("mul", "mul_a", "mul_b", "prod"));
            decl.push_str(&format!("wire signed [{m1}:0] m_q = prod[{m1}:0];\n"));
            unused.extend(["prod", "mul_unused"]);
            "one MULT18X18D"
        } else {
            let sp = self.split();
            let lo1 = sp + B;
            let hi1 = A - sp + B - 1;
            decl.push_str(&format!(
                "wire signed [17:0] mul_a_lo = {{1'b0, a_in[{}:0]}};\n",
                sp - 1
            ));
            decl.push_str(&operand18(
                "mul_a_hi",
                &format!("a_in[{a1}]"),
                &format!("a_in[{}:{sp}]", A - 2),
                &format!("({} - {A})", 19 + sp),
            ));
            decl.push_str(&b_op);
            decl.push_str("wire [35:0] prod_lo;\nwire [35:0] prod_hi;\n");
            decl.push_str(&mult18::instance("mul_lo", "mul_a_lo", "mul_b", "prod_lo"));
            decl.push_str(&mult18::instance("mul_hi", "mul_a_hi", "mul_b", "prod_hi"));
            decl.push_str(&format!(
                "wire signed [{lo1}:0] lo_q = prod_lo[{lo1}:0];
wire signed [{hi1}:0] hi_q = prod_hi[{hi1}:0];
wire signed [{m1}:0] m_q = {{{{{}{{lo_q[{lo1}]}}}}, lo_q}} + {{hi_q, {{{sp}{{1'b0}}}}}};
",
                A - sp - 1
            ));
            unused.extend(["prod_lo", "prod_hi", "mul_lo_unused", "mul_hi_unused"]);
            "two MULT18X18Ds (a = a_hi * 2^17 + a_lo, a_lo unsigned; their sum m joins c in p)"
        };
        let comment = format!(
            "\
// A multiply-add for the Lattice ECP5: the product in {products}, each with
// its input registers (AREG, BREG) and output register (MREG) inside the
// block on the clock enable, so the multiplier is a path inside it; p <= c +
// a * b in the fabric (PREG). A_REGS 2 adds a fabric register before the
// block's on a; C_MODE 1 registers c (c arrives one cycle after a and b), 2
// adds c as it comes (two cycles after a and b), 0 adds nothing.
"
        );
        Verilog::Custom(crate::hdl::named(
            if self.split() == 0 {
                "mult18_mul_add"
            } else {
                "mult18_mul_add_split"
            },
            format!(
                "\
localparam integer A_REGS = {a_regs};
localparam integer C_MODE = {mode};
{comment}wire signed [{a1}:0] a_in;
wire signed [{p1}:0] c_ext;
wire signed [{p1}:0] m_ext;
wire signed [{p1}:0] c_add;
{decl}wire unused_products_ok = &{{1'b0, {unused}, 1'b0}};

generate
    if (A_REGS == 2) begin : areg_2
        reg signed [{a1}:0] a_q0;
        always @(posedge clock) begin
            if (enable) begin
                a_q0 <= a;
            end
        end
        assign a_in = a_q0;
    end else begin : areg_1
        assign a_in = a;
    end
{c_path}{c_extend}{m_extend}endgenerate

always @(posedge clock) begin
    if (enable) begin
        p <= c_add + m_ext;
    end
end
",
                a_regs = self._a_regs,
                unused = unused.join(", "),
                c_path = c_path(P),
            ),
        ))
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
        if self._mul == Multipliers::Mult18x18 {
            return self.mult18_hdl(mode, &c_extend, &m_extend);
        }
        // (A split product is the ECP5's, above: here one DSP48E1.)
        let (name, blocks, product, products) = (
            "dsp_mul_add",
            "\
// One DSP48E1, every register on one clock enable: AREG = A_REGS (1 or 2),
// BREG, MREG, PREG, and p <= c + a * b where C_MODE 1 registers c (CREG;
// c arrives one cycle after a and b), 2 takes c from the cascade (PCIN; c
// arrives with the product, two cycles after a and b), 0 adds nothing.
",
            format!("reg signed [{m1}:0] m_q;\n"),
            "        m_q <= a_q * b_q;\n",
        );
        Verilog::Custom(crate::hdl::named(
            name,
            format!(
                "\
localparam integer A_REGS = {a_regs};
localparam integer C_MODE = {mode};
{blocks}reg signed [{a1}:0] a_q;
reg signed [{b1}:0] b_q;
{product}wire signed [{p1}:0] c_ext;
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
{c_path}{c_extend}{m_extend}endgenerate

always @(posedge clock) begin
    if (enable) begin
        b_q <= b;
{products}        p <= c_add + m_ext;
    end
end
",
                a_regs = self._a_regs,
                c_path = c_path(P),
            ),
        ))
    }
}
