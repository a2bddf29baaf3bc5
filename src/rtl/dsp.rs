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
        // Operands sign-extended to P bits explicitly (no width warnings).
        let ext = |name: &str, w: usize| {
            if w == P {
                name.to_string()
            } else {
                format!("{{{{{}{{{name}[{}]}}}}, {name}}}", P - w, w - 1)
            }
        };
        let m = ext("m_q", A + B);
        let (creg, sum) = match self._mode {
            AddMode::None => ("", m),
            AddMode::Registered => ("        c_q <= c;\n", format!("{} + {m}", ext("c_q", C))),
            AddMode::Cascade => ("", format!("{} + {m}", ext("c", C))),
        };
        let cdecl = if self._mode == AddMode::Registered {
            format!("reg signed [{}:0] c_q;\n", C - 1)
        } else {
            String::new()
        };
        let unused = if self._mode == AddMode::None {
            "// c is not used in this mode.\nwire unused_ok = &{1'b0, c, 1'b0};\n"
        } else {
            ""
        };
        // Named by configuration: each is its own module shape.
        let function = format!(
            "dsp_mul{}{}",
            match self._mode {
                AddMode::None => "",
                AddMode::Registered => "_add",
                AddMode::Cascade => "_cascade",
            },
            if self._a_regs == 2 { "_a2" } else { "" }
        );
        Verilog::Custom(crate::hdl::named(
            &function,
            format!(
                "\
// One DSP48E1: AREG{areg}, BREG, MREG{cr}, PREG on one clock enable.
{a0decl}reg signed [{a1}:0] a_q;
reg signed [{b1}:0] b_q;
reg signed [{m1}:0] m_q;
{cdecl}{unused}
always @(posedge clock) begin
    if (enable) begin
{ashift}        b_q <= b;
        m_q <= a_q * b_q;
{creg}        p <= {sum};
    end
end
",
                cr = if self._mode == AddMode::Registered {
                    ", CREG"
                } else {
                    ""
                },
                a1 = A - 1,
                areg = if self._a_regs == 2 { " = 2" } else { "" },
                a0decl = if self._a_regs == 2 {
                    format!("reg signed [{}:0] a_q0;\n", A - 1)
                } else {
                    String::new()
                },
                ashift = if self._a_regs == 2 {
                    "        a_q0 <= a;\n        a_q <= a_q0;\n"
                } else {
                    "        a_q <= a;\n"
                },
                b1 = B - 1,
                m1 = A + B - 1,
            ),
        ))
    }
}
