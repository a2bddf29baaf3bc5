//! A triangle of delay lines over the `N = V / 16` lanes of a bus: lane `k`
//! of `q` is lane `k` of `d` as it was `N - 1 - k` shifts ago (the last lane
//! is not delayed; lane 0 is delayed `N - 1` shifts). The shift registers
//! advance on the clock edge when `shift` is high.
//!
//! The WTA's right map needs this: at output position x it compares
//! q(x + d, d), i.e. disparity d delayed by dmax-1-d samples. rust-hdl
//! kernels cannot index a triangle (a loop bound cannot depend on an outer
//! loop variable), so this is a custom block: plain shift registers without
//! reset, which Vivado and yosys map to SRL16E/SRLC32E.

use rust_hdl::prelude::*;

/// Bits per lane.
const LANE: usize = 16;

#[derive(LogicBlock)]
pub struct SkewDelay<const V: usize> {
    pub clock: Signal<In, Clock>,
    pub shift: Signal<In, Bit>,
    pub d: Signal<In, Bits<V>>,
    pub q: Signal<Out, Bits<V>>,
    /// `_lines[k][j]`: lane k as it was j + 1 shifts ago.
    _lines: Vec<Vec<Bits<LANE>>>,
}

impl<const V: usize> Default for SkewDelay<V> {
    fn default() -> Self {
        assert!(
            V.is_multiple_of(LANE) && V >= 2 * LANE,
            "SkewDelay<{V}>: V must be a multiple (at least 2) of {LANE}"
        );
        let n = V / LANE;
        SkewDelay {
            clock: Default::default(),
            shift: Default::default(),
            d: Default::default(),
            q: Default::default(),
            _lines: (0..n - 1)
                .map(|k| vec![Bits::default(); n - 1 - k])
                .collect(),
        }
    }
}

impl<const V: usize> Logic for SkewDelay<V> {
    fn update(&mut self) {
        let n = V / LANE;
        if self.clock.pos_edge() && self.shift.val() {
            let d = self.d.val();
            for (k, line) in self._lines.iter_mut().enumerate() {
                line.rotate_right(1);
                line[0] = d.get_bits::<LANE>(LANE * k);
            }
        }
        let mut q = Bits::<V>::default();
        for (k, line) in self._lines.iter().enumerate() {
            q.set_bits::<LANE>(LANE * k, line[line.len() - 1]);
        }
        q.set_bits::<LANE>(
            LANE * (n - 1),
            self.d.val().get_bits::<LANE>(LANE * (n - 1)),
        );
        self.q.next = q;
    }
    fn connect(&mut self) {
        self.q.connect();
    }
    fn hdl(&self) -> Verilog {
        let n = V / LANE;
        Verilog::Wrapper(Wrapper {
            code: format!(
                "\
// Lane k of q is lane k of d delayed by LANES-1-k shifts.
localparam integer LANES = {n};

genvar k;
generate
    for (k = 0; k < LANES - 1; k = k + 1) begin : lane
        localparam integer DEPTH = LANES - 1 - k;
        // One packed vector per lane, as in the delay line: newest in the low bits.
        reg [{LANE}*DEPTH-1:0] sr;
        if (DEPTH == 1) begin : one
            always @(posedge clock) begin
                if (shift) sr <= d[{LANE}*k +: {LANE}];
            end
        end else begin : chain
            always @(posedge clock) begin
                if (shift) sr <= {{sr[{LANE}*(DEPTH-1)-1:0], d[{LANE}*k +: {LANE}]}};
            end
        end
        assign q[{LANE}*k +: {LANE}] = sr[{LANE}*DEPTH-1 -: {LANE}];
    end
endgenerate

assign q[{top}:{bot}] = d[{top}:{bot}];
",
                top = V - 1,
                bot = V - LANE,
            ),
            cores: String::new(),
        })
    }
}
