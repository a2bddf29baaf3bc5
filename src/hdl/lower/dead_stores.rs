//! Dropping of literal defaults that a later store replaces.
//!
//! Rewrites: `x = <literal>;` goes when a later statement of the same block
//! (an unrolled loop's iterations count as statements of the block they
//! print in) assigns the same target before any statement mentions `x`,
//! and that later value does not read `x`. Behaviour: statements of
//! `always @(*)` run in order without delay, so nothing observes `x`
//! between the two stores, and a literal reads nothing (no read bit is
//! lost). Runs on the rolled IR, before printing.

use super::*;
use crate::hdl::ir::{Else, Stmt};

/// Drops an assignment of a literal that a later one to the same target in
/// the same block, not inside a condition, replaces before anything mentions
/// the target (`c_valid = 1'b0;` ... `c_valid = vc_q[22];`, also in one
/// iteration of a loop): a default that rust-hdl code writes for safety,
/// dead in the sequential always block.
pub(super) fn drop_dead_stores(block: &mut Vec<Stmt>) {
    let gone = {
        let mut flat = vec![];
        flatten(block, &mut flat);
        dead(&flat)
    };
    let mut n = 0;
    retain_flat(block, &mut |_| {
        n += 1;
        !gone.contains(&(n - 1))
    });
    for_each_flat_mut(block, &mut |s| match s {
        Stmt::If {
            then, otherwise, ..
        } => {
            drop_dead_stores(then);
            let mut e = otherwise;
            loop {
                match e {
                    Else::None => break,
                    Else::Block(b) => {
                        drop_dead_stores(b);
                        break;
                    }
                    Else::If(inner) => match inner.as_mut() {
                        Stmt::If {
                            then, otherwise, ..
                        } => {
                            drop_dead_stores(then);
                            e = otherwise;
                        }
                        _ => break,
                    },
                }
            }
        }
        Stmt::Case { arms, .. } => arms.iter_mut().for_each(|a| drop_dead_stores(&mut a.body)),
        Stmt::For { body, .. } => drop_dead_stores(body),
        _ => {}
    });
}

/// The indices (in `flat`) of the dead literal stores of one block.
fn dead(flat: &[&Stmt]) -> BTreeSet<usize> {
    let mut gone = BTreeSet::new();
    for (k, s) in flat.iter().enumerate() {
        let Some((target, value)) = s.as_assign() else {
            continue;
        };
        // Only a literal: a dropped read of a signal could leave it unread.
        if super::literal::parse_text(&value.text).is_err() {
            continue;
        }
        let base = target.text.split('[').next().unwrap_or(&target.text);
        for later in &flat[k + 1..] {
            if let Some((t2, v2)) = later.as_assign() {
                if t2.text == target.text {
                    // The right side may read the target itself (x = x + 1).
                    if !identifiers(&v2.text).any(|id| id == base) {
                        gone.insert(k);
                    }
                    break;
                }
            }
            if mentions(later, base) {
                break;
            }
        }
    }
    gone
}

/// The statements of a block as they print in it: an unrolled loop's
/// iterations in place of the loop.
fn flatten<'a>(stmts: &'a [Stmt], out: &mut Vec<&'a Stmt>) {
    for s in stmts {
        match s {
            Stmt::Unrolled { iters, .. } => iters.iter().for_each(|(_, b)| flatten(b, out)),
            _ => out.push(s),
        }
    }
}

/// `Vec::retain` over the flattened statements, in their order.
fn retain_flat(stmts: &mut Vec<Stmt>, keep: &mut dyn FnMut(&Stmt) -> bool) {
    stmts.retain_mut(|s| match s {
        Stmt::Unrolled { iters, .. } => {
            iters.iter_mut().for_each(|(_, b)| retain_flat(b, keep));
            true
        }
        _ => keep(s),
    });
}

fn for_each_flat_mut(stmts: &mut [Stmt], f: &mut dyn FnMut(&mut Stmt)) {
    for s in stmts {
        match s {
            Stmt::Unrolled { iters, .. } => {
                iters.iter_mut().for_each(|(_, b)| for_each_flat_mut(b, f))
            }
            _ => f(s),
        }
    }
}

/// Whether a printed statement names `base` anywhere (its lines' words).
fn mentions(s: &Stmt, base: &str) -> bool {
    let has = |t: &str| identifiers(t).any(|id| id == base);
    match s {
        Stmt::Assign { target, value } => has(&target.text) || has(&value.text),
        Stmt::If {
            cond,
            then,
            otherwise,
        } => {
            has(&cond.text)
                || then.iter().any(|s| mentions(s, base))
                || match otherwise {
                    Else::None => false,
                    Else::Block(b) => b.iter().any(|s| mentions(s, base)),
                    Else::If(inner) => mentions(inner, base),
                }
        }
        Stmt::Case { sel, arms } => {
            has(&sel.text)
                || arms
                    .iter()
                    .any(|a| has(&a.label) || a.body.iter().any(|s| mentions(s, base)))
        }
        Stmt::Unrolled { iters, .. } => iters
            .iter()
            .any(|(_, b)| b.iter().any(|s| mentions(s, base))),
        Stmt::For { var, body, .. } => has(var) || body.iter().any(|s| mentions(s, base)),
        Stmt::Comment(c) => has(c),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::tests::{set, unrolled};
    use crate::hdl::ir::Expr;

    #[test]
    fn a_literal_default_replaced_before_any_mention_goes() {
        let mut k = vec![
            set(0, "v", "1'b0"),
            set(1, "a", "b"),
            set(0, "v", "c"),
            set(2, "w", "1'b0"),
            set(3, "u", "w"),
            set(2, "w", "1'b1"),
        ];
        drop_dead_stores(&mut k);
        assert_eq!(
            k,
            vec![
                set(1, "a", "b"),
                set(0, "v", "c"),
                set(2, "w", "1'b0"),
                set(3, "u", "w"),
                set(2, "w", "1'b1"),
            ]
        );
    }

    #[test]
    fn a_store_that_reads_the_target_or_sits_in_a_branch_keeps_the_default() {
        let branch = Stmt::If {
            cond: Expr::bit("e"),
            then: vec![set(0, "v", "d")],
            otherwise: Else::None,
        };
        let mut k = vec![set(0, "v", "1'b0"), branch.clone(), set(0, "v", "v + 1")];
        let before = k.clone();
        drop_dead_stores(&mut k);
        assert_eq!(k, before);
        let mut k = vec![set(0, "x", "1'b0"), set(0, "x", "x | y")];
        let before = k.clone();
        drop_dead_stores(&mut k);
        assert_eq!(k, before);
        // Inside the branch, its own block.
        let mut k = vec![Stmt::If {
            cond: Expr::bit("e"),
            then: vec![set(0, "v", "1'b0"), set(0, "v", "d")],
            otherwise: Else::None,
        }];
        drop_dead_stores(&mut k);
        assert_eq!(k, vec![branch]);
    }

    #[test]
    fn an_unrolled_loops_iterations_are_statements_of_the_block() {
        // v[0] = 0 in one iteration, v[0] = c after the loop.
        let mut k = vec![
            unrolled(vec![vec![set(0, "v[0]", "1'b0")], vec![set(1, "z", "y")]]),
            set(0, "v[0]", "c"),
        ];
        drop_dead_stores(&mut k);
        assert_eq!(
            k,
            vec![
                unrolled(vec![vec![], vec![set(1, "z", "y")]]),
                set(0, "v[0]", "c"),
            ]
        );
        // A comment naming the target counts as a mention (it is printed).
        let mut k = vec![
            set(0, "v", "1'b0"),
            Stmt::Comment("v is set below".into()),
            set(0, "v", "c"),
        ];
        let before = k.clone();
        drop_dead_stores(&mut k);
        assert_eq!(k, before);
    }
}
