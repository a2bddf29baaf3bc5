//! Child clocks connected to the module clock itself.
//!
//! Rewrites: a top-level `x_clock = clock;` whose target occurs nowhere else
//! in the kernel goes, and the child's port connects to `clock`.
//! Behaviour: the statement runs unconditionally and nothing else writes or
//! reads `x_clock`, so the port saw `clock` at every instant already.

use super::*;
use crate::hdl::ir::{self, Stmt};

/// A child's clock that the kernel only copies from the module's clock
/// (`x_clock = clock;`, rust-hdl's `x.clock.next = clock.val()`) is connected
/// to `clock` itself: no copy through `always @(*)`, so simulators see one
/// clock, not one derived clock per register.
pub(super) fn connect_clocks_directly(
    ctx: &Ctx,
    node: &RawNode,
    kernel: &mut Vec<Stmt>,
    stubs: &mut [Vec<(String, Vec<usize>)>],
) {
    let clocks: Vec<usize> = node
        .atoms
        .iter()
        .filter(|a| a.clock && a.kind == AtomKind::InputParameter)
        .filter_map(|a| ctx.by_raw.get(&a.name).copied())
        .filter(|&i| ctx.syms[i].kind == SymKind::Input && ctx.syms[i].width == 1)
        .collect();
    for clock in clocks {
        connect_clock(ctx, clock, kernel, stubs);
    }
}

pub(super) fn connect_clock(
    ctx: &Ctx,
    clock: usize,
    kernel: &mut Vec<Stmt>,
    stubs: &mut [Vec<(String, Vec<usize>)>],
) {
    let src = ctx.syms[clock].vname.clone();
    // How often each identifier occurs in the kernel: a copy qualifies only
    // if its target occurs nowhere else.
    let count = ir::word_counts(kernel);
    // Top-level copies of the clock, by target.
    let copies: BTreeMap<usize, usize> = ir::top_assigns(kernel)
        .into_iter()
        .filter(|(_, t, v)| t.whole && v.text == src)
        .map(|(n, t, _)| (t.sym, n))
        .collect();
    let mut direct = BTreeSet::new();
    for conns in stubs.iter() {
        for (_, v) in conns {
            let [i] = v[..] else {
                continue;
            };
            let sym = &ctx.syms[i];
            if sym.kind != SymKind::ChildIn || sym.width != 1 || sym.signed || sym.lane.is_some() {
                continue;
            }
            if copies.contains_key(&i) && count.get(sym.vname.as_str()) == Some(&1) {
                direct.insert(i);
            }
        }
    }
    if direct.is_empty() {
        return;
    }
    let gone: BTreeSet<usize> = direct
        .iter()
        .filter_map(|i| copies.get(i).copied())
        .collect();
    ir::remove_top(kernel, &gone);
    for conns in stubs.iter_mut() {
        for (_, v) in conns.iter_mut() {
            for i in v.iter_mut() {
                if direct.contains(i) {
                    *i = clock;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::Expr;

    #[test]
    fn a_copied_clock_connects_to_the_clock() {
        let mut ctx = Ctx::new("m".into());
        let clock = ctx.declare("clock", 1, false, SymKind::Input, None);
        let uc = ctx.declare("u$clock", 1, false, SymKind::ChildIn, None);
        let ud = ctx.declare("u$d", 1, false, SymKind::ChildIn, None);
        let x = ctx.declare("x", 1, false, SymKind::Input, None);
        let set =
            |i: usize, v: &str| Stmt::assign(i, true, ctx.syms[i].vname.clone(), Expr::bit(v));
        let mut kernel = vec![set(uc, "clock"), set(ud, "x")];
        let keep = vec![set(ud, "x")];
        let mut stubs = vec![vec![
            ("clock".to_string(), vec![uc]),
            ("d".to_string(), vec![ud]),
        ]];
        connect_clock(&ctx, clock, &mut kernel, &mut stubs);
        assert_eq!(kernel, keep);
        assert_eq!(stubs[0][0].1, vec![clock]);
        assert_eq!(stubs[0][1].1, vec![ud]);
        let _ = x;
    }

    #[test]
    fn a_clock_copy_read_elsewhere_stays() {
        let mut ctx = Ctx::new("m".into());
        let clock = ctx.declare("clock", 1, false, SymKind::Input, None);
        let uc = ctx.declare("u$clock", 1, false, SymKind::ChildIn, None);
        let l = ctx.declare("l", 1, false, SymKind::Local, None);
        let name = |i: usize| ctx.syms[i].vname.clone();
        let mut kernel = vec![
            Stmt::assign(uc, true, name(uc), Expr::bit("clock")),
            Stmt::assign(l, true, name(l), Expr::bit(name(uc))),
        ];
        let before = kernel.clone();
        let mut stubs = vec![vec![("clock".to_string(), vec![uc])]];
        connect_clock(&ctx, clock, &mut kernel, &mut stubs);
        assert_eq!(kernel, before);
        assert_eq!(stubs[0][0].1, vec![uc]);
    }
}
