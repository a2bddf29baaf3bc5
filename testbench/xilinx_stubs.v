// Behavioural stand-ins for the Xilinx primitives that the VC707 wrapper
// (<core>_vc707.v) instantiates, for `verilator --lint-only -Wall` only.
// They have the real primitives' port names and the parameters the wrapper
// sets (yosys checks the wrapper against Xilinx's own cell library as well);
// they do not model the primitives. Never synthesise or ship these.
/* verilator lint_off UNUSEDPARAM */
/* verilator lint_off UNUSEDSIGNAL */
/* verilator lint_off DECLFILENAME */
/* verilator lint_off MULTITOP */

module IBUFDS #(
    parameter DIFF_TERM = "FALSE",
    parameter IOSTANDARD = "DEFAULT"
) (
    output wire O,
    input wire I,
    input wire IB
);
    assign O = I;
endmodule

module BUFG (
    output wire O,
    input wire I
);
    assign O = I;
endmodule

module MMCME2_BASE #(
    parameter BANDWIDTH = "OPTIMIZED",
    parameter real CLKIN1_PERIOD = 0.0,
    parameter integer DIVCLK_DIVIDE = 1,
    parameter real CLKFBOUT_MULT_F = 5.0,
    parameter real CLKFBOUT_PHASE = 0.0,
    parameter real CLKOUT0_DIVIDE_F = 1.0,
    parameter real CLKOUT0_PHASE = 0.0,
    parameter real CLKOUT0_DUTY_CYCLE = 0.5,
    parameter real REF_JITTER1 = 0.01,
    parameter STARTUP_WAIT = "FALSE"
) (
    input wire CLKIN1,
    input wire CLKFBIN,
    input wire RST,
    input wire PWRDWN,
    output wire CLKFBOUT,
    output wire CLKFBOUTB,
    output wire CLKOUT0,
    output wire CLKOUT0B,
    output wire CLKOUT1,
    output wire CLKOUT1B,
    output wire CLKOUT2,
    output wire CLKOUT2B,
    output wire CLKOUT3,
    output wire CLKOUT3B,
    output wire CLKOUT4,
    output wire CLKOUT5,
    output wire CLKOUT6,
    output wire LOCKED
);
    // Stand-in: the input clock passes through; locked unless in reset.
    assign CLKFBOUT = CLKIN1;
    assign CLKFBOUTB = ~CLKIN1;
    assign CLKOUT0 = CLKIN1;
    assign CLKOUT0B = ~CLKIN1;
    assign CLKOUT1 = CLKIN1;
    assign CLKOUT1B = ~CLKIN1;
    assign CLKOUT2 = CLKIN1;
    assign CLKOUT2B = ~CLKIN1;
    assign CLKOUT3 = CLKIN1;
    assign CLKOUT3B = ~CLKIN1;
    assign CLKOUT4 = CLKIN1;
    assign CLKOUT5 = CLKIN1;
    assign CLKOUT6 = CLKIN1;
    assign LOCKED = ~RST & ~PWRDWN;
endmodule
