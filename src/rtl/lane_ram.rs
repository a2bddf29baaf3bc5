//! Block RAM shared by the lanes of the guided filter: every lane of a
//! segment reads and writes the same address in the same cycle, so their
//! words sit side by side in one wide memory ("lanes packed side by side").
//! Each lane keeps exactly its own width (`widths[k]` bits of its 32-bit
//! port), so the RAM holds no padding.
//!
//! Depth and banks: a block RAM is a power of two deep at every width, and
//! the guided filter's rows are not (1280 or 2560 columns). A banked memory
//! is cut into power-of-two banks (2560 = 2048 + 512, 17920 = 16384 + 1024 +
//! 512), each filled to the last word, and the registered read data of the
//! addressed bank is selected by a registered bank index: one small mux per
//! read bit, which synthesis folds into the adder a row buffer usually
//! feeds. An unbanked memory is one bank of the next power of two (no mux).
//!
//! A *split* memory of two banks leaves the select to its reader instead
//! (`rd` is bank 0's word, `rd_hi` bank 1's, `rd_bank` which one was
//! addressed), so a reader that adds or masks the word folds the select into
//! that logic.
//!
//! Ports read first: a read and a write of the same address in one cycle
//! return the old word (`PackedRam`, and each port of `PackedTdpRam`).
//! Addresses are 16 bits; reading at or above `depth` is undefined (the model
//! returns zeros) and such writes are ignored.

use rust_hdl::prelude::*;

use super::bram::address_bits;

/// Width of a lane port (a lane uses its low `widths[k]` bits).
pub const LANE_PORT_BITS: usize = 32;

/// Power-of-two banks covering `depth`, largest first (each bank's base is a
/// multiple of its size). Unbanked: one bank of the next power of two.
pub fn banks(depth: usize, banked: bool) -> Vec<usize> {
    assert!((2..=1 << 16).contains(&depth), "lane RAM depth {depth}");
    if !banked {
        return vec![1 << address_bits(depth)];
    }
    let mut v = vec![];
    let mut rem = depth;
    while rem > 0 {
        let b = if v.len() == 2 {
            1 << address_bits(rem.max(2))
        } else {
            1 << (usize::BITS - 1 - rem.leading_zeros())
        };
        v.push(b);
        rem = rem.saturating_sub(b);
    }
    v
}

/// Words of storage the banks allocate (the block RAM a synthesis tool sees).
pub fn allocated_depth(depth: usize, banked: bool) -> usize {
    banks(depth, banked).iter().sum()
}

/// One read port of a [`Layout`]'s Verilog.
#[derive(Clone, Copy)]
struct ReadPort<'a> {
    /// Its name prefix (`a`, `b` or `r`).
    p: &'a str,
    addr: &'a str,
    en: &'a str,
    /// The port's write enable, for a port that also writes.
    write: Option<&'a str>,
    /// The lanes' port names (`<out>_k`).
    out: &'a str,
    /// The lanes of bank 0 in `<out>_k`, of bank 1 in `<out>_hi_k`, and the
    /// bank index in `<out>_bank`, instead of the selected word.
    split: bool,
    /// The port's output register (the block RAM's DOA/DOB_REG) and its
    /// enable: the lanes then come from it, one cycle later.
    regce: Option<&'a str>,
    /// In a disjoint memory, the write this port's read must not meet: its
    /// enable and address (the other port's, or the write port's).
    collides: Option<(&'a str, &'a str)>,
}

/// The Verilog shared by both memories: declarations of the banks, the
/// packed write word, and per read port the registered bank data, the bank
/// index and the lane outputs.
struct Layout {
    widths: Vec<usize>,
    banks: Vec<usize>,
    /// The reader never reads the word written in the same cycle
    /// ([`PackedRam::disjoint`]): the banks say so to yosys.
    disjoint: bool,
}

impl Layout {
    fn total(&self) -> usize {
        self.widths.iter().sum()
    }
    /// The module's name: its kind, words and word width (`lane_ram_sdp_2560x254`),
    /// so that the variants of one core say what they are.
    fn module_name(&self, kind: &str) -> String {
        format!(
            "{kind}_{}x{}",
            self.banks.iter().sum::<usize>(),
            self.total()
        )
    }
    fn bases(&self) -> Vec<usize> {
        let mut b = 0;
        self.banks
            .iter()
            .map(|s| {
                let base = b;
                b += s;
                base
            })
            .collect()
    }
    /// `addr` lies in bank `k` (bases are aligned to their bank's size).
    fn in_bank(&self, addr: &str, k: usize) -> String {
        let lg = address_bits(self.banks[k]);
        let base = self.bases()[k];
        if lg >= 16 {
            "1'b1".into()
        } else {
            format!("({addr}[15:{lg}] == {}'d{})", 16 - lg, base >> lg)
        }
    }
    fn index(&self, addr: &str, k: usize) -> String {
        format!("{addr}[{}:0]", address_bits(self.banks[k]) - 1)
    }
    fn declarations(&self) -> String {
        let t = self.total();
        let mut s = format!(
            "// {} lanes in one {t}-bit word (lane k in its own width); banks of {:?} words.\n",
            self.widths.len(),
            self.banks
        );
        for (k, b) in self.banks.iter().enumerate() {
            s.push_str(&format!(
                "(* ram_style = \"block\"{} *)\nreg [{}:0] bank_{k} [0:{}];\n",
                if self.disjoint { ", no_rw_check" } else { "" },
                t - 1,
                b - 1
            ));
        }
        // Lane k of a port is its bits [k * LANE_PORT_BITS +: LANE_PORT_BITS].
        let parts: Vec<String> = (0..self.widths.len())
            .rev()
            .map(|k| lane_bits("wd", k, self.widths[k], 0))
            .collect();
        s.push_str(&format!(
            "wire [{}:0] wdata = {{{}}};\n",
            t - 1,
            parts.join(", ")
        ));
        let unused: Vec<String> = (0..self.widths.len())
            .filter(|&k| self.widths[k] < LANE_PORT_BITS)
            .map(|k| lane_bits("wd", k, LANE_PORT_BITS - self.widths[k], self.widths[k]))
            .collect();
        if !unused.is_empty() {
            s.push_str(&format!(
                "// Lane port bits above each lane's width are not stored.\nwire unused_ok = &{{1'b0, {}, 1'b0}};\n",
                unused.join(", ")
            ));
        }
        s
    }
    /// A read port: registered bank words, the registered bank index, and
    /// the lanes `<out>_k`.
    fn read_port(&self, port: &ReadPort) -> String {
        let ReadPort {
            p,
            addr,
            en,
            write,
            out,
            split,
            regce,
            collides,
        } = *port;
        let t = self.total();
        let nb = self.banks.len();
        let mut s = String::new();
        for k in 0..nb {
            s.push_str(&format!("reg [{}:0] {p}_word_{k};\n", t - 1));
        }
        // With an output register, `<p>_data_k` (and `<p>_bank_q`) are what
        // the lanes see: the bank select comes after the register.
        let (data, bank) = if regce.is_some() {
            for k in 0..nb {
                s.push_str(&format!("reg [{}:0] {p}_data_{k};\n", t - 1));
            }
            (format!("{p}_data"), format!("{p}_bank_q"))
        } else {
            (format!("{p}_word"), format!("{p}_bank"))
        };
        let sel_bits = address_bits(nb.max(2));
        if nb > 1 {
            s.push_str(&format!("reg [{}:0] {p}_bank;\n", sel_bits - 1));
            if regce.is_some() {
                s.push_str(&format!("reg [{}:0] {p}_bank_q;\n", sel_bits - 1));
            }
        }
        if !split {
            s.push_str(&format!("reg [{}:0] {p}_word;\n", t - 1));
        }
        s.push('\n');
        for k in 0..nb {
            s.push_str("always @(posedge clock) begin\n");
            s.push_str(&format!("    if ({en}) begin\n"));
            if let Some(we) = write {
                s.push_str(&format!(
                    "        if ({we} && {}) begin\n            bank_{k}[{}] <= wdata;\n        end\n",
                    self.in_bank(addr, k),
                    self.index(addr, k)
                ));
            }
            s.push_str(&format!(
                "        {p}_word_{k} <= bank_{k}[{}];\n",
                self.index(addr, k)
            ));
            if let Some((we, wa)) = collides.filter(|_| self.disjoint) {
                // As the model: a collision reads the word inverted in
                // simulation, so a reader that used one fails its regression.
                // (A port that writes collides with itself at every write.)
                let same = if wa == addr {
                    String::new()
                } else {
                    format!(" && ({wa} == {addr})")
                };
                s.push_str(&format!(
                    "`ifndef SYNTHESIS\n        // Undefined in the block RAM (no_rw_check): inverted in simulation.\n        \
                     if ({we} && {}{same}) begin\n            \
                     {p}_word_{k} <= ~bank_{k}[{}];\n        end\n`endif\n",
                    self.in_bank(wa, k),
                    self.index(addr, k)
                ));
            }
            s.push_str("    end\nend\n\n");
        }
        if nb > 1 {
            s.push_str(&format!(
                "always @(posedge clock) begin\n    if ({en}) begin\n"
            ));
            // Highest matching bank last, so the right one wins.
            s.push_str(&format!("        {p}_bank <= {sel_bits}'d0;\n"));
            for k in 1..nb {
                s.push_str(&format!(
                    "        if ({}) begin\n            {p}_bank <= {sel_bits}'d{k};\n        end\n",
                    self.in_bank(addr, k)
                ));
            }
            s.push_str("    end\nend\n\n");
        }
        if let Some(ce) = regce {
            s.push_str(&format!(
                "always @(posedge clock) begin\n    if ({ce}) begin\n"
            ));
            for k in 0..nb {
                s.push_str(&format!("        {p}_data_{k} <= {p}_word_{k};\n"));
            }
            if nb > 1 {
                s.push_str(&format!("        {p}_bank_q <= {p}_bank;\n"));
            }
            s.push_str("    end\nend\n\n");
        }
        if nb > 1 {
            if !split {
                s.push_str(&format!("always @(*) begin\n    case ({bank})\n"));
                for k in 1..nb {
                    s.push_str(&format!(
                        "        {sel_bits}'d{k}: {p}_word = {data}_{k};\n"
                    ));
                }
                s.push_str(&format!(
                    "        default: {p}_word = {data}_0;\n    endcase\nend\n\n"
                ));
            }
        } else {
            if !split {
                s.push_str(&format!(
                    "always @(*) begin\n    {p}_word = {data}_0;\nend\n\n"
                ));
            }
            let lg = address_bits(self.banks[0]);
            if write.is_none() && lg < 16 {
                // One bank: only its index bits address it.
                s.push_str(&format!(
                    "wire unused_{p} = &{{1'b0, {addr}[15:{lg}], 1'b0}};\n\n"
                ));
            }
        }
        s.push_str("always @(*) begin\n");
        let words: Vec<(String, String)> = if split {
            let hi = if nb > 1 {
                format!("{data}_1")
            } else {
                format!("{t}'d0")
            };
            vec![
                (out.to_string(), format!("{data}_0")),
                (format!("{out}_hi"), hi),
            ]
        } else {
            vec![(out.to_string(), format!("{p}_word"))]
        };
        for (name, word) in &words {
            let mut off = 0;
            for (k, &w) in self.widths.iter().enumerate() {
                let pad = LANE_PORT_BITS - w;
                let slice = if word.contains('\'') {
                    format!("{w}'d0")
                } else {
                    format!("{word}[{}:{off}]", off + w - 1)
                };
                let lane = format!("{name}[{} +: {LANE_PORT_BITS}]", k * LANE_PORT_BITS);
                if pad > 0 {
                    s.push_str(&format!("    {lane} = {{{pad}'d0, {slice}}};\n"));
                } else {
                    s.push_str(&format!("    {lane} = {slice};\n"));
                }
                off += w;
            }
        }
        if split {
            if nb > 1 {
                s.push_str(&format!("    {out}_bank = {bank}[0];\n"));
            } else {
                s.push_str(&format!("    {out}_bank = 1'b0;\n"));
            }
        }
        s.push_str("end\n");
        s
    }
}

/// Bits `lo..lo + n` of lane `k` of the bus port `port`.
fn lane_bits(port: &str, k: usize, n: usize, lo: usize) -> String {
    let b = k * LANE_PORT_BITS + lo;
    if n == 1 {
        format!("{port}[{b}]")
    } else {
        format!("{port}[{}:{b}]", b + n - 1)
    }
}

fn check_widths(widths: &[usize]) {
    assert!(
        !widths.is_empty() && widths.iter().all(|&w| (1..=LANE_PORT_BITS).contains(&w)),
        "lane RAM widths {widths:?} must be 1..={LANE_PORT_BITS}"
    );
}

/// The model of a memory: `depth` words, one value per lane.
#[derive(Clone, Debug)]
struct Store {
    widths: Vec<usize>,
    words: Vec<Vec<u32>>,
}

impl Store {
    fn new(depth: usize, widths: &[usize]) -> Self {
        Store {
            widths: widths.to_vec(),
            words: vec![vec![0; widths.len()]; depth],
        }
    }
    fn read(&self, a: Bits<16>) -> Option<&Vec<u32>> {
        self.words.get(a.index())
    }
    fn write(&mut self, a: Bits<16>, lanes: &[Signal<In, Bits<LANE_PORT_BITS>>]) {
        let widths = self.widths.clone();
        if let Some(w) = self.words.get_mut(a.index()) {
            for (k, v) in w.iter_mut().enumerate() {
                let mask = if widths[k] == 32 {
                    u32::MAX
                } else {
                    (1u32 << widths[k]) - 1
                };
                *v = (lanes[k].val().index() as u32) & mask;
            }
        }
    }
}

/// Simple dual-port lane memory: one write port, one read port with enable.
#[derive(LogicBlock)]
pub struct PackedRam {
    pub clock: Signal<In, Clock>,
    pub write_enable: Signal<In, Bit>,
    pub write_address: Signal<In, Bits<16>>,
    pub wd: Vec<Signal<In, Bits<LANE_PORT_BITS>>>,
    pub read_enable: Signal<In, Bit>,
    pub read_address: Signal<In, Bits<16>>,
    pub rd: Vec<Signal<Out, Bits<LANE_PORT_BITS>>>,
    /// Split memories only: bank 1's lanes and the addressed bank.
    pub rd_hi: Vec<Signal<Out, Bits<LANE_PORT_BITS>>>,
    pub rd_bank: Signal<Out, Bit>,
    /// With an output register ([`PackedRam::registered`]): its enable, the
    /// reader's pipeline enable (one signal, else none).
    pub read_ce: Vec<Signal<In, Bit>>,
    _split: bool,
    _disjoint: bool,
    _layout_widths: Vec<usize>,
    _banks: Vec<usize>,
    _store: Store,
    /// The RAM's output latch: each lane's bank-0 and bank-1 word, and
    /// whether bank 1 was addressed.
    _lo: Vec<u64>,
    _hi: Vec<u64>,
    _hi_bank: bool,
}

impl PackedRam {
    /// `depth` words of one lane per entry of `widths` (bits each).
    pub fn new(depth: usize, widths: &[usize], banked: bool) -> Self {
        Self::build(depth, widths, banked, false)
    }

    /// A banked memory whose reader selects the bank. Only a memory of at
    /// most two banks splits; a deeper one selects its word itself and
    /// drives `rd_hi` and `rd_bank` with zeros, so the reader stays correct.
    pub fn split(depth: usize, widths: &[usize]) -> Self {
        Self::build(depth, widths, true, true)
    }

    fn build(depth: usize, widths: &[usize], banked: bool, split_ports: bool) -> Self {
        check_widths(widths);
        let split = split_ports && banks(depth, banked).len() <= 2;
        PackedRam {
            clock: Default::default(),
            write_enable: Default::default(),
            write_address: Default::default(),
            wd: widths.iter().map(|_| Default::default()).collect(),
            read_enable: Default::default(),
            read_address: Default::default(),
            rd: widths.iter().map(|_| Default::default()).collect(),
            rd_hi: if split_ports {
                widths.iter().map(|_| Default::default()).collect()
            } else {
                vec![]
            },
            rd_bank: Default::default(),
            read_ce: vec![],
            _split: split,
            _disjoint: false,
            _layout_widths: widths.to_vec(),
            _banks: banks(depth, banked),
            _store: Store::new(depth, widths),
            _lo: vec![0; widths.len()],
            _hi: vec![0; widths.len()],
            _hi_bank: false,
        }
    }

    /// The same memory with a fabric register after the RAM's output latch,
    /// enabled by `read_ce`: read latency 2, as [`PackedTdpRam`]'s. On an
    /// ECP5 the DP16KD's clock-to-out (5.8 ns at speed 6) and the route to
    /// its readers then fill a cycle of their own.
    pub fn registered(mut self) -> Self {
        self.read_ce = vec![Default::default()];
        self
    }

    /// The same memory for a reader that never reads the word being written
    /// in the same cycle. Yosys otherwise keeps the Verilog's read-first
    /// collision on an ECP5 by emulating it (the write delayed a cycle in
    /// fabric registers, an address compare and a multiplexer after the
    /// block RAM: an FF and a LUT4 per bit, on the read path); with
    /// `no_rw_check` it maps the banks as they are. The model makes such a
    /// read detectable: it returns every lane's stored value inverted, so a
    /// reader that used one would differ from the golden model.
    pub fn disjoint(mut self) -> Self {
        self._disjoint = true;
        self
    }

    fn layout(&self) -> Layout {
        Layout {
            widths: self._layout_widths.clone(),
            banks: self._banks.clone(),
            disjoint: self._disjoint,
        }
    }

    /// The output ports take the RAM's output latch.
    fn drive_outputs(&mut self) {
        for (rd, &v) in self.rd.iter_mut().zip(&self._lo) {
            rd.next = v.into();
        }
        for (rd, &v) in self.rd_hi.iter_mut().zip(&self._hi) {
            rd.next = v.into();
        }
        self.rd_bank.next = self._hi_bank;
    }

    /// Words its banks allocate and each lane's width: the bits it holds.
    pub fn shape(&self) -> (usize, &[usize]) {
        (self._banks.iter().sum(), &self._layout_widths)
    }
}

impl Logic for PackedRam {
    fn update(&mut self) {
        if self.clock.pos_edge() {
            let registered = !self.read_ce.is_empty();
            // The output register takes the latch as it was before this edge.
            if registered && self.read_ce[0].val() {
                self.drive_outputs();
            }
            if self.read_enable.val() {
                let a = self.read_address.val();
                let word = self._store.read(a).cloned();
                let b0 = self._banks[0];
                let hi = self._split && a.index() >= b0;
                // A collision the memory does not define (see `disjoint`).
                let poison = self._disjoint
                    && self.write_enable.val()
                    && self.write_address.val() == a
                    && word.is_some();
                for k in 0..self._lo.len() {
                    let mut v = word.as_ref().map_or(0, |w| w[k]) as u64;
                    if poison {
                        v = !v & ((1u64 << self._layout_widths[k]) - 1);
                    }
                    if hi {
                        self._hi[k] = v;
                    } else {
                        self._lo[k] = v;
                    }
                }
                self._hi_bank = hi;
                if !registered {
                    self.drive_outputs();
                }
            }
            if self.write_enable.val() {
                self._store.write(self.write_address.val(), &self.wd);
            }
        }
    }
    fn connect(&mut self) {
        for r in self.rd.iter_mut().chain(self.rd_hi.iter_mut()) {
            r.connect();
        }
        self.rd_bank.connect();
    }
    fn hdl(&self) -> Verilog {
        let l = self.layout();
        let mut s = l.declarations();
        s.push('\n');
        // The write port: one process per bank.
        for k in 0..l.banks.len() {
            s.push_str(&format!(
                "always @(posedge clock) begin\n    if (write_enable && {}) begin\n        bank_{k}[{}] <= wdata;\n    end\nend\n\n",
                l.in_bank("write_address", k),
                l.index("write_address", k)
            ));
        }
        s.push_str(&l.read_port(&ReadPort {
            p: "r",
            addr: "read_address",
            en: "read_enable",
            write: None,
            out: "rd",
            split: self._split,
            regce: (!self.read_ce.is_empty()).then_some("read_ce"),
            collides: Some(("write_enable", "write_address")),
        }));
        if !self._split {
            // Constants as assignments: `always @(*)` with nothing to read
            // never runs in an event-driven (four-state) simulator.
            if !self.rd_hi.is_empty() {
                let w = self.rd_hi.len() * LANE_PORT_BITS;
                s.push_str(&format!("assign rd_hi = {w}'d0;\n"));
            }
            s.push_str("assign rd_bank = 1'b0;\n");
        }
        let kind = match (self.read_ce.is_empty(), self._disjoint) {
            (true, false) => "lane_ram_sdp",
            (false, false) => "lane_ram_sdp_reg",
            (true, true) => "lane_ram_sdp_disjoint",
            (false, true) => "lane_ram_sdp_reg_disjoint",
        };
        Verilog::Custom(crate::hdl::named(
            &l.module_name(kind),
            crate::hdl::bus_ports(s),
        ))
    }
}

/// Dual-port lane memory: port A reads (first) and may write `wd` at the same
/// address, port B reads. Read latency 2: a read enabled in one cycle is
/// in the RAM's output latch after the edge, and in its output register
/// (`a_rd`, `b_rd`) after the next edge with `read_ce` (the reader's
/// pipeline enable), so no logic but the bank select follows the RAM.
#[derive(LogicBlock)]
pub struct PackedTdpRam {
    pub clock: Signal<In, Clock>,
    /// Both ports' output registers move on this enable.
    pub read_ce: Signal<In, Bit>,
    pub wd: Vec<Signal<In, Bits<LANE_PORT_BITS>>>,
    pub a_enable: Signal<In, Bit>,
    pub a_write: Signal<In, Bit>,
    pub a_address: Signal<In, Bits<16>>,
    pub a_rd: Vec<Signal<Out, Bits<LANE_PORT_BITS>>>,
    /// Port B reads only: one write port, so every family maps the memory
    /// (ECP5's DP16KD takes a port that reads and writes one address plus a
    /// port that reads; yosys finds no mapping for two writing ports).
    pub b_enable: Signal<In, Bit>,
    pub b_address: Signal<In, Bits<16>>,
    pub b_rd: Vec<Signal<Out, Bits<LANE_PORT_BITS>>>,
    _disjoint: bool,
    _layout_widths: Vec<usize>,
    _banks: Vec<usize>,
    _store: Store,
    // The model's output latches (the word read, before the register).
    _a_latch: Vec<u32>,
    _b_latch: Vec<u32>,
}

impl PackedTdpRam {
    pub fn new(depth: usize, widths: &[usize], banked: bool) -> Self {
        check_widths(widths);
        PackedTdpRam {
            clock: Default::default(),
            wd: widths.iter().map(|_| Default::default()).collect(),
            a_enable: Default::default(),
            a_write: Default::default(),
            a_address: Default::default(),
            a_rd: widths.iter().map(|_| Default::default()).collect(),
            b_enable: Default::default(),
            b_address: Default::default(),
            b_rd: widths.iter().map(|_| Default::default()).collect(),
            read_ce: Default::default(),
            _disjoint: false,
            _layout_widths: widths.to_vec(),
            _banks: banks(depth, banked),
            _store: Store::new(depth, widths),
            _a_latch: vec![0; widths.len()],
            _b_latch: vec![0; widths.len()],
        }
    }

    /// The same memory for readers that never use a read of the word being
    /// written in that cycle, by either port: port A's own read while it
    /// writes included ([`PackedRam::disjoint`]). Such a read returns every
    /// lane inverted in the model and in simulation.
    pub fn disjoint(mut self) -> Self {
        self._disjoint = true;
        self
    }

    /// Words its banks allocate and each lane's width: the bits it holds.
    pub fn shape(&self) -> (usize, &[usize]) {
        (self._banks.iter().sum(), &self._layout_widths)
    }

    fn layout(&self) -> Layout {
        Layout {
            widths: self._layout_widths.clone(),
            banks: self._banks.clone(),
            disjoint: self._disjoint,
        }
    }
}

/// The word read, each lane inverted (to its width) where `poison`.
fn latch_word(word: Option<Vec<u32>>, widths: &[usize], poison: bool) -> Vec<u32> {
    let mut w = word.unwrap_or_else(|| vec![0; widths.len()]);
    if poison {
        for (v, &b) in w.iter_mut().zip(widths) {
            *v = !*v & ((1u64 << b) - 1) as u32;
        }
    }
    w
}

impl Logic for PackedTdpRam {
    fn update(&mut self) {
        if self.clock.pos_edge() {
            if self.read_ce.val() {
                for (rd, &v) in self.a_rd.iter_mut().zip(&self._a_latch) {
                    rd.next = (v as u64).into();
                }
                for (rd, &v) in self.b_rd.iter_mut().zip(&self._b_latch) {
                    rd.next = (v as u64).into();
                }
            }
            let ra = self._store.read(self.a_address.val()).cloned();
            let rb = self._store.read(self.b_address.val()).cloned();
            // Port A's write: in a disjoint memory every read of its word in
            // this cycle is undefined (see `disjoint`).
            let writes = self.a_enable.val() && self.a_write.val();
            let a_poison = self._disjoint && writes && ra.is_some();
            let b_poison = a_poison && self.b_address.val() == self.a_address.val();
            if self.a_enable.val() {
                self._a_latch = latch_word(ra, &self._layout_widths, a_poison);
            }
            if self.b_enable.val() {
                self._b_latch = latch_word(rb, &self._layout_widths, b_poison);
            }
            if writes {
                self._store.write(self.a_address.val(), &self.wd);
            }
        }
    }
    fn connect(&mut self) {
        for r in self.a_rd.iter_mut().chain(self.b_rd.iter_mut()) {
            r.connect();
        }
    }
    fn hdl(&self) -> Verilog {
        let l = self.layout();
        let mut s = l.declarations();
        s.push('\n');
        s.push_str(&l.read_port(&ReadPort {
            p: "a",
            addr: "a_address",
            en: "a_enable",
            write: Some("a_write"),
            out: "a_rd",
            split: false,
            regce: Some("read_ce"),
            collides: Some(("a_write", "a_address")),
        }));
        s.push('\n');
        s.push_str(&l.read_port(&ReadPort {
            p: "b",
            addr: "b_address",
            en: "b_enable",
            write: None,
            out: "b_rd",
            split: false,
            regce: Some("read_ce"),
            collides: Some(("a_enable && a_write", "a_address")),
        }));
        let kind = if self._disjoint {
            "lane_ram_tdp_disjoint"
        } else {
            "lane_ram_tdp"
        };
        Verilog::Custom(crate::hdl::named(
            &l.module_name(kind),
            crate::hdl::bus_ports(s),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banks_cover_the_depth_in_aligned_powers_of_two() {
        assert_eq!(banks(2560, true), vec![2048, 512]);
        assert_eq!(banks(1280, true), vec![1024, 256]);
        assert_eq!(banks(17920, true), vec![16384, 1024, 512]);
        assert_eq!(banks(12800, true), vec![8192, 4096, 512]);
        assert_eq!(banks(100, true), vec![64, 32, 4]);
        assert_eq!(banks(99, true), vec![64, 32, 4]);
        assert_eq!(banks(2560, false), vec![4096]);
        assert_eq!(banks(1024, true), vec![1024]);
        for d in 2..3000 {
            let b = banks(d, true);
            assert!(b.len() <= 3 && b.iter().sum::<usize>() >= d, "{d}: {b:?}");
            let mut base = 0;
            for s in &b {
                assert!(s.is_power_of_two() && base % s == 0, "{d}: {b:?}");
                base += s;
            }
        }
    }
}
