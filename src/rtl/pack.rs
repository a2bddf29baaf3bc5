//! Concatenation of `N = V / W` lanes of `W` bits into one `V`-bit bus,
//! lane 0 in the lowest bits: `y = {parts[N-1], ..., parts[0]}`.
//!
//! rust-hdl kernels can read a slice of a wide signal (`get_bits` at a
//! loop-variable offset) but cannot assign one, so a block that produces one
//! value per lane (the cost volume's dmax costs) writes its lanes here.
//! Combinational; the lanes should come from registers.

use rust_hdl::prelude::*;

#[derive(LogicBlock)]
pub struct Pack<const W: usize, const V: usize> {
    pub parts: Vec<Signal<In, Bits<W>>>,
    pub y: Signal<Out, Bits<V>>,
}

impl<const W: usize, const V: usize> Default for Pack<W, V> {
    fn default() -> Self {
        assert!(
            W > 0 && V.is_multiple_of(W) && V > W,
            "Pack<{W}, {V}>: V must be a multiple (at least 2) of W"
        );
        Pack {
            parts: (0..V / W).map(|_| Default::default()).collect(),
            y: Default::default(),
        }
    }
}

impl<const W: usize, const V: usize> Logic for Pack<W, V> {
    fn update(&mut self) {
        let mut y = Bits::<V>::default();
        for (i, p) in self.parts.iter().enumerate() {
            y.set_bits::<W>(i * W, p.val());
        }
        self.y.next = y;
    }
    fn connect(&mut self) {
        self.y.connect();
    }
    fn hdl(&self) -> Verilog {
        // The lanes arrive as one bus (`bus_ports`), lane i at [i * W +: W]:
        // already the packed word.
        let s = "always @(*) begin\n    y = parts;\nend\n";
        Verilog::Custom(crate::hdl::named("pack", crate::hdl::bus_ports(s)))
    }
}
