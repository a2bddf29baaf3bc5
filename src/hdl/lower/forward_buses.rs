//! Forwarding of broadcasts into sub-block input buses.
//!
//! Rewrites: a top-level `bus = {N{v}};` into sub-block inputs, where `bus`
//! occurs nowhere else, goes; the sub-blocks connect to `v`. Behaviour: the
//! copy runs unconditionally and no later statement assigns a name in `v`,
//! so every lane equals `v` at every instant. It runs on the rolled IR
//! ([`crate::hdl::roll::roll_all`]): such a broadcast exists only once a
//! loop has rolled into a whole-bus copy.

use super::*;
use crate::hdl::ir::{self, Stmt};

/// Finds the sub-block input buses that the kernel sets to one value in every
/// lane (`coef_en = {32{en_c}};`): the sub-blocks connect to the value and
/// the broadcast goes. (Copies lane by lane are [`forward_copied_lanes`].)
pub(super) fn forward_copied_buses(
    ctx: &mut Ctx,
    kernel: &mut Vec<Stmt>,
    registers: &BTreeSet<usize>,
) {
    let count = ir::word_counts(kernel);
    let mut forwarded = BTreeSet::new();
    let mut sources = vec![];
    for (k, target, value) in ir::top_assigns(kernel) {
        let (x, rhs) = (target.text.as_str(), value.text.as_str());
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
        let Some(inner) = rhs
            .strip_prefix(&format!("{{{n}{{"))
            .and_then(|r| r.strip_suffix("}}"))
        else {
            continue;
        };
        let inner = strip_parens(inner);
        let bare =
            strip_cast(inner).filter(|x| x.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        // The sub-blocks see the value's final state: it must be the one at
        // this statement.
        if identifiers(inner).any(|w| ir::assigned_after(kernel, k, w)) {
            continue;
        }
        sources.push((b, bare.unwrap_or(inner).to_string()));
        forwarded.insert(k);
    }
    for (b, v) in sources {
        ctx.buses[b].source = Some(BusSource::Broadcast(v));
    }
    ir::remove_top(kernel, &forwarded);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::{Else, Expr};

    /// A module with inputs `en`, `l` and a two-lane sub-block input bus
    /// `u_en` (returned: the module and its lanes).
    fn module() -> (Ctx, [usize; 2]) {
        let mut ctx = Ctx::new("m".into());
        ctx.declare("en", 1, false, SymKind::Input, None);
        ctx.declare("l", 1, false, SymKind::Local, None);
        let d0 = ctx.declare("u$en$0", 1, false, SymKind::ChildIn, None);
        let d1 = ctx.declare("u$en$1", 1, false, SymKind::ChildIn, None);
        ctx.buses.push(Bus {
            name: "u_en".into(),
            elem: 1,
            members: vec![d0, d1],
            decl: "reg",
            array: false,
            source: None,
        });
        for (k, &i) in [d0, d1].iter().enumerate() {
            ctx.syms[i].lane = Some((0, k));
            ctx.syms[i].vname = format!("u_en[{k}]");
        }
        (ctx, [d0, d1])
    }

    fn broadcast(lane: usize, v: &str) -> Stmt {
        Stmt::assign(
            lane,
            true,
            "u_en",
            Expr::new(format!("{{2{{{v}}}}}"), 2, false),
        )
    }

    #[test]
    fn a_broadcast_of_a_stable_value_is_forwarded() {
        let (mut ctx, [d0, _]) = module();
        let keep = Stmt::assign(1, true, "l", Expr::bit("en"));
        let mut kernel = vec![broadcast(d0, "($signed(en))"), keep.clone()];
        forward_copied_buses(&mut ctx, &mut kernel, &BTreeSet::new());
        assert_eq!(kernel, vec![keep]);
        assert!(matches!(&ctx.buses[0].source, Some(BusSource::Broadcast(v)) if v == "en"));
    }

    #[test]
    fn a_broadcast_of_a_value_stored_later_stays() {
        let (mut ctx, [d0, _]) = module();
        let late = Stmt::If {
            cond: Expr::bit("en"),
            then: vec![Stmt::assign(1, true, "l", Expr::bit("1'b1"))],
            otherwise: Else::None,
        };
        let mut kernel = vec![broadcast(d0, "l"), late];
        let before = kernel.clone();
        forward_copied_buses(&mut ctx, &mut kernel, &BTreeSet::new());
        assert_eq!(kernel, before);
        assert!(ctx.buses[0].source.is_none());
        // Nor one whose bus occurs elsewhere.
        let mut kernel = vec![
            broadcast(d0, "en"),
            Stmt::assign(1, true, "l", Expr::bit("u_en[0]")),
        ];
        let before = kernel.clone();
        forward_copied_buses(&mut ctx, &mut kernel, &BTreeSet::new());
        assert_eq!(kernel, before);
    }
}
