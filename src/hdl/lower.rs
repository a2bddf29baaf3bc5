//! Renders one block instance as a Verilog module body.
//!
//! Every expression is typed (width, signedness) from the module's symbol
//! table, so the printer can
//! - size every literal at the width of the operand it meets,
//! - parenthesise every binary expression (rust-hdl prints `a & b == c`),
//! - zero- or sign-extend and truncate explicitly (no `& 16'hffff` masks,
//!   no context-dependent `$signed`),
//! - part-select an expression through a temporary register,
//! - size bit indices exactly (`clog2(width)` bits, as Verilator wants),
//! - track which bits are read, so unread bits are collected in one
//!   `unused_ok` net instead of a lint waiver.
//!
//! Child module names are left as placeholders (`\x01<index>\x02`) so that
//! structurally identical blocks give identical text and can be deduplicated.

use std::collections::{BTreeMap, BTreeSet};

use num_bigint::BigInt;
use num_traits::{One, ToPrimitive, Zero};
use rust_hdl::core::ast::{
    Verilog, VerilogBlock, VerilogBlockOrConditional, VerilogConditional, VerilogExpression,
    VerilogMatch, VerilogOp, VerilogOpUnary, VerilogStatement,
};
use rust_hdl::core::atom::AtomKind;

use super::collect::RawNode;
use super::error::HdlError;
use super::ir::Stmt;
use super::lanes;
use super::literal::{self, fits, fmt, wrap};
use super::names::NameSet;
use super::print;
use super::roll;
use super::{PortDir, PORT_PLACEHOLDER_END, PORT_PLACEHOLDER_START};

mod buses;
mod clocks;
mod custom;
mod dead_stores;
mod expr;
mod forward_buses;
mod forward_inputs;
mod forward_lanes;
mod instances;
mod merge_loops;
mod stmt;
mod symbols;
mod text;

use buses::{gather_buses, packed_localparam, OwnPorts};
use clocks::connect_clocks_directly;
use custom::{bare_register, indent_custom};
use dead_stores::drop_dead_stores;
use forward_buses::forward_copied_buses;
use forward_inputs::forward_copied_inputs;
use forward_lanes::forward_copied_lanes;
use instances::{connection, instance_loops, wrap_concat, Looped};
use merge_loops::merge_loops;
use text::{identifiers, last_loop_header, pair_decl, strip_cast, strip_parens};

/// A port of a rendered module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PortInfo {
    pub raw: String,
    pub vname: String,
    pub dir: PortDir,
    pub width: usize,
    pub signed: bool,
    /// The packed bus this port is an element of (`wd` for `wd$3`).
    pub bus: Option<String>,
    /// The element's lowest bit in that bus.
    pub lsb: usize,
}

/// A rendered module, without its name.
#[derive(Clone, Debug)]
pub(crate) struct Built {
    pub ports: Vec<PortInfo>,
    /// Everything after `module <name>`, child module names as placeholders.
    pub body: String,
    /// `Some` when the block is a bare register (`q <= d` on `clock`): its
    /// parent writes it in place and no module is emitted for it.
    pub register: Option<BareRegister>,
    /// The function a custom block names itself by ([`super::named`]).
    pub function: Option<String>,
}

/// A block whose whole body is `always @(posedge clock) q <= d;` (the
/// project's `Reg`, rust-hdl's `DFF`), possibly with an `initial` value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct BareRegister {
    /// The power-up value literal of a `DFF` (`1'h0`), none for a `Reg`.
    pub init: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SymKind {
    Input,
    Output,
    InOut,
    Const,
    Local,
    ChildIn,
    ChildOut,
    ChildInOut,
    Enum,
    Temp,
}

#[derive(Clone, Debug)]
struct Sym {
    /// The name, or for a lane the bits of its bus (`col_en[3]`,
    /// `in_cost[24 +: 8]`): what it is assigned through.
    vname: String,
    width: usize,
    signed: bool,
    kind: SymKind,
    value: Option<BigInt>,
    /// An element of a packed bus (or array): the bus and its lowest bit
    /// there (element k of an array of W-bit elements: k * W).
    lane: Option<(usize, usize)>,
    /// A sub-block input lane the kernel only copies from this symbol: the
    /// sub-block connects to it ([`forward_copied_lanes`]).
    src: Option<usize>,
    /// A single sub-block's input the kernel only copies from this value (a
    /// signal, bits of one, or a literal): the port connects to it
    /// ([`forward_copied_inputs`]), and the symbol is not declared.
    src_text: Option<String>,
}

/// Elements of one type gathered in a packed bus ([`lanes`]).
#[derive(Clone, Debug)]
struct Bus {
    name: String,
    /// Element width; the bus is `members.len() * elem` bits.
    elem: usize,
    /// Element symbols, lowest bits first.
    members: Vec<usize>,
    /// Its declaration keyword: `reg` or `wire` (ports: the direction).
    decl: &'static str,
    /// An unpacked array (`reg [23:0] tap [0:5]`, element k is `tap[k]`)
    /// instead of a packed bus: locals and in-place registers, which no
    /// port connects. Verilator keeps each element a machine word then;
    /// a packed bus of 24-bit lanes made it shift and mask across words
    /// (the column taps took 1.4x the instructions of one signal per lane).
    array: bool,
    /// Sub-block inputs the kernel only copies from one signal: the
    /// sub-blocks connect to that signal, and the bus is not written.
    source: Option<BusSource>,
}

#[derive(Clone, Debug)]
enum BusSource {
    /// `bus = {N{x}};`: every element is `x`.
    Broadcast(String),
    /// Every element is a copy of one signal or lane (`Sym::src`).
    Lanes,
}

/// A typed, rendered expression.
#[derive(Clone, Debug)]
struct Ex {
    text: String,
    /// `None`: a literal that takes the width of whatever it meets.
    w: Option<usize>,
    signed: bool,
    /// The value, when known at generation time (flexible or sized literal).
    konst: Option<BigInt>,
    /// A plain reference to this symbol (can be bit-selected directly). Its
    /// read is recorded when the text is used, so a later part-select can
    /// record only the bits it takes.
    sym: Option<usize>,
    /// Text is a parenthesised binary/unary expression.
    paren: bool,
    /// Width of a flexible literal as rust-hdl typed it (fallback only).
    own_w: usize,
}

impl Ex {
    fn flex(v: BigInt, own_w: usize) -> Ex {
        Ex {
            text: String::new(),
            w: None,
            signed: false,
            konst: Some(v),
            sym: None,
            paren: false,
            own_w,
        }
    }
    fn sized(v: &BigInt, w: usize, signed: bool) -> Ex {
        let u = wrap(v, w);
        Ex {
            text: fmt(&u, w, signed),
            w: Some(w),
            signed,
            konst: Some(u),
            sym: None,
            paren: false,
            own_w: w,
        }
    }
    fn expr(text: String, w: usize, signed: bool, paren: bool) -> Ex {
        Ex {
            text,
            w: Some(w),
            signed,
            konst: None,
            sym: None,
            paren,
            own_w: w,
        }
    }
    fn is_flex(&self) -> bool {
        self.w.is_none()
    }
}

/// Bits needed to index `w` positions (at least 1).
fn index_bits(w: usize) -> usize {
    let mut b = 1;
    while (1usize << b) < w {
        b += 1;
    }
    b
}

/// Lines of code with an indent level each.
#[derive(Default)]
struct Lines {
    v: Vec<(usize, String)>,
    level: usize,
}

impl Lines {
    fn at(level: usize) -> Lines {
        Lines { v: vec![], level }
    }
    fn line(&mut self, s: impl Into<String>) {
        self.v.push((self.level, s.into()));
    }
    fn render(&self, out: &mut String) {
        for (lvl, s) in &self.v {
            for _ in 0..*lvl {
                out.push_str("    ");
            }
            out.push_str(s);
            out.push('\n');
        }
    }
}

struct Ctx {
    module: String,
    syms: Vec<Sym>,
    by_raw: BTreeMap<String, usize>,
    names: NameSet,
    loops: Vec<(String, i64)>,
    /// Temporaries the expression being lowered needs, assigned before
    /// its statement.
    pre: Vec<Stmt>,
    read: Vec<Vec<bool>>,
    written: Vec<bool>,
    /// Assignments to each symbol (a copy forwards only a lane written once).
    writes: Vec<u32>,
    temps: Vec<usize>,
    buses: Vec<Bus>,
}

type R<T> = Result<T, HdlError>;

impl Ctx {
    /// An empty symbol table for the module at `module` (its path, for errors).
    fn new(module: String) -> Ctx {
        Ctx {
            module,
            syms: vec![],
            by_raw: BTreeMap::new(),
            names: NameSet::default(),
            loops: vec![],
            pre: vec![],
            read: vec![],
            written: vec![],
            writes: vec![],
            temps: vec![],
            buses: vec![],
        }
    }
}

/// Indentation level of the kernel's top-level statements (`Lines::at`).
const KERNEL_TOP: usize = 2;

fn decl(kind: &str, signed: bool, width: usize, name: &str) -> String {
    let s = if signed { " signed" } else { "" };
    if width == 1 {
        format!("{kind}{s} {name}")
    } else {
        format!("{kind}{s} [{}:0] {name}", width - 1)
    }
}

fn placeholder(rep: usize) -> String {
    format!("{PORT_PLACEHOLDER_START}{rep}{PORT_PLACEHOLDER_END}")
}

/// Renders node `idx`. `built[c]` holds every child's rendering and `rep[c]`
/// its representative (the module it will instantiate).
pub(crate) fn build(
    nodes: &[RawNode],
    idx: usize,
    built: &[Option<Built>],
    rep: &[usize],
) -> Result<Built, HdlError> {
    let node = &nodes[idx];
    let mut ctx = Ctx::new(node.path_str());
    match &node.code {
        Verilog::Blackbox(b) => {
            return ctx.err(format!(
                "black box `{}` is not supported; wrap the IP in a Verilog::Custom block",
                b.name
            ))
        }
        Verilog::Wrapper(w) if !w.cores.trim().is_empty() => {
            return ctx.err("Verilog::Wrapper with black-box `cores` is not supported")
        }
        Verilog::Custom(_) | Verilog::Wrapper(_) if !node.children.is_empty() => {
            return ctx.err("a custom-Verilog block cannot also have rust-hdl sub-blocks")
        }
        Verilog::Empty
            if node
                .atoms
                .iter()
                .any(|a| a.kind == AtomKind::OutputParameter) =>
        {
            return ctx.err(
                "the block has outputs but no HDL (hdl() is Verilog::Empty: is #[hdl_gen] missing on update()?)",
            )
        }
        _ => {}
    }

    // Ports first: their names must not depend on anything else.
    let mut ports = vec![];
    for a in node.atoms.iter().filter(|a| a.kind.is_parameter()) {
        let (kind, dir) = match a.kind {
            AtomKind::InputParameter => (SymKind::Input, PortDir::In),
            AtomKind::InOutParameter => (SymKind::InOut, PortDir::InOut),
            _ => (SymKind::Output, PortDir::Out),
        };
        let i = ctx.declare(&a.name, a.width, a.signed, kind, None);
        ports.push(PortInfo {
            raw: a.name.clone(),
            vname: ctx.syms[i].vname.clone(),
            dir,
            width: a.width,
            signed: a.signed,
            bus: None,
            lsb: 0,
        });
    }
    // Instance names share the module's name space.
    let mut instances = vec![];
    for &c in &node.children {
        let iname = ctx.names.claim(nodes[c].inst_name());
        instances.push((c, iname));
    }
    let mut consts = vec![];
    let mut locals = vec![];
    for a in &node.atoms {
        match a.kind {
            AtomKind::Constant => {
                let v = literal::parse(&a.value).map_err(|m| HdlError::Emit {
                    module: ctx.module.clone(),
                    message: m,
                })?;
                consts.push(ctx.declare(&a.name, a.width, a.signed, SymKind::Const, Some(v.value)));
            }
            AtomKind::LocalSignal => {
                locals.push(ctx.declare(&a.name, a.width, a.signed, SymKind::Local, None));
            }
            _ => {}
        }
    }
    // Per child: its ports, each with the stub symbols it connects (one,
    // or a bus port's elements, lowest first).
    let mut stubs: Vec<Vec<(String, Vec<usize>)>> = vec![];
    let mut clock_stubs: BTreeSet<usize> = BTreeSet::new();
    for &c in &node.children {
        let Some(cb) = built[c].as_ref() else {
            return ctx.err("internal: child rendered after its parent");
        };
        let mut conns: Vec<(String, Vec<(usize, usize)>)> = vec![];
        for p in &cb.ports {
            let raw = format!("{}${}", nodes[c].inst_name(), p.raw);
            let kind = match p.dir {
                PortDir::In => SymKind::ChildIn,
                PortDir::Out => SymKind::ChildOut,
                PortDir::InOut => SymKind::ChildInOut,
            };
            let i = ctx.declare(&raw, p.width, p.signed, kind, None);
            if nodes[c].atoms.iter().any(|a| a.name == p.raw && a.clock) {
                clock_stubs.insert(i);
            }
            match (&p.bus, conns.last_mut()) {
                (Some(b), Some((name, v))) if name == b => v.push((p.lsb, i)),
                (Some(b), _) => conns.push((b.clone(), vec![(p.lsb, i)])),
                (None, _) => conns.push((p.vname.clone(), vec![(0, i)])),
            }
        }
        stubs.push(
            conns
                .into_iter()
                .map(|(n, mut v)| {
                    v.sort_unstable();
                    (n, v.into_iter().map(|(_, i)| i).collect())
                })
                .collect(),
        );
    }
    // Bare-register children are written in place (`x_q <= x_d` below).
    let in_place: BTreeSet<usize> = node
        .children
        .iter()
        .enumerate()
        .filter(|(_, &c)| built[c].as_ref().is_some_and(|b| b.register.is_some()))
        .map(|(k, _)| k)
        .collect();
    // Their ports (d, q, clock): registers of this module, not connections.
    let registers: BTreeSet<usize> = in_place
        .iter()
        .flat_map(|&k| stubs[k].iter().flat_map(|(_, v)| v.clone()))
        .collect();
    let mut enums = vec![];
    for (raw, e) in &node.enums {
        if !ctx.by_raw.contains_key(raw) {
            enums.push(ctx.declare(
                raw,
                e.width,
                false,
                SymKind::Enum,
                Some(BigInt::from(e.value)),
            ));
        }
    }

    // Custom text names its ports itself: per element (`wd_3`), or as
    // buses where it says so (`super::BUS_PORTS`), also at the top.
    let custom_code = matches!(node.code, Verilog::Custom(_) | Verilog::Wrapper(_));
    let bus_ports = matches!(&node.code, Verilog::Custom(c) if super::has_bus_ports(c));
    // An output is a wire in a wrapper, and where custom text drives it with
    // `assign` (a constant, say: `always @(*)` that reads nothing never runs
    // in an event-driven simulator).
    let wire_out = |name: &str| match &node.code {
        Verilog::Wrapper(_) => true,
        Verilog::Custom(c) => c.contains(&format!("assign {name} =")),
        _ => false,
    };
    gather_buses(
        &mut ctx,
        &mut ports,
        &registers,
        &clock_stubs,
        (
            if bus_ports {
                OwnPorts::AlwaysBuses
            } else if idx == 0 || custom_code {
                OwnPorts::PerElement
            } else {
                OwnPorts::Buses
            },
            &wire_out,
            !custom_code,
        ),
    );

    // The kernel.
    let mut kernel: Vec<Stmt> = vec![];
    let custom = match &node.code {
        Verilog::Combinatorial(code) => {
            ctx.block(code, &mut kernel)?;
            None
        }
        Verilog::Custom(c) => Some(c.clone()),
        Verilog::Wrapper(w) => Some(w.code.clone()),
        _ => None,
    };
    // `// @module <function>` on the first line names the module.
    let (custom, function) = match custom {
        Some(code) => match super::split_function_name(&code) {
            Some((f, rest)) => (
                Some(super::strip_bus_ports(rest).to_string()),
                Some(f.to_string()),
            ),
            None => (Some(super::strip_bus_ports(&code).to_string()), None),
        },
        None => (None, None),
    };
    let mut always = Lines::at(KERNEL_TOP);
    let mut loop_vars: Vec<String> = vec![];
    if custom.is_none() {
        connect_clocks_directly(&ctx, node, &mut kernel, &mut stubs);
        let loops = |ctx: &Ctx| {
            instance_loops(ctx, nodes, node, rep, &stubs, &in_place)
                .iter()
                .filter(|g| matches!(g, Some(Looped::First { .. })))
                .count()
        };
        forward_copied_lanes(&mut ctx, &mut kernel, &registers, &loops);
        forward_copied_inputs(&mut ctx, &mut kernel, &registers);
        let mut by_index: BTreeMap<String, String> = BTreeMap::new();
        let widths: BTreeMap<String, usize> = ctx
            .buses
            .iter()
            .filter(|b| !b.array)
            .map(|b| (b.name.clone(), b.elem * b.members.len()))
            .collect();
        // Unsigned scalar constants (a loop may write one that follows its
        // index from the index: `slot_id[k]` of an identity vector is `k[5:0]`).
        let konsts: BTreeMap<String, (u64, usize)> = ctx
            .syms
            .iter()
            .filter(|s| s.kind == SymKind::Const && !s.signed && s.lane.is_none())
            .filter_map(|s| Some((s.vname.clone(), (s.value.as_ref()?.to_u64()?, s.width))))
            .collect();
        let names = &mut ctx.names;
        let mut var = |index: &str| {
            by_index
                .entry(index.to_string())
                .or_insert_with(|| {
                    let n = names.claim(index);
                    loop_vars.push(n.clone());
                    n
                })
                .clone()
        };
        let mut rolling = roll::Roll {
            var: &mut var,
            bus_width: &|name: &str| widths.get(name).copied(),
            konst: &|name: &str| konsts.get(name).copied(),
        };
        // Every loop rolled where it can be, the passes on the rolled IR,
        // then printed once.
        let mut kernel = roll::roll_all(std::mem::take(&mut kernel), &mut rolling);
        roll::finish(&mut kernel);
        forward_copied_buses(&mut ctx, &mut kernel, &registers);
        drop_dead_stores(&mut kernel);
        merge_loops(&mut kernel);
        always.v = print::lines(&kernel, KERNEL_TOP);
    }
    if custom.is_some() {
        // Custom text is opaque: assume it uses everything it declares.
        for i in 0..ctx.syms.len() {
            ctx.mark_all(i);
            ctx.written[i] = true;
        }
    }

    // ----- assemble ----------------------------------------------------
    // A bus is declared once, at its lowest element.
    let bus_decl = |ctx: &Ctx, i: usize| -> Option<String> {
        let (b, lsb) = ctx.syms[i].lane?;
        let bus = &ctx.buses[b];
        Some(if lsb == 0 && bus.array {
            let signed = ctx.syms[bus.members[0]].signed;
            let n = bus.members.len();
            format!(
                "{} [0:{}]",
                decl(bus.decl, signed, bus.elem, &bus.name),
                n - 1
            )
        } else if lsb == 0 && bus.source.is_none() {
            decl(bus.decl, false, bus.members.len() * bus.elem, &bus.name)
        } else {
            String::new()
        })
    };
    let mut s = String::new();
    if ports.is_empty() {
        s.push_str(";\n");
    } else {
        s.push_str(" (\n");
        let mut lines = vec![];
        for p in &ports {
            let kind = match p.dir {
                PortDir::In => "input wire",
                PortDir::InOut => "inout wire",
                PortDir::Out if wire_out(&p.vname) => "output wire",
                PortDir::Out => "output reg",
            };
            match ctx.by_raw.get(&p.raw).and_then(|&i| bus_decl(&ctx, i)) {
                Some(d) if d.is_empty() => {}
                Some(d) => lines.push(d),
                None => lines.push(decl(kind, p.signed, p.width, &p.vname)),
            }
        }
        for (k, l) in lines.iter().enumerate() {
            s.push_str("    ");
            s.push_str(l);
            s.push_str(if k + 1 < lines.len() { ",\n" } else { "\n" });
        }
        s.push_str(");\n");
    }
    let used = |ctx: &Ctx, i: usize| ctx.read[i].iter().any(|b| *b);
    let mut decls: Vec<String> = vec![];
    // The kernel's localparams by name (with their index in `decls`): one
    // that no line reads once the loops have rolled goes, below.
    let mut params: Vec<(usize, String)> = vec![];
    for &i in consts.iter().chain(enums.iter()) {
        // An unread localparam is an UNUSEDPARAM warning. Custom text is
        // opaque: it may use its constants, but not our enum names.
        let keep = match (&custom, ctx.syms[i].lane) {
            (None, Some((b, _))) => ctx.buses[b].members.iter().any(|&m| used(&ctx, m)),
            (None, None) => used(&ctx, i),
            (Some(_), _) => ctx.syms[i].kind == SymKind::Const,
        };
        if !keep {
            continue;
        }
        let sym = &ctx.syms[i];
        let (name, line) = match sym.lane {
            Some((b, 0)) => (ctx.buses[b].name.clone(), packed_localparam(&ctx, b)),
            Some(_) => continue,
            None => {
                let v = sym.value.clone().unwrap_or_default();
                let line = format!(
                    "{} = {};",
                    decl("localparam", sym.signed, sym.width, &sym.vname),
                    fmt(&v, sym.width, sym.signed)
                );
                (sym.vname.clone(), line)
            }
        };
        if custom.is_none() {
            params.push((decls.len(), name));
        }
        decls.push(line);
    }
    for &i in &locals {
        if let Some((b, _)) = ctx.syms[i].lane {
            let any = ctx.buses[b]
                .members
                .iter()
                .any(|&m| used(&ctx, m) || ctx.written[m]);
            match bus_decl(&ctx, i) {
                Some(d) if any && !d.is_empty() => decls.push(format!("{d};")),
                _ => {}
            }
            continue;
        }
        if !used(&ctx, i) && !ctx.written[i] {
            continue;
        }
        let sym = &ctx.syms[i];
        decls.push(format!(
            "{};",
            decl("reg", sym.signed, sym.width, &sym.vname)
        ));
    }
    // Bare-register children are written here: `x_q <= x_d` on their clock,
    // a whole bus at once where every element is such a register.
    let port_syms = |k: usize, port: &str| -> Option<usize> {
        stubs[k]
            .iter()
            .find(|(p, _)| p == port)
            .and_then(|(_, v)| v.first().copied())
    };
    let mut d_of_q: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    for &k in &in_place {
        if let (Some(c), Some(d), Some(q)) =
            (port_syms(k, "clock"), port_syms(k, "d"), port_syms(k, "q"))
        {
            d_of_q.insert(q, (d, c));
        }
    }
    let whole_bus = |ctx: &Ctx, q: usize| -> Option<(usize, usize)> {
        let (bq, _) = ctx.syms[q].lane?;
        let (d0, c0) = *d_of_q.get(&ctx.buses[bq].members[0])?;
        let (bd, _) = ctx.syms[d0].lane?;
        let (mq, md) = (&ctx.buses[bq].members, &ctx.buses[bd].members);
        let same = mq.len() == md.len()
            && mq
                .iter()
                .zip(md)
                .all(|(q, d)| d_of_q.get(q) == Some(&(*d, c0)));
        same.then_some((bq, bd))
    };
    let mut edges: Vec<(String, Vec<String>)> = vec![];
    let mut inits: Vec<String> = vec![];
    let mut done_buses: BTreeSet<usize> = BTreeSet::new();
    let mut edge_vars: Vec<(String, String)> = vec![];
    for (k, &c) in node.children.iter().enumerate() {
        let Some(reg) = built[c].as_ref().and_then(|b| b.register.as_ref()) else {
            continue;
        };
        let (Some(ci), Some(di), Some(qi)) =
            (port_syms(k, "clock"), port_syms(k, "d"), port_syms(k, "q"))
        else {
            return ctx.err("internal: a bare register without clock, d or q");
        };
        let clock = ctx.syms[ci].vname.clone();
        let lines = match whole_bus(&ctx, qi) {
            Some((bq, _)) if done_buses.contains(&bq) => vec![],
            Some((bq, bd)) if ctx.buses[bq].array => {
                // Verilog-2005 assigns an array element by element; one
                // loop variable an edge block (Verilator: one driver).
                done_buses.insert(bq);
                let i = match edge_vars.iter().find(|(c, _)| *c == clock) {
                    Some((_, i)) => i.clone(),
                    None => {
                        let i = ctx.names.claim("i");
                        edge_vars.push((clock.clone(), i.clone()));
                        i
                    }
                };
                let (q, d) = (&ctx.buses[bq].name, &ctx.buses[bd].name);
                let n = ctx.buses[bq].members.len();
                vec![
                    format!("for ({i} = 0; {i} < {n}; {i} = {i} + 1) begin"),
                    format!("    {q}[{i}] <= {d}[{i}];"),
                    "end".to_string(),
                ]
            }
            Some((bq, bd)) => {
                done_buses.insert(bq);
                vec![format!("{} <= {};", ctx.buses[bq].name, ctx.buses[bd].name)]
            }
            None => vec![format!("{} <= {};", ctx.syms[qi].vname, ctx.syms[di].vname)],
        };
        if !lines.is_empty() {
            match edges.iter_mut().find(|(c, _)| *c == clock) {
                // Same-length array loops share one loop: the last loop of
                // the block, when it has this header.
                Some((_, v)) if lines.len() == 3 && last_loop_header(v) == Some(&lines[0]) => {
                    let end = v.pop().unwrap_or_default();
                    v.push(lines[1].clone());
                    v.push(end);
                }
                Some((_, v)) => v.extend(lines),
                None => edges.push((clock, lines)),
            }
        }
        if let Some(init) = &reg.init {
            inits.push(format!("{} = {init};", ctx.syms[qi].vname));
        }
    }
    for conns in &stubs {
        for (_, v) in conns {
            for &i in v {
                let sym = &ctx.syms[i];
                if sym.kind == SymKind::Input || sym.src_text.is_some() {
                    continue; // connected to the module's own input, or forwarded
                }
                if let Some(d) = bus_decl(&ctx, i) {
                    if !d.is_empty() {
                        decls.push(format!("{d};"));
                    }
                    continue;
                }
                let kind = if sym.kind == SymKind::ChildIn || d_of_q.contains_key(&i) {
                    "reg"
                } else {
                    "wire"
                };
                decls.push(format!(
                    "{};",
                    decl(kind, sym.signed, sym.width, &sym.vname)
                ));
            }
        }
    }
    for &i in &ctx.temps {
        let sym = &ctx.syms[i];
        decls.push(format!(
            "{};",
            decl("reg", sym.signed, sym.width, &sym.vname)
        ));
    }
    for v in loop_vars.iter().chain(edge_vars.iter().map(|(_, i)| i)) {
        decls.push(format!("integer {v};"));
    }
    // Replicated sub-blocks (`col[0..33]`) as one generate loop.
    let groups = instance_loops(&ctx, nodes, node, rep, &stubs, &in_place);
    let genvar = if groups.iter().any(|g| g.is_some()) {
        let g = ctx.names.claim("g");
        decls.push(format!("genvar {g};"));
        g
    } else {
        String::new()
    };
    // Everything after the declarations.
    let mut body = String::new();

    for (k, (c, iname)) in instances.iter().enumerate() {
        if in_place.contains(&k) {
            continue;
        }
        match &groups[k] {
            Some(Looped::Skip) => {}
            Some(Looped::First { count, base, ports }) => {
                let block = ctx.names.claim(&format!("g_{base}"));
                let inner = ctx.names.claim(base);
                body.push('\n');
                body.push_str("    generate\n");
                body.push_str(&format!(
                    "        for ({genvar} = 0; {genvar} < {count}; {genvar} = {genvar} + 1) begin : {block}\n"
                ));
                body.push_str(&format!("            {} {inner} (\n", placeholder(rep[*c])));
                for (j, p) in ports.iter().enumerate() {
                    let sep = if j + 1 < ports.len() { "," } else { "" };
                    let text = wrap_concat(&p.text(&genvar), 20);
                    body.push_str(&format!(
                        "                .{}({text}){sep}\n",
                        stubs[k][j].0
                    ));
                }
                body.push_str("            );\n");
                body.push_str("        end\n");
                body.push_str("    endgenerate\n");
            }
            None => {
                body.push('\n');
                body.push_str(&format!("    {} {iname} (\n", placeholder(rep[*c])));
                let conns = &stubs[k];
                for (j, (port, v)) in conns.iter().enumerate() {
                    let sep = if j + 1 < conns.len() { "," } else { "" };
                    let text = wrap_concat(&connection(&ctx, v), 12);
                    body.push_str(&format!("        .{port}({text}){sep}\n"));
                }
                body.push_str("    );\n");
            }
        }
    }

    if !inits.is_empty() {
        body.push_str("\n    initial begin\n");
        for l in &inits {
            body.push_str(&format!("        {l}\n"));
        }
        body.push_str("    end\n");
    }
    for (clock, regs) in &edges {
        body.push_str(&format!("\n    always @(posedge {clock}) begin\n"));
        for l in regs {
            body.push_str(&format!("        {l}\n"));
        }
        body.push_str("    end\n");
    }

    if let Some(code) = &custom {
        body.push('\n');
        indent_custom(code, &mut body);
    } else if !always.v.is_empty() {
        body.push_str("\n    always @(*) begin\n");
        let mut head = Lines::at(2);
        for &i in &ctx.temps {
            // Temporaries are assigned where used; a default keeps every
            // path assigned (no latch, no Verilator LATCH warning).
            let sym = &ctx.syms[i];
            head.line(format!(
                "{} = {};",
                sym.vname,
                fmt(&BigInt::zero(), sym.width, sym.signed)
            ));
        }
        head.render(&mut body);
        always.render(&mut body);
        body.push_str("    end\n");
    }

    // Bits nothing reads: inputs, sub-block outputs, written locals, temps;
    // a bus's lanes are listed as ranges of the bus.
    let mut unused = vec![];
    let relevant = |ctx: &Ctx, i: usize| match ctx.syms[i].kind {
        SymKind::Input | SymKind::ChildOut | SymKind::Temp => true,
        SymKind::Local => ctx.written[i],
        _ => false,
    };
    let mut ranges = |name: &str, width: usize, bits: &[bool]| {
        let mut b = 0;
        while b < bits.len() {
            if bits[b] {
                b += 1;
                continue;
            }
            let lo = b;
            while b < bits.len() && !bits[b] {
                b += 1;
            }
            let hi = b - 1;
            unused.push(if width == 1 || (lo == 0 && hi + 1 == width) {
                name.to_string()
            } else if hi == lo {
                format!("{name}[{lo}]")
            } else {
                format!("{name}[{hi}:{lo}]")
            });
        }
    };
    for i in 0..ctx.syms.len() {
        let sym = &ctx.syms[i];
        match sym.lane {
            Some((b, 0)) if ctx.buses[b].array => {
                let bus = &ctx.buses[b];
                for (k, &m) in bus.members.iter().enumerate() {
                    let r = relevant(&ctx, m);
                    let bits: Vec<bool> = ctx.read[m].iter().map(|&x| x || !r).collect();
                    ranges(&format!("{}[{k}]", bus.name), bus.elem, &bits);
                }
            }
            Some((b, 0)) => {
                let bus = &ctx.buses[b];
                let mut bits = vec![];
                for &m in &bus.members {
                    let r = relevant(&ctx, m);
                    bits.extend(ctx.read[m].iter().map(|&x| x || !r));
                }
                ranges(&bus.name, bits.len(), &bits);
            }
            Some(_) => {}
            None if relevant(&ctx, i) => ranges(&sym.vname, sym.width, &ctx.read[i]),
            None => {}
        }
    }
    if !unused.is_empty() && custom.is_none() {
        let name = ctx.names.claim("unused_ok");
        body.push_str(
            "\n    // Values nothing reads, collected so that verilator -Wall stays quiet\n",
        );
        body.push_str("    // without waivers; synthesis removes this net.\n");
        body.push_str(&format!(
            "    wire {name} = &{{1'b0, {}, 1'b0}};\n",
            unused.join(", ")
        ));
    }
    // A localparam that no line reads (a constant a rolled loop now writes
    // from its index) goes: unread, it is an UNUSEDPARAM warning.
    let words: BTreeSet<&str> = identifiers(&body).collect();
    let unread: BTreeSet<usize> = params
        .iter()
        .filter(|(_, name)| !words.contains(name.as_str()))
        .map(|(k, _)| *k)
        .collect();
    let decls: Vec<String> = decls
        .into_iter()
        .enumerate()
        .filter(|(k, _)| !unread.contains(k))
        .map(|(_, d)| d)
        .collect();
    // A register's next value and state on one line (`reg [11:0] ax_d, ax_q;`).
    let mut k = 0;
    while k < decls.len() {
        let line = match decls.get(k + 1).and_then(|q| pair_decl(&decls[k], q)) {
            Some(both) => {
                k += 1;
                both
            }
            None => decls[k].clone(),
        };
        s.push_str("    ");
        s.push_str(&line);
        s.push('\n');
        k += 1;
    }
    s.push_str(&body);
    s.push_str("endmodule\n");
    Ok(Built {
        ports,
        body: s,
        register: bare_register(node),
        function,
    })
}
