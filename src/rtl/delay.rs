//! A delay line: `q` is `d` as it was `depth` shifts ago (a shift is a cycle
//! with `shift` high). Plain registers without reset in one chain, which
//! yosys and Vivado map to SRL16E/SRLC32E (one LUT per bit per 32 shifts).
//! `depth` is a generation-time parameter (>= 1).

use rust_hdl::prelude::*;

#[derive(LogicBlock)]
pub struct ShiftDelay<const B: usize> {
    pub clock: Signal<In, Clock>,
    pub shift: Signal<In, Bit>,
    pub d: Signal<In, Bits<B>>,
    pub q: Signal<Out, Bits<B>>,
    _line: Vec<Bits<B>>,
}

impl<const B: usize> ShiftDelay<B> {
    pub fn new(depth: usize) -> Self {
        assert!(depth >= 1, "ShiftDelay: depth must be at least 1");
        ShiftDelay {
            clock: Default::default(),
            shift: Default::default(),
            d: Default::default(),
            q: Default::default(),
            _line: vec![Bits::default(); depth],
        }
    }

    pub fn depth(&self) -> usize {
        self._line.len()
    }
}

impl<const B: usize> Logic for ShiftDelay<B> {
    fn update(&mut self) {
        if self.clock.pos_edge() && self.shift.val() {
            self._line.rotate_right(1);
            self._line[0] = self.d.val();
        }
        self.q.next = self._line[self._line.len() - 1];
    }
    fn connect(&mut self) {
        self.q.connect();
    }
    fn hdl(&self) -> Verilog {
        let n = self._line.len();
        let chain = if n == 1 {
            "        line[0] <= d;\n"
        } else {
            "        line[0] <= d;\n        for (j = 1; j < DEPTH; j = j + 1) begin\n            line[j] <= line[j-1];\n        end\n"
        };
        Verilog::Wrapper(Wrapper {
            code: crate::hdl::named(
                "delay_line",
                format!(
                    "\
// q is d delayed by DEPTH shifts (maps to SRLs).
localparam integer DEPTH = {n};
reg [{hi}:0] line [0:DEPTH-1];
{jdecl}always @(posedge clock) begin
    if (shift) begin
{chain}    end
end
assign q = line[DEPTH-1];
",
                    hi = B - 1,
                    jdecl = if n > 1 { "integer j;\n" } else { "" },
                ),
            ),
            cores: String::new(),
        })
    }
}
