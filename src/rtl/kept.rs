//! A register that synthesis keeps as its own: `(* keep *)` on the process,
//! so yosys does not merge it with an equal register (opt_merge would leave
//! one flip-flop driving every copy's fanout across the die). Copies of a
//! register, one per group of lanes, are how the guided filter keeps its
//! shared control local ([`super::stall`]). Vivado replicates registers by
//! itself (phys_opt); the attribute only keeps yosys + nextpnr from undoing
//! the copies. Like [`super::reg::Reg`] it has no reset and no initial value.

use rust_hdl::prelude::*;

super::reg::register_block!(
    KeptReg,
    Verilog::Custom(crate::hdl::named(
        // Named by width: a core keeps copies of bits and of counters.
        &format!("kept_reg_{}bit", T::BITS),
        "// A copy of a register that synthesis must not merge with its equals.\n\
         (* keep *)\nalways @(posedge clock) begin\n    q <= d;\nend\n",
    ))
);
