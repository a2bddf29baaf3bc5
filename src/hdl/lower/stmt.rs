//! Lowering of a kernel's statements (assignments, `if`, `case`, loops).

use super::*;

impl Ctx {
    // ----- statements --------------------------------------------------

    pub(super) fn flush_pre(&mut self, out: &mut Lines) {
        for p in std::mem::take(&mut self.pre) {
            out.line(p);
        }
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

    pub(super) fn block(&mut self, b: &VerilogBlock, out: &mut Lines) -> R<()> {
        for s in b {
            self.stmt(s, out)?;
        }
        Ok(())
    }

    pub(super) fn stmt(&mut self, s: &VerilogStatement, out: &mut Lines) -> R<()> {
        match s {
            VerilogStatement::Assignment(l, r) => {
                let i = self.lvalue(l)?;
                let w = self.syms[i].width;
                let v = self.lower(r, Some(w))?;
                let v = self.fit(v, w)?;
                let t = self.txt_top(&v);
                self.flush_pre(out);
                out.line(format!("{} = {};", self.syms[i].vname, t));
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
                out.line(format!("{target} = {t};"));
            }
            VerilogStatement::If(c) => self.if_chain(c, out)?,
            VerilogStatement::Match(m) => self.case(m, out)?,
            VerilogStatement::Loop(l) => {
                let (from, to) = (l.from.as_usize(), l.to.as_usize());
                // One iteration at a time between markers; `lanes::reroll`
                // writes the loop back as a `for` where it can.
                out.line(lanes::loop_begin(&l.index, from, to));
                for k in from..to {
                    self.loops.push((l.index.clone(), k as i64));
                    out.line(lanes::iteration(k));
                    let r = self.block(&l.block, out);
                    self.loops.pop();
                    r?;
                }
                out.line(lanes::loop_end());
            }
            VerilogStatement::Comment(c) => {
                out.line(format!("// {}", c.replace(['\n', '\r'], " ")));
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

    pub(super) fn if_chain(&mut self, c: &VerilogConditional, out: &mut Lines) -> R<()> {
        let t = self.lower(&c.test, Some(1))?;
        let t = self.fit(t, 1)?;
        let tt = self.txt_top(&t);
        self.flush_pre(out);
        out.line(format!("if ({tt}) begin"));
        out.level += 1;
        self.block(&c.then, out)?;
        out.level -= 1;
        match &c.otherwise {
            VerilogBlockOrConditional::None => out.line("end"),
            VerilogBlockOrConditional::Block(b) => {
                out.line("end else begin");
                out.level += 1;
                self.block(b, out)?;
                out.level -= 1;
                out.line("end");
            }
            VerilogBlockOrConditional::Conditional(s) => {
                // Render the nested statement as if inside `else begin .. end`;
                // when it is a bare `if` (no temporaries first), hoist it to
                // `end else if`.
                let mut inner = Lines::at(out.level + 1);
                self.stmt(s, &mut inner)?;
                let hoist = matches!(s.as_ref(), VerilogStatement::If(_))
                    && inner
                        .v
                        .first()
                        .is_some_and(|(l, t)| *l == out.level + 1 && t.starts_with("if ("));
                if hoist {
                    let mut it = inner.v.into_iter();
                    if let Some((_, first)) = it.next() {
                        out.line(format!("end else {first}"));
                    }
                    for (l, t) in it {
                        out.v.push((l - 1, t));
                    }
                } else {
                    out.line("end else begin");
                    out.v.extend(inner.v);
                    out.line("end");
                }
            }
        }
        Ok(())
    }

    pub(super) fn case(&mut self, m: &VerilogMatch, out: &mut Lines) -> R<()> {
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
        out.line(format!("case ({tt})"));
        out.level += 1;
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
            out.line(format!("{label}: begin"));
            out.level += 1;
            self.block(&c.block, out)?;
            out.level -= 1;
            out.line("end");
        }
        if !has_default {
            out.line("default: begin");
            out.line("end");
        }
        out.level -= 1;
        out.line("endcase");
        Ok(())
    }
}
