//! Child clocks connected to the module clock itself (a text pass).

use super::*;

/// A child's clock that the kernel only copies from the module's clock
/// (`x_clock = clock;`, rust-hdl's `x.clock.next = clock.val()`) is connected
/// to `clock` itself: no copy through `always @(*)`, so simulators see one
/// clock, not one derived clock per register.
pub(super) fn connect_clocks_directly(
    ctx: &Ctx,
    node: &RawNode,
    always: &mut Lines,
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
        connect_clock(ctx, clock, always, stubs);
    }
}

pub(super) fn connect_clock(
    ctx: &Ctx,
    clock: usize,
    always: &mut Lines,
    stubs: &mut [Vec<(String, Vec<usize>)>],
) {
    let src = ctx.syms[clock].vname.clone();
    // How often each identifier occurs in the kernel: a copy qualifies only
    // if its target occurs nowhere else.
    let count = word_counts(always);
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
            let copy = format!("{} = {src};", sym.vname);
            let at_top = always
                .v
                .iter()
                .any(|(lvl, l)| *lvl == KERNEL_TOP && *l == copy);
            if at_top && count.get(sym.vname.as_str()) == Some(&1) {
                direct.insert(i);
            }
        }
    }
    if direct.is_empty() {
        return;
    }
    let copies: BTreeSet<String> = direct
        .iter()
        .map(|&i| format!("{} = {src};", ctx.syms[i].vname))
        .collect();
    always
        .v
        .retain(|(lvl, l)| !(*lvl == KERNEL_TOP && copies.contains(l)));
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
