//! Merging of consecutive independent kernel loops.
//!
//! Rewrites: consecutive `for` loops of one header (with plain statements
//! between them) become one loop, the statements between moved before it,
//! when no body writes what another reads or writes. Behaviour: independent
//! statements commute, so running them interleaved changes no value. Runs
//! on the rolled IR, last before printing; the loops exist only once rolled.

use super::*;
use crate::hdl::ir::{Else, Stmt};

/// Consecutive kernel loops with the same header become one loop when
/// their bodies are independent (no body reads or writes what another
/// writes), as in `for (k = 1; k < 6; k = k + 1)` shifting six pipeline
/// flags: one loop over all of them, as it would be written by hand. An
/// unrolled loop's iterations become statements of their block first (as
/// they print).
pub(super) fn merge_loops(block: &mut Vec<Stmt>) {
    let old = flatten(std::mem::take(block));
    let mut out = Vec::with_capacity(old.len());
    let mut i = 0;
    while i < old.len() {
        let Stmt::For {
            var,
            from,
            to,
            body,
        } = &old[i]
        else {
            let mut s = old[i].clone();
            for b in blocks_mut(&mut s) {
                merge_loops(b);
            }
            out.push(s);
            i += 1;
            continue;
        };
        let mut body = body.clone();
        let (mut w, mut r) = uses(&body, var);
        // Plain statements between two such loops go before the merged
        // loop when the loops above them do not touch what they do.
        let mut between = vec![];
        let mut next = i + 1;
        loop {
            let mut j = next;
            while j < old.len() && is_plain(&old[j]) {
                j += 1;
            }
            let Some(Stmt::For {
                var: v2,
                from: f2,
                to: t2,
                body: b2,
            }) = old.get(j)
            else {
                break;
            };
            if (v2, f2, t2) != (var, from, to) {
                break;
            }
            let (wm, rm) = uses(&old[next..j], "");
            let (w2, r2) = uses(b2, var);
            if clash(&w, &r, &w2, &r2) || clash(&w, &r, &wm, &rm) {
                break;
            }
            between.extend_from_slice(&old[next..j]);
            body.extend_from_slice(b2);
            w.extend(w2);
            r.extend(r2);
            next = j + 1;
        }
        out.extend(between);
        merge_loops(&mut body);
        out.push(Stmt::For {
            var: var.clone(),
            from: *from,
            to: *to,
            body,
        });
        i = next;
    }
    *block = out;
}

/// Whether one body writes what the other reads or writes.
fn clash(
    w: &BTreeSet<String>,
    r: &BTreeSet<String>,
    w2: &BTreeSet<String>,
    r2: &BTreeSet<String>,
) -> bool {
    w.iter().any(|x| w2.contains(x) || r2.contains(x)) || w2.iter().any(|x| r.contains(x))
}

/// A statement that prints as one line ending in `;` at its block's level.
fn is_plain(s: &Stmt) -> bool {
    match s {
        Stmt::Assign { .. } => true,
        Stmt::Comment(c) => c.ends_with(';'),
        _ => false,
    }
}

/// The names the statements write (an assignment's target) and read
/// (every other name their lines print, `index` aside).
fn uses(stmts: &[Stmt], index: &str) -> (BTreeSet<String>, BTreeSet<String>) {
    let (mut w, mut r) = (BTreeSet::new(), BTreeSet::new());
    let read = |r: &mut BTreeSet<String>, t: &str| {
        for id in identifiers(t) {
            if id != index {
                r.insert(id.to_string());
            }
        }
    };
    fn each<'a>(stmts: &'a [Stmt], f: &mut dyn FnMut(&'a Stmt)) {
        for s in stmts {
            f(s);
            match s {
                Stmt::If {
                    then, otherwise, ..
                } => {
                    each(then, f);
                    let mut e = otherwise;
                    loop {
                        match e {
                            Else::None => break,
                            Else::Block(b) => {
                                each(b, f);
                                break;
                            }
                            Else::If(inner) => {
                                f(inner);
                                match inner.as_ref() {
                                    Stmt::If {
                                        then, otherwise, ..
                                    } => {
                                        each(then, f);
                                        e = otherwise;
                                    }
                                    _ => break,
                                }
                            }
                        }
                    }
                }
                Stmt::Case { arms, .. } => arms.iter().for_each(|a| each(&a.body, f)),
                Stmt::For { body, .. } => each(body, f),
                Stmt::Unrolled { iters, .. } => iters.iter().for_each(|(_, b)| each(b, f)),
                Stmt::Assign { .. } | Stmt::Comment(_) => {}
            }
        }
    }
    each(stmts, &mut |s| match s {
        Stmt::Assign { target, value } => {
            let base = target.text.split('[').next().unwrap_or(&target.text);
            for id in identifiers(&target.text).chain(identifiers(&value.text)) {
                if id == base {
                    w.insert(id.to_string());
                } else if id != index {
                    r.insert(id.to_string());
                }
            }
        }
        Stmt::If { cond, .. } => read(&mut r, &cond.text),
        Stmt::Case { sel, arms } => {
            // `case (sel)`, each `label: begin`, `endcase`.
            read(&mut r, &format!("case ({})", sel.text));
            for a in arms {
                read(&mut r, &a.label);
            }
            read(&mut r, "endcase");
        }
        Stmt::For { var, .. } => read(&mut r, var),
        Stmt::Comment(c) => read(&mut r, c),
        Stmt::Unrolled { .. } => {}
    });
    (w, r)
}

/// The statements with every unrolled loop replaced by its iterations'
/// statements (the lines print the same).
fn flatten(stmts: Vec<Stmt>) -> Vec<Stmt> {
    let mut out = Vec::with_capacity(stmts.len());
    for s in stmts {
        match s {
            Stmt::Unrolled { iters, .. } => {
                for (_, b) in iters {
                    out.extend(flatten(b));
                }
            }
            s => out.push(s),
        }
    }
    out
}

/// The blocks nested directly in a statement.
fn blocks_mut(s: &mut Stmt) -> Vec<&mut Vec<Stmt>> {
    match s {
        Stmt::If {
            then, otherwise, ..
        } => {
            let mut v = vec![then];
            match otherwise {
                Else::None => {}
                Else::Block(b) => v.push(b),
                Else::If(inner) => v.extend(blocks_mut(inner)),
            }
            v
        }
        Stmt::Case { arms, .. } => arms.iter_mut().map(|a| &mut a.body).collect(),
        Stmt::For { body, .. } => vec![body],
        _ => vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::tests::set;
    use crate::hdl::ir::Expr;

    fn for_k(body: Vec<Stmt>) -> Stmt {
        Stmt::For {
            var: "k".into(),
            from: 1,
            to: 6,
            body,
        }
    }

    #[test]
    fn independent_loops_of_one_header_merge_with_the_statements_between_first() {
        let mut k = vec![
            for_k(vec![set(0, "a[k]", "a[k - 1]")]),
            set(2, "x", "y"),
            for_k(vec![set(1, "b[k]", "b[k - 1]")]),
        ];
        merge_loops(&mut k);
        assert_eq!(
            k,
            vec![
                set(2, "x", "y"),
                for_k(vec![set(0, "a[k]", "a[k - 1]"), set(1, "b[k]", "b[k - 1]")]),
            ]
        );
    }

    #[test]
    fn dependent_loops_or_other_headers_stay_apart() {
        // The second body reads what the first writes.
        let mut k = vec![
            for_k(vec![set(0, "a[k]", "c")]),
            for_k(vec![set(1, "b[k]", "a[k]")]),
        ];
        let before = k.clone();
        merge_loops(&mut k);
        assert_eq!(k, before);
        // A statement between writes what the first loop reads.
        let mut k = vec![
            for_k(vec![set(0, "a[k]", "c")]),
            set(2, "c", "d"),
            for_k(vec![set(1, "b[k]", "e")]),
        ];
        let before = k.clone();
        merge_loops(&mut k);
        assert_eq!(k, before);
        // Another range.
        let other = Stmt::For {
            var: "k".into(),
            from: 0,
            to: 6,
            body: vec![set(1, "b[k]", "e")],
        };
        let mut k = vec![for_k(vec![set(0, "a[k]", "c")]), other];
        let before = k.clone();
        merge_loops(&mut k);
        assert_eq!(k, before);
    }

    #[test]
    fn loops_inside_a_branch_merge_and_unrolled_iterations_join_their_block() {
        let mut k = vec![Stmt::If {
            cond: Expr::bit("en"),
            then: vec![
                for_k(vec![set(0, "a[k]", "a[k - 1]")]),
                for_k(vec![set(1, "b[k]", "b[k - 1]")]),
            ],
            otherwise: Else::None,
        }];
        merge_loops(&mut k);
        let Stmt::If { then, .. } = &k[0] else {
            panic!()
        };
        assert_eq!(
            then,
            &vec![for_k(vec![
                set(0, "a[k]", "a[k - 1]"),
                set(1, "b[k]", "b[k - 1]")
            ])]
        );
        let mut k = vec![crate::hdl::ir::tests::unrolled(vec![
            vec![set(0, "p[0]", "q")],
            vec![set(0, "p[1]", "q")],
        ])];
        merge_loops(&mut k);
        assert_eq!(k, vec![set(0, "p[0]", "q"), set(0, "p[1]", "q")]);
    }
}
