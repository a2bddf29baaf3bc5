//! Lowering of a kernel's statements (assignments, `if`, `case`, loops) to
//! the statement IR ([`crate::hdl::ir`]).

use super::*;
use crate::hdl::ir::{Arm, Else, Expr, Stmt};

impl Ctx {
    // ----- statements --------------------------------------------------

    /// The temporaries an expression needed, assigned before its statement.
    pub(super) fn flush_pre(&mut self, out: &mut Vec<Stmt>) {
        out.append(&mut self.pre);
    }

    pub(super) fn lvalue(&mut self, e: &VerilogExpression) -> R<usize> {
        let VerilogExpression::Signal(s) = e else {
            return self.err("assignment to something that is not a signal");
        };
        let x = self.resolve(s)?;
        let Some(i) = x.sym else {
            return self.err(format!("assignment to loop index `{s}`"));
        };
        match self.syms[i].kind {
            SymKind::Output
            | SymKind::Local
            | SymKind::ChildIn
            | SymKind::InOut
            | SymKind::ChildInOut => {
                self.written[i] = true;
                self.writes[i] += 1;
                Ok(i)
            }
            _ => self.err(format!(
                "the kernel assigns `{s}`, an input, a constant or a sub-block output"
            )),
        }
    }

    pub(super) fn block(&mut self, b: &VerilogBlock, out: &mut Vec<Stmt>) -> R<()> {
        for s in b {
            self.stmt(s, out)?;
        }
        Ok(())
    }

    pub(super) fn stmt(&mut self, s: &VerilogStatement, out: &mut Vec<Stmt>) -> R<()> {
        match s {
            VerilogStatement::Assignment(l, r) => {
                let i = self.lvalue(l)?;
                let w = self.syms[i].width;
                let v = self.lower(r, Some(w))?;
                let v = self.fit(v, w)?;
                let t = self.txt_top(&v);
                self.flush_pre(out);
                let name = self.syms[i].vname.clone();
                out.push(Stmt::assign(i, true, name, Expr::new(t, w, v.signed)));
            }
            VerilogStatement::SliceAssignment {
                base,
                width,
                offset,
                replacement,
            } => {
                let i = self.lvalue(base)?;
                let sw = self.syms[i].width;
                let name = self.syms[i].vname.clone();
                let v = self.lower(replacement, Some(*width))?;
                let v = self.fit(v, *width)?;
                let t = self.txt_top(&v);
                let o = self.lower(offset, None)?;
                let target = if let Some(k) = o.konst.as_ref().and_then(|k| k.to_usize()) {
                    if k + width > sw {
                        return self.err(format!("slice [{}:{k}] of the {sw}-bit `{name}`", k + width - 1));
                    }
                    if *width == sw {
                        name
                    } else {
                        self.bits_text(i, k + width - 1, k)
                    }
                } else if self.syms[i].lane.is_some() {
                    return self.err(format!(
                        "a variable slice assignment of the lane `{name}` (assign the lane whole)"
                    ));
                } else {
                    let o = self.unsigned_of(o);
                    let ot = self.fit(o, index_bits(sw))?;
                    let ot = self.txt_top(&ot);
                    format!("{name}[{ot} +: {width}]")
                };
                self.flush_pre(out);
                let whole = target == self.syms[i].vname;
                let value = Expr::new(t, *width, v.signed);
                out.push(Stmt::assign(i, whole, target, value));
            }
            VerilogStatement::If(c) => self.if_chain(c, out)?,
            VerilogStatement::Match(m) => self.case(m, out)?,
            VerilogStatement::Loop(l) => {
                let (from, to) = (l.from.as_usize(), l.to.as_usize());
                // One iteration at a time; `roll::roll` writes the loop
                // back as a `for` where it can.
                let mut iters = vec![];
                for k in from..to {
                    self.loops.push((l.index.clone(), k as i64));
                    let mut body = vec![];
                    let r = self.block(&l.block, &mut body);
                    self.loops.pop();
                    r?;
                    iters.push((k, body));
                }
                out.push(Stmt::Unrolled {
                    index: l.index.clone(),
                    from,
                    to,
                    iters,
                });
            }
            VerilogStatement::Comment(c) => {
                out.push(Stmt::Comment(c.replace(['\n', '\r'], " ")));
            }
            VerilogStatement::Link(_) => {
                return self.err(
                    "join/link of interfaces is not supported by this backend yet: connect the signals in the kernel",
                )
            }
            VerilogStatement::Macro(b) => self.block(b, out)?,
        }
        Ok(())
    }

    pub(super) fn if_chain(&mut self, c: &VerilogConditional, out: &mut Vec<Stmt>) -> R<()> {
        let t = self.lower(&c.test, Some(1))?;
        let t = self.fit(t, 1)?;
        let tt = self.txt_top(&t);
        self.flush_pre(out);
        let mut then = vec![];
        self.block(&c.then, &mut then)?;
        let otherwise = match &c.otherwise {
            VerilogBlockOrConditional::None => Else::None,
            VerilogBlockOrConditional::Block(b) => {
                let mut v = vec![];
                self.block(b, &mut v)?;
                Else::Block(v)
            }
            VerilogBlockOrConditional::Conditional(s) => {
                // A bare nested `if` (no temporaries first) is written
                // `end else if`; anything else inside `else begin .. end`.
                let mut inner = vec![];
                self.stmt(s, &mut inner)?;
                let hoist = matches!(s.as_ref(), VerilogStatement::If(_))
                    && matches!(inner.first(), Some(Stmt::If { .. }));
                match inner.pop() {
                    Some(x) if hoist => Else::If(Box::new(x)),
                    Some(x) => {
                        inner.push(x);
                        Else::Block(inner)
                    }
                    None => Else::Block(inner),
                }
            }
        };
        out.push(Stmt::If {
            cond: Expr::new(tt, 1, t.signed),
            then,
            otherwise,
        });
        Ok(())
    }

    pub(super) fn case(&mut self, m: &VerilogMatch, out: &mut Vec<Stmt>) -> R<()> {
        let t = self.lower(&m.test, None)?;
        let t = if t.is_flex() {
            let w = t.own_w;
            self.fit(t, w)?
        } else {
            t
        };
        let w = t.w.unwrap_or(1);
        let tt = self.txt_top(&t);
        self.flush_pre(out);
        let mut arms = vec![];
        let mut has_default = false;
        for c in &m.cases {
            let cond = c.condition.trim();
            let label = if cond == "default" || cond == "_" {
                has_default = true;
                "default".to_string()
            } else if let Some(v) = literal::parse_rust_int(cond) {
                if !fits(&v, w) {
                    return self.err(format!(
                        "case value {cond} does not fit the {w}-bit selector"
                    ));
                }
                fmt(&v, w, false)
            } else {
                let e = self.resolve(cond)?;
                let e = self.fit(e, w)?;
                self.txt(&e)
            };
            let mut body = vec![];
            self.block(&c.block, &mut body)?;
            arms.push(Arm { label, body });
        }
        if !has_default {
            arms.push(Arm {
                label: "default".into(),
                body: vec![],
            });
        }
        out.push(Stmt::Case {
            sel: Expr::new(tt, w, t.signed),
            arms,
        });
        Ok(())
    }
}
