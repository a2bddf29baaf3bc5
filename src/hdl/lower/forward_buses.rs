//! Forwarding of broadcasts into sub-block input buses.
//!
//! Rewrites: a top-level `bus = {N{v}};` into sub-block inputs, where `bus`
//! occurs nowhere else, goes; the sub-blocks connect to `v`. Behaviour: the
//! copy runs unconditionally and no later statement assigns a name in `v`,
//! so every lane equals `v` at every instant. Still a text pass: such a
//! broadcast exists only once a loop has rolled into a whole-bus copy.

use super::*;

/// Finds the sub-block input buses that the kernel sets to one value in every
/// lane (`coef_en = {32{en_c}};`): the sub-blocks connect to the value and
/// the broadcast goes. (Copies lane by lane are [`forward_copied_lanes`].)
pub(super) fn forward_copied_buses(ctx: &mut Ctx, always: &mut Lines, registers: &BTreeSet<usize>) {
    let count = word_counts(always);
    let mut forwarded = BTreeSet::new();
    for (k, (lvl, line)) in always.v.iter().enumerate() {
        if *lvl != KERNEL_TOP {
            continue;
        }
        let Some((x, rhs)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
            continue;
        };
        let Some(b) = ctx.buses.iter().position(|b| b.name == x) else {
            continue;
        };
        let bus = &ctx.buses[b];
        let inputs = bus
            .members
            .iter()
            .all(|&m| ctx.syms[m].kind == SymKind::ChildIn && !registers.contains(&m));
        if !inputs || count.get(x) != Some(&1) {
            continue;
        }
        let n = bus.members.len();
        let source = if let Some(inner) = rhs
            .strip_prefix(&format!("{{{n}{{"))
            .and_then(|r| r.strip_suffix("}}"))
        {
            let inner = strip_parens(inner);
            let bare = strip_cast(inner)
                .filter(|x| x.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
            // The sub-blocks see the value's final state: it must be the
            // one at this line.
            if written_after(always, k, inner) {
                continue;
            }
            BusSource::Broadcast(bare.unwrap_or(inner).to_string())
        } else {
            continue;
        };
        ctx.buses[b].source = Some(source);
        forwarded.insert(k);
    }
    remove_lines(always, &forwarded);
}
