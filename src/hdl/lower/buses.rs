//! Lanes gathered into packed buses and arrays, and packed localparams.

use super::*;

/// How a block's own `Vec` ports are written.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum OwnPorts {
    /// One port per element (the top's ports, plain custom text).
    PerElement,
    /// A bus where there are two elements or more.
    Buses,
    /// Always a bus, even of one element (custom text that asks for it).
    AlwaysBuses,
}

/// Whether an output port of this name is a wire (else `output reg`).
pub(super) type WireOut<'a> = dyn Fn(&str) -> bool + 'a;

/// Gathers lanes into packed buses ([`lanes`]): locals, sub-block ports and,
/// below the top and outside custom text, the block's own ports. A lane's
/// symbol then names its bits of the bus. The style: how the own ports are
/// written, which outputs are wires (a wrapper's, or those custom text
/// drives with `assign`), and whether unconnected lanes become arrays (not
/// in custom text, which declares its own).
pub(super) fn gather_buses(
    ctx: &mut Ctx,
    ports: &mut [PortInfo],
    registers: &BTreeSet<usize>,
    clock_stubs: &BTreeSet<usize>,
    (own, wire_out, arrays): (OwnPorts, &WireOut, bool),
) {
    let mut cands = vec![];
    for (raw, &i) in &ctx.by_raw {
        let sym = &ctx.syms[i];
        let decl = match sym.kind {
            SymKind::Input if own != OwnPorts::PerElement => "input wire",
            SymKind::Output if own != OwnPorts::PerElement => "output",
            SymKind::Local | SymKind::ChildIn => "reg",
            SymKind::ChildOut if registers.contains(&i) => "reg",
            SymKind::ChildOut => "wire",
            // A kernel's constant vectors (custom text names its own).
            SymKind::Const if arrays => "localparam",
            _ => continue,
        };
        if clock_stubs.contains(&i) {
            continue;
        }
        let class = format!("{decl}/{}/{}", sym.width, sym.signed);
        let port = matches!(sym.kind, SymKind::Input | SymKind::Output);
        cands.push((i, raw.clone(), class, own == OwnPorts::AlwaysBuses && port));
    }
    for g in lanes::grids(&cands) {
        if follows_index(ctx, &g) {
            continue;
        }
        let b = ctx.buses.len();
        let name = ctx.names.claim(&lanes::bus_raw(&g.pattern));
        let elem = ctx.syms[g.members[0]].width;
        let decl = match ctx.syms[g.members[0]].kind {
            SymKind::Input => "input wire",
            SymKind::Output if wire_out(&name) => "output wire",
            SymKind::Output => "output reg",
            SymKind::ChildOut if !registers.contains(&g.members[0]) => "wire",
            SymKind::Const => "localparam",
            _ => "reg",
        };
        // Multi-bit lanes that no port connects are an array.
        let array = arrays
            && elem > 1
            && g.members.iter().all(|i| match ctx.syms[*i].kind {
                SymKind::Local => true,
                SymKind::ChildOut | SymKind::ChildIn => registers.contains(i),
                _ => false,
            });
        for (k, &i) in g.members.iter().enumerate() {
            let lsb = k * elem;
            let s = &mut ctx.syms[i];
            s.lane = Some((b, lsb));
            s.vname = if array {
                format!("{name}[{k}]")
            } else if elem == 1 {
                format!("{name}[{lsb}]")
            } else {
                format!("{name}[{lsb} +: {elem}]")
            };
        }
        ctx.buses.push(Bus {
            name,
            elem,
            members: g.members,
            decl,
            array,
            source: None,
        });
    }
    for p in ports.iter_mut() {
        let Some(&i) = ctx.by_raw.get(&p.raw) else {
            continue;
        };
        if let Some((b, lsb)) = ctx.syms[i].lane {
            p.vname = ctx.syms[i].vname.clone();
            p.bus = Some(ctx.buses[b].name.clone());
            p.lsb = lsb;
        }
    }
}

/// Whether `g` is a vector of unsigned constants whose element `k` is
/// `k + c` or `c - k` (`slot_id`: 0, 1, 2, ...). Such a vector stays one
/// localparam per element, and a loop over it writes the element from its
/// index ([`crate::hdl::roll::roll`]); any other constant vector is one packed
/// localparam ([`packed_localparam`]).
pub(super) fn follows_index(ctx: &Ctx, g: &lanes::Grid) -> bool {
    let syms: Vec<&Sym> = g.members.iter().map(|&i| &ctx.syms[i]).collect();
    if g.pattern.matches('#').count() != 1 || syms.iter().any(|s| s.kind != SymKind::Const) {
        return false;
    }
    let pairs: Option<Vec<(i128, i128)>> = syms
        .iter()
        .enumerate()
        .map(|(k, s)| match (&s.value, s.signed) {
            (Some(v), false) => Some((k as i128, v.to_i128()?)),
            _ => None,
        })
        .collect();
    pairs.is_some_and(|p| lanes::follows_index(&p).is_some())
}

/// The declaration of a packed constant vector, lane k at `[k * W +: W]`:
/// `localparam [127:0] ni_bits = {16'd0, ..., 16'hffff};`, the lanes filled
/// into lines of up to 100 columns where that is longer.
pub(super) fn packed_localparam(ctx: &Ctx, b: usize) -> String {
    let bus = &ctx.buses[b];
    let head = format!(
        "{} = ",
        decl("localparam", false, bus.members.len() * bus.elem, &bus.name)
    );
    let lanes: Vec<String> = bus
        .members
        .iter()
        .rev()
        .map(|&m| {
            let v = ctx.syms[m].value.clone().unwrap_or_default();
            fmt(&wrap(&v, bus.elem), bus.elem, false)
        })
        .collect();
    let one = format!("{head}{{{}}};", lanes.join(", "));
    if one.len() + 4 <= 100 {
        return one;
    }
    let mut text = format!("{head}{{");
    let mut line = String::new();
    for (k, lane) in lanes.iter().enumerate() {
        let piece = if k + 1 < lanes.len() {
            format!("{lane},")
        } else {
            lane.clone()
        };
        if !line.is_empty() && 8 + line.len() + 1 + piece.len() > 100 {
            text.push_str(&format!("\n        {line}"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&piece);
    }
    text.push_str(&format!("\n        {line}\n    }};"));
    text
}
