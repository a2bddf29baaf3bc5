//! Simple dual-port block RAM: one write port, one read port with read
//! enable, registered read, one clock. `(* ram_style = "block" *)` makes
//! yosys and Vivado use RAMB18E1/RAMB36E1 even for shallow memories.
//!
//! The read enable is what a stalling pipeline needs: with `read_enable` low
//! the output register holds, so the read data stays aligned with a stalled
//! stage. A read and a write of the same address in one cycle return the old
//! contents (read-first), in the model and in the Verilog (non-blocking
//! assignments in two processes).
//!
//! [`SimpleDualPortRam::registered`] adds the block RAM's own output
//! register (DOA_REG in a RAMB18E1/RAMB36E1): read data arrives two enabled
//! cycles after its address instead of one. Both registers move on
//! `read_enable`. Without it a path starts at the RAM's 2.45 ns clock-to-out
//! (7-series, yosys's cell library), which leaves no room for logic at
//! 150 MHz; with it the RAM's clock-to-out is about 0.9 ns (Vivado folds the
//! second register into the RAM; yosys keeps it as flip-flops).
//!
//! `depth` is a generation-time parameter (any value >= 2); the address port is
//! `A` bits wide and only its low `clog2(depth)` bits are used. Addresses at
//! or above `depth` are undefined (the model reads zero and ignores writes).

use rust_hdl::prelude::*;

#[derive(LogicBlock)]
pub struct SimpleDualPortRam<T: Synth, const A: usize> {
    pub clock: Signal<In, Clock>,
    pub write_enable: Signal<In, Bit>,
    pub write_address: Signal<In, Bits<A>>,
    pub write_data: Signal<In, T>,
    pub read_enable: Signal<In, Bit>,
    pub read_address: Signal<In, Bits<A>>,
    pub read_data: Signal<Out, T>,
    _depth: usize,
    _output_register: bool,
    _read_word: T,
    _mem: Vec<T>,
}

/// Address bits a memory of `depth` words needs.
pub fn address_bits(depth: usize) -> usize {
    let mut b = 1;
    while (1usize << b) < depth {
        b += 1;
    }
    b
}

impl<T: Synth, const A: usize> SimpleDualPortRam<T, A> {
    /// A RAM of `depth` words of type `T` (`T::BITS` wide). Panics if `depth < 2` or if `A`
    /// address bits cannot reach `depth - 1` (a generation-time bug).
    pub fn new(depth: usize) -> Self {
        assert!(depth >= 2, "SimpleDualPortRam: depth must be at least 2");
        assert!(
            address_bits(depth) <= A,
            "SimpleDualPortRam: {A} address bits cannot address {depth} words"
        );
        Self {
            clock: Default::default(),
            write_enable: Default::default(),
            write_address: Default::default(),
            write_data: Default::default(),
            read_enable: Default::default(),
            read_address: Default::default(),
            read_data: Default::default(),
            _depth: depth,
            _output_register: false,
            _read_word: T::default(),
            _mem: vec![T::default(); depth],
        }
    }

    /// The same RAM with its output register: read latency 2.
    pub fn registered(depth: usize) -> Self {
        Self {
            _output_register: true,
            ..Self::new(depth)
        }
    }

    /// Enabled cycles from a read address to its data.
    pub fn read_latency(&self) -> usize {
        1 + usize::from(self._output_register)
    }

    pub fn depth(&self) -> usize {
        self._depth
    }
}

fn addr_index<const A: usize>(a: Bits<A>, depth: usize) -> Option<usize> {
    // Only the low address_bits(depth) bits are wired (as in the Verilog).
    let ab = address_bits(depth);
    let mut v = 0usize;
    for i in 0..ab.min(A) {
        if a.get_bit(i) {
            v |= 1 << i;
        }
    }
    (v < depth).then_some(v)
}

impl<T: Synth, const A: usize> Logic for SimpleDualPortRam<T, A> {
    fn update(&mut self) {
        if self.clock.pos_edge() {
            // Read first, then write: read-first semantics.
            if self.read_enable.val() {
                let word = addr_index(self.read_address.val(), self._depth)
                    .map(|i| self._mem[i])
                    .unwrap_or_default();
                if self._output_register {
                    self.read_data.next = self._read_word;
                    self._read_word = word;
                } else {
                    self.read_data.next = word;
                }
            }
            if self.write_enable.val() {
                if let Some(i) = addr_index(self.write_address.val(), self._depth) {
                    self._mem[i] = self.write_data.val();
                }
            }
        }
    }

    fn connect(&mut self) {
        self.read_data.connect();
    }

    fn hdl(&self) -> Verilog {
        // One text for every depth, width and output mode: the numbers are
        // localparams (the backend makes the differing ones parameters) and
        // the modes generate branches, so a core has one `ram_sdp` module.
        let ab = address_bits(self._depth);
        Verilog::Custom(crate::hdl::named(
            "ram_sdp",
            format!(
                "\
localparam integer ADDRESS_W = {A};
localparam integer USED_W = {ab};
localparam integer OUTPUT_REG = {oreg};
// USED_W = clog2(depth) address bits are wired. OUTPUT_REG = 1: the RAM's
// output register (DOA_REG), read latency 2; 0: read latency 1.
(* ram_style = \"block\" *)
reg [{dm}:0] mem [0:{last}];

always @(posedge clock) begin
    if (write_enable) begin
        mem[write_address[USED_W-1:0]] <= write_data;
    end
end

generate
    if (OUTPUT_REG != 0) begin : doa_reg
        reg [{dm}:0] read_word;
        always @(posedge clock) begin
            if (read_enable) begin
                read_word <= mem[read_address[USED_W-1:0]];
                read_data <= read_word;
            end
        end
    end else begin : no_doa_reg
        always @(posedge clock) begin
            if (read_enable) begin
                read_data <= mem[read_address[USED_W-1:0]];
            end
        end
    end
    if (USED_W < ADDRESS_W) begin : unwired
        // Address bits above clog2(depth) are not wired.
        wire unused_ok = &{{1'b0, write_address[ADDRESS_W-1:USED_W], read_address[ADDRESS_W-1:USED_W], 1'b0}};
    end
endgenerate
",
                oreg = u8::from(self._output_register),
                dm = T::BITS - 1,
                last = self._depth - 1,
            ),
        ))
    }
}
