//! Forwarding of lane-by-lane copies into sub-block input buses.
//!
//! Rewrites: where every lane of a sub-block input bus is set by one
//! top-level copy of a stable value (an input or sub-block output of the
//! lane's width), the copies go and each lane connects to its value.
//! Behaviour: the copies run unconditionally, each lane is written once, and
//! nothing in the kernel writes the values, so every lane equals its value
//! at every instant.

use super::*;
use crate::hdl::ir::{self, Stmt};

/// Finds the sub-block input buses whose every lane the kernel assigns once,
/// unconditionally, from one input or sub-block output of the same width
/// (`col2_ram_wd[k][l] = col2_write[l]`, the transposed
/// `col2_rows[l][k] = col2_ram_rd[k][l]`): the sub-blocks connect to those
/// bits (slices, or a concatenation of them) and the copies go. Runs before
/// loops roll, where each lane's copy is one statement.
/// Verilator copies a bus into slices of another every cycle: at core-64
/// these copies were 5.6 % of the simulation's instructions.
pub(super) fn forward_copied_lanes(
    ctx: &mut Ctx,
    kernel: &mut Vec<Stmt>,
    registers: &BTreeSet<usize>,
    loops: &dyn Fn(&Ctx) -> usize,
) {
    // Values no statement of the kernel writes, by the text that reads them.
    let mut stable: BTreeMap<String, usize> = BTreeMap::new();
    for (j, sym) in ctx.syms.iter().enumerate() {
        let packed = sym.lane.is_none_or(|(b, _)| !ctx.buses[b].array);
        if matches!(sym.kind, SymKind::Input | SymKind::ChildOut) && packed && sym.value.is_none() {
            stable.insert(ctx.sym_ex(j).text, j);
        }
    }
    // `x = y;` at the kernel's top level (unconditional), by target.
    let mut copies: BTreeMap<&str, (usize, &str)> = BTreeMap::new();
    for (k, x, y) in ir::top_assigns(kernel) {
        copies.insert(&x.text, (k, &y.text));
    }
    let mut forwarded = vec![];
    for (b, bus) in ctx.buses.iter().enumerate() {
        if bus.array || bus.source.is_some() {
            continue;
        }
        let mut srcs = vec![];
        for &i in &bus.members {
            let sym = &ctx.syms[i];
            if sym.kind != SymKind::ChildIn || registers.contains(&i) || ctx.writes[i] != 1 {
                break;
            }
            let Some(&(k, y)) = copies.get(sym.vname.as_str()) else {
                break;
            };
            match stable.get(y) {
                Some(&j) if ctx.syms[j].width == sym.width => srcs.push((i, j, k)),
                _ => break,
            }
        }
        if srcs.len() == bus.members.len() {
            forwarded.push((b, srcs));
        }
    }
    // A forwarding that would break a generate loop into instances (a chain
    // whose first element reads the input) is not taken.
    let mut gone = BTreeSet::new();
    let before = loops(ctx);
    for (b, srcs) in forwarded {
        for &(i, j, _) in &srcs {
            ctx.syms[i].src = Some(j);
        }
        ctx.buses[b].source = Some(BusSource::Lanes);
        if loops(ctx) < before {
            for &(i, _, _) in &srcs {
                ctx.syms[i].src = None;
            }
            ctx.buses[b].source = None;
        } else {
            gone.extend(srcs.iter().map(|&(_, _, k)| k));
        }
    }
    ir::remove_top(kernel, &gone);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::Expr;

    /// A child's 4-bit input bus `u_d` of two lanes, each written once.
    fn two_lane_bus(ctx: &mut Ctx) -> (usize, usize) {
        let d0 = ctx.declare("u$d$0", 4, false, SymKind::ChildIn, None);
        let d1 = ctx.declare("u$d$1", 4, false, SymKind::ChildIn, None);
        ctx.buses.push(Bus {
            name: "u_d".into(),
            elem: 4,
            members: vec![d0, d1],
            decl: "reg",
            array: false,
            source: None,
        });
        for (k, &i) in [d0, d1].iter().enumerate() {
            ctx.syms[i].lane = Some((0, 4 * k));
            ctx.syms[i].vname = format!("u_d[{} +: 4]", 4 * k);
            ctx.writes[i] = 1;
        }
        (d0, d1)
    }

    #[test]
    fn lane_copies_of_stable_values_are_forwarded() {
        let mut ctx = Ctx::new("m".into());
        let x0 = ctx.declare("x$0", 4, false, SymKind::Input, None);
        let x1 = ctx.declare("x$1", 4, false, SymKind::Input, None);
        let (d0, d1) = two_lane_bus(&mut ctx);
        let set =
            |i: usize, v: &str| Stmt::assign(i, true, ctx.syms[i].vname.clone(), Expr::bit(v));
        let mut kernel = vec![set(d0, "x_0"), set(d1, "x_1")];
        forward_copied_lanes(&mut ctx, &mut kernel, &BTreeSet::new(), &|_| 0);
        assert!(kernel.is_empty());
        assert_eq!(ctx.syms[d0].src, Some(x0));
        assert_eq!(ctx.syms[d1].src, Some(x1));
        assert!(matches!(ctx.buses[0].source, Some(BusSource::Lanes)));
    }

    #[test]
    fn a_bus_with_a_lane_not_copied_stays() {
        let mut ctx = Ctx::new("m".into());
        let _x0 = ctx.declare("x$0", 4, false, SymKind::Input, None);
        let (d0, d1) = two_lane_bus(&mut ctx);
        let set =
            |i: usize, v: &str| Stmt::assign(i, true, ctx.syms[i].vname.clone(), Expr::bit(v));
        let mut kernel = vec![set(d0, "x_0"), set(d1, "4'h3")];
        let before = kernel.clone();
        forward_copied_lanes(&mut ctx, &mut kernel, &BTreeSet::new(), &|_| 0);
        assert_eq!(kernel, before);
        assert_eq!(ctx.syms[d0].src, None);
    }
}
