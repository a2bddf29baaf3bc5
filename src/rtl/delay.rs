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
        // One packed vector, the newest sample in the low bits: a simulator
        // moves it as a few machine words per shift, where an array of
        // registers costs it one update per element (Verilator spent 44 % of
        // a core-64 frame on those). Vivado and yosys see the same chain of
        // flip-flops without reset and map it to SRLs.
        Verilog::Wrapper(Wrapper {
            code: crate::hdl::named(
                "delay_line",
                format!(
                    "\
// q is d delayed by DEPTH shifts (maps to SRLs).
localparam integer D_W = {b};
localparam integer DEPTH = {n};
reg [D_W*DEPTH-1:0] line;
generate
    if (DEPTH == 1) begin : one
        always @(posedge clock) begin
            if (shift) line <= d;
        end
    end else begin : chain
        always @(posedge clock) begin
            if (shift) line <= {{line[D_W*(DEPTH-1)-1:0], d}};
        end
    end
endgenerate
assign q = line[D_W*DEPTH-1 -: D_W];
",
                    b = B,
                    n = self._line.len(),
                ),
            ),
            cores: String::new(),
        })
    }
}
