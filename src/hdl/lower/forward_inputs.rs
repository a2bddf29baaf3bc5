//! Forwarding of copies into single sub-block inputs (a text pass).

use super::*;

/// Finds the inputs of single sub-blocks that the kernel sets once, at its
/// top level, to a value that no later statement changes: a signal of the
/// same width, bits of one, or a literal (`col_g_en = en_a;`,
/// `col_g_p_last = history_b_rd[1024 +: 32];`, `col_g_hi = 1'b0;`). The
/// port connects to the value (`.en(en_a)`), as one would write it, and
/// the copy and its declaration go. (A row of sub-blocks is
/// [`forward_copied_lanes`]; their ports are buses.)
pub(super) fn forward_copied_inputs(
    ctx: &mut Ctx,
    always: &mut Lines,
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
    // The single sub-blocks' inputs, by name.
    let inputs: BTreeMap<&str, usize> = (0..ctx.syms.len())
        .filter(|&i| ctx.syms[i].kind == SymKind::ChildIn && ctx.syms[i].lane.is_none())
        .map(|i| (ctx.syms[i].vname.as_str(), i))
        .collect();
    // A copy qualifies only if its target occurs nowhere else.
    let count = word_counts(always);
    let mut found = vec![];
    let mut gone = BTreeSet::new();
    for (k, (lvl, line)) in always.v.iter().enumerate() {
        if *lvl != KERNEL_TOP {
            continue;
        }
        let Some((x, y)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
            continue;
        };
        let Some(&i) = inputs.get(x) else {
            continue;
        };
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
        if written_after(always, k, &value) {
            continue;
        }
        found.push((i, value));
        gone.insert(k);
    }
    for (i, value) in found {
        ctx.syms[i].src_text = Some(value);
    }
    remove_lines(always, &gone);
}
