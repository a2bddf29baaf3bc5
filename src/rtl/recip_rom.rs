//! The shared reciprocal table: `recip = floor(2^23 / m)` for the 12-bit
//! normalised denominator m in [2^11, 2^12) (`model::guidance::reciprocal`).
//! 2048 words of 13 bits, registered read with enable: one block RAM, read
//! once per pixel and fed to every GIFU.

use crate::model::guidance::{reciprocal, MANT_BITS};
use rust_hdl::prelude::*;

/// Table entries: one per mantissa with the top bit set.
pub const ROM_DEPTH: usize = 1 << (MANT_BITS - 1);

#[derive(LogicBlock, Default)]
pub struct RecipRom {
    pub clock: Signal<In, Clock>,
    pub enable: Signal<In, Bit>,
    /// The mantissa's low 11 bits (its top bit is always 1).
    pub address: Signal<In, Bits<11>>,
    pub data: Signal<Out, Bits<13>>,
}

/// The table's contents, from the golden model's own reciprocal.
pub fn table() -> Vec<u32> {
    (0..ROM_DEPTH)
        .map(|k| reciprocal((ROM_DEPTH + k) as u32))
        .collect()
}

impl Logic for RecipRom {
    fn update(&mut self) {
        if self.clock.pos_edge() && self.enable.val() {
            let k = self.address.val().index();
            self.data.next = (reciprocal((ROM_DEPTH + k) as u32) as u64).into();
        }
    }
    fn connect(&mut self) {
        self.data.connect();
    }
    fn hdl(&self) -> Verilog {
        let mut init = String::new();
        for (k, v) in table().iter().enumerate() {
            init.push_str(&format!("    recip_table[{k}] = 13'd{v};\n"));
        }
        Verilog::Custom(crate::hdl::named(
            "recip_rom",
            format!(
                "\
// floor(2^23 / (2048 + address)), from the golden model.
(* rom_style = \"block\" *)
reg [12:0] recip_table [0:{last}];

initial begin
{init}end

always @(posedge clock) begin
    if (enable) begin
        data <= recip_table[address];
    end
end
",
                last = ROM_DEPTH - 1
            ),
        ))
    }
}
