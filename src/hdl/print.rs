//! Writes kernel statements ([`super::ir`]) as Verilog lines, each with its
//! indent level. The only place that knows how a statement is spelled
//! (loops are rolled before, by [`super::roll::roll_all`]).

use super::ir::{Else, Stmt};

/// A line of code and its indent level (four spaces a level).
pub(crate) type Line = (usize, String);

/// The statements as lines, the first at `level`, an unrolled loop's
/// iterations one after the other.
pub(crate) fn lines(stmts: &[Stmt], level: usize) -> Vec<Line> {
    let mut out = vec![];
    block(stmts, level, &mut out);
    out
}

fn block(stmts: &[Stmt], level: usize, out: &mut Vec<Line>) {
    for s in stmts {
        stmt(s, level, out);
    }
}

fn stmt(s: &Stmt, level: usize, out: &mut Vec<Line>) {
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
            block(then, level + 1, out);
            match otherwise {
                Else::None => out.push((level, "end".into())),
                Else::Block(b) => {
                    out.push((level, "end else begin".into()));
                    block(b, level + 1, out);
                    out.push((level, "end".into()));
                }
                Else::If(inner) => {
                    let mut nested = vec![];
                    stmt(inner, level, &mut nested);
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
                block(&a.body, level + 2, out);
                out.push((level + 1, "end".into()));
            }
            out.push((level, "endcase".into()));
        }
        Stmt::Unrolled { iters, .. } => {
            for (_, body) in iters {
                block(body, level, out);
            }
        }
        Stmt::For {
            var,
            from,
            to,
            body,
        } => {
            out.push((
                level,
                format!("for ({var} = {from}; {var} < {to}; {var} = {var} + 1) begin"),
            ));
            block(body, level + 1, out);
            out.push((level, "end".into()));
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
    fn an_unrolled_loop_prints_its_iterations_a_rolled_one_a_for() {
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
        let k = vec![Stmt::For {
            var: "k".into(),
            from: 0,
            to: 2,
            body: vec![set(0, "a[k]", "b[k]")],
        }];
        assert_eq!(
            text(&lines(&k, 0)),
            "for (k = 0; k < 2; k = k + 1) begin\n    a[k] = b[k];\nend\n"
        );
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
