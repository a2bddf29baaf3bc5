//! Writes kernel statements ([`super::ir`]) as Verilog lines, each with its
//! indent level. The only place that knows how a statement is spelled; an
//! unrolled loop goes to a caller's `roll` with its iterations' lines.

use super::ir::{Else, Stmt};

/// A line of code and its indent level (four spaces a level).
pub(crate) type Line = (usize, String);

/// Writes one unrolled loop from its iterations' lines: `(level, index,
/// from, to, iterations)` (see [`super::roll::roll`]).
pub(crate) type RollFn<'a> =
    dyn FnMut(usize, &str, usize, usize, Vec<(i64, Vec<Line>)>) -> Vec<Line> + 'a;

/// The statements as lines, the first at `level`, each unrolled loop's
/// iterations one after the other.
#[cfg(test)]
pub(crate) fn lines(stmts: &[Stmt], level: usize) -> Vec<Line> {
    let mut flat = |_: usize, _: &str, _: usize, _: usize, iters: Vec<(i64, Vec<Line>)>| {
        iters.into_iter().flat_map(|(_, ls)| ls).collect()
    };
    lines_rolled(stmts, level, &mut flat)
}

/// The statements as lines, the first at `level`, each unrolled loop as
/// `roll` writes it (inner loops first).
pub(crate) fn lines_rolled(stmts: &[Stmt], level: usize, roll: &mut RollFn) -> Vec<Line> {
    let mut out = vec![];
    block(stmts, level, roll, &mut out);
    out
}

fn block(stmts: &[Stmt], level: usize, roll: &mut RollFn, out: &mut Vec<Line>) {
    for s in stmts {
        stmt(s, level, roll, out);
    }
}

fn stmt(s: &Stmt, level: usize, roll: &mut RollFn, out: &mut Vec<Line>) {
    match s {
        Stmt::Assign { target, value } => {
            out.push((level, format!("{} = {};", target.text, value.text)));
        }
        Stmt::If {
            cond,
            then,
            otherwise,
        } => {
            out.push((level, format!("if ({}) begin", cond.text)));
            block(then, level + 1, roll, out);
            match otherwise {
                Else::None => out.push((level, "end".into())),
                Else::Block(b) => {
                    out.push((level, "end else begin".into()));
                    block(b, level + 1, roll, out);
                    out.push((level, "end".into()));
                }
                Else::If(inner) => {
                    let mut nested = vec![];
                    stmt(inner, level, roll, &mut nested);
                    let mut it = nested.into_iter();
                    if let Some((_, first)) = it.next() {
                        out.push((level, format!("end else {first}")));
                    }
                    out.extend(it);
                }
            }
        }
        Stmt::Case { sel, arms } => {
            out.push((level, format!("case ({})", sel.text)));
            for a in arms {
                out.push((level + 1, format!("{}: begin", a.label)));
                block(&a.body, level + 2, roll, out);
                out.push((level + 1, "end".into()));
            }
            out.push((level, "endcase".into()));
        }
        Stmt::Unrolled {
            index,
            from,
            to,
            iters,
        } => {
            let mut lines = vec![];
            for (k, body) in iters {
                let mut v = vec![];
                block(body, level, roll, &mut v);
                lines.push((*k as i64, v));
            }
            out.extend(roll(level, index, *from, *to, lines));
        }
        Stmt::Comment(c) => out.push((level, format!("// {c}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hdl::ir::tests::set;
    use crate::hdl::ir::{Arm, Expr};

    fn text(v: &[Line]) -> String {
        v.iter()
            .map(|(l, s)| format!("{}{s}\n", "    ".repeat(*l)))
            .collect()
    }

    #[test]
    fn an_unrolled_loop_goes_to_roll_with_its_iterations() {
        let k = vec![Stmt::Unrolled {
            index: "k".into(),
            from: 0,
            to: 2,
            iters: vec![
                (0, vec![set(0, "a[0]", "b[0]")]),
                (1, vec![set(0, "a[1]", "b[1]")]),
            ],
        }];
        assert_eq!(text(&lines(&k, 1)), "    a[0] = b[0];\n    a[1] = b[1];\n");
        let mut seen = vec![];
        let mut roll =
            |level: usize, index: &str, from: usize, to: usize, iters: Vec<(i64, Vec<Line>)>| {
                seen.push((level, index.to_string(), from, to, iters.len()));
                vec![(level, "rolled".to_string())]
            };
        assert_eq!(
            lines_rolled(&k, 1, &mut roll),
            vec![(1, "rolled".to_string())]
        );
        assert_eq!(seen, vec![(1, "k".to_string(), 0, 2, 2)]);
    }

    #[test]
    fn if_else_if_and_case() {
        let k = vec![Stmt::If {
            cond: Expr::bit("a"),
            then: vec![set(0, "x", "1'b1")],
            otherwise: Else::If(Box::new(Stmt::If {
                cond: Expr::bit("b"),
                then: vec![Stmt::Case {
                    sel: Expr::bit("s"),
                    arms: vec![Arm {
                        label: "default".into(),
                        body: vec![],
                    }],
                }],
                otherwise: Else::Block(vec![Stmt::Comment("none".into())]),
            })),
        }];
        assert_eq!(
            text(&lines(&k, 0)),
            "if (a) begin\n    x = 1'b1;\nend else if (b) begin\n    case (s)\n        \
             default: begin\n        end\n    endcase\nend else begin\n    // none\nend\n"
        );
    }
}
