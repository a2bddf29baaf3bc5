//! Dropping of literal defaults that a later store replaces.
//!
//! Rewrites: `x = <literal>;` goes when a later statement of the same block,
//! at the same level, assigns the same target before any line mentions `x`,
//! and that later value does not read `x`. Behaviour: statements of
//! `always @(*)` run in order without delay, so nothing observes `x`
//! between the two stores, and a literal reads nothing (no read bit is
//! lost). Still a text pass: it runs after loops roll, on printed lines.

use super::*;

/// Drops an assignment of a literal that a later one to the same target in
/// the same block, not inside a condition, replaces before anything mentions
/// the target (`c_valid = 1'b0;` ... `c_valid = vc_q[22];`, also in one
/// iteration of a loop): a default that rust-hdl code writes for safety,
/// dead in the sequential always block.
pub(super) fn drop_dead_stores(always: &mut Lines) {
    let mut gone = BTreeSet::new();
    let v = &always.v;
    for (k, (lvl, line)) in v.iter().enumerate() {
        let Some((target, value)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
            continue;
        };
        // Only a literal: a dropped read of a signal could leave it unread.
        if super::literal::parse_text(value).is_err() {
            continue;
        }
        let base = target.split('[').next().unwrap_or(target);
        for (l2, later) in &v[k + 1..] {
            // (A line above this level ends the block.)
            if *l2 < *lvl {
                break;
            }
            if *l2 == *lvl && later.starts_with(&format!("{target} = ")) {
                // The right side may read the target itself (x = x + 1).
                let (_, rhs) = later.split_once(" = ").unwrap_or_default();
                if !identifiers(rhs).any(|id| id == base) {
                    gone.insert(k);
                }
                break;
            }
            if identifiers(later).any(|id| id == base) {
                break;
            }
        }
    }
    remove_lines(always, &gone);
}
