//! Forwarding of copies into single sub-block inputs.
//!
//! Rewrites: a top-level `x = v;` into a single sub-block's input `x`, where
//! `v` is a signal, bits of one or a literal of `x`'s width, goes; the port
//! connects to `v`. Behaviour: the copy runs unconditionally, `x` occurs
//! nowhere else, and no later statement assigns a name in `v`, so `x` equals
//! `v` at every instant.

use super::*;
use crate::hdl::ir::{self, Stmt};

/// Finds the inputs of single sub-blocks that the kernel sets once, at its
/// top level, to a value that no later statement changes: a signal of the
/// same width, bits of one, or a literal (`col_g_en = en_a;`,
/// `col_g_p_last = history_b_rd[1024 +: 32];`, `col_g_hi = 1'b0;`). The
/// port connects to the value (`.en(en_a)`), as one would write it, and
/// the copy and its declaration go. (A row of sub-blocks is
/// [`forward_copied_lanes`]; their ports are buses.)
pub(super) fn forward_copied_inputs(
    ctx: &mut Ctx,
    kernel: &mut Vec<Stmt>,
    registers: &BTreeSet<usize>,
) {
    // Symbols by the text that reads them, and their widths.
    let mut by_text: BTreeMap<String, usize> = BTreeMap::new();
    for j in 0..ctx.syms.len() {
        let sym = &ctx.syms[j];
        // (An in-place register's q is a sub-block output here.)
        let readable = matches!(
            sym.kind,
            SymKind::Input | SymKind::ChildOut | SymKind::Const | SymKind::Local
        );
        if readable {
            by_text.insert(ctx.sym_ex(j).text, j);
        }
    }
    // A copy qualifies only if its target occurs nowhere else.
    let count = ir::word_counts(kernel);
    let mut found = vec![];
    let mut gone = BTreeSet::new();
    for (k, target, y) in ir::top_assigns(kernel) {
        // Into a single sub-block's input, whole.
        let i = target.sym;
        if !target.whole || ctx.syms[i].kind != SymKind::ChildIn || ctx.syms[i].lane.is_some() {
            continue;
        }
        let (x, y) = (target.text.as_str(), y.text.as_str());
        let once = ctx.writes[i] == 1 && count.get(x) == Some(&1);
        if registers.contains(&i) || !once || ctx.syms[i].src.is_some() {
            continue;
        }
        let width = ctx.syms[i].width;
        let bare = strip_cast(y).unwrap_or(y);
        let value = if let Some(&j) = by_text.get(bare).or_else(|| by_text.get(y)) {
            (ctx.syms[j].width == width).then(|| ctx.syms[j].vname.clone())
        } else {
            super::literal::parse_text(bare)
                .ok()
                .filter(|l| l.width == width)
                .map(|_| bare.to_string())
        };
        let Some(value) = value else {
            continue;
        };
        // The sub-block sees the value's final state: it must be the one at
        // this line.
        if identifiers(&value).any(|w| ir::assigned_after(kernel, k, w)) {
            continue;
        }
        found.push((i, value));
        gone.insert(k);
    }
    for (i, value) in found {
        ctx.syms[i].src_text = Some(value);
    }
    ir::remove_top(kernel, &gone);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::{Else, Expr};

    #[test]
    fn a_copy_of_a_stable_value_is_forwarded() {
        let mut ctx = Ctx::new("m".into());
        let en = ctx.declare("en", 1, false, SymKind::Input, None);
        let l = ctx.declare("l", 1, false, SymKind::Local, None);
        let a = ctx.declare("u$en", 1, false, SymKind::ChildIn, None);
        let b = ctx.declare("u$hi", 1, false, SymKind::ChildIn, None);
        let c = ctx.declare("u$lo", 1, false, SymKind::ChildIn, None);
        for i in [a, b, c] {
            ctx.writes[i] = 1;
        }
        let set =
            |i: usize, v: &str| Stmt::assign(i, true, ctx.syms[i].vname.clone(), Expr::bit(v));
        // `u_lo` copies `l`, which a later (conditional) store changes.
        let late = Stmt::If {
            cond: Expr::bit("en"),
            then: vec![set(l, "1'b1")],
            otherwise: Else::None,
        };
        let mut kernel = vec![
            set(a, "en"),
            set(b, "1'b0"),
            set(l, "1'b0"),
            set(c, "l"),
            late,
        ];
        let rest = vec![kernel[2].clone(), kernel[3].clone(), kernel[4].clone()];
        forward_copied_inputs(&mut ctx, &mut kernel, &BTreeSet::new());
        assert_eq!(kernel, rest);
        assert_eq!(ctx.syms[a].src_text.as_deref(), Some("en"));
        assert_eq!(ctx.syms[b].src_text.as_deref(), Some("1'b0"));
        assert_eq!(ctx.syms[c].src_text, None);
        let _ = en;
    }
}
