//! Lowering of rust-hdl expressions to typed, rendered expressions.

use super::*;

impl Ctx {
    // ----- expressions -------------------------------------------------

    pub(super) fn lower(&mut self, e: &VerilogExpression, want: Option<usize>) -> R<Ex> {
        use VerilogExpression as E;
        match e {
            E::Signal(s) => self.resolve(s),
            E::Literal(l) => {
                let lit = literal::parse(l).map_err(|m| HdlError::Emit {
                    module: self.module.clone(),
                    message: m,
                })?;
                Ok(Ex::flex(lit.value, lit.width))
            }
            E::Paren(x) => self.lower(x, want),
            E::Cast(x, m) => {
                let v = self.lower(x, Some(*m))?;
                let v = self.unsigned_of(v);
                self.fit(v, *m)
            }
            E::Signed(x) => {
                let v = self.lower(x, want)?;
                if v.is_flex() {
                    return Ok(Ex { signed: true, ..v });
                }
                if !v.signed {
                    // signed_cast: same bits, now signed.
                    let w = v.w.unwrap_or(1);
                    if let Some(k) = &v.konst {
                        return Ok(Ex::sized(k, w, true));
                    }
                    let t = self.txt_top(&v);
                    return Ok(Ex::expr(format!("$signed({t})"), w, true, false));
                }
                // signed_bit_cast::<M, N>: rust-hdl keeps no M in the AST; the
                // context's width is M, and the value is sign-extended to it.
                match want {
                    Some(m) if Some(m) != v.w => self.fit(v, m),
                    _ => Ok(v),
                }
            }
            E::Unsigned(x) => {
                let v = self.lower(x, want)?;
                Ok(self.unsigned_of(v))
            }
            E::Binary(l, op, r) => self.binary(l, op, r, want),
            E::Unary(op, x) => self.unary(op, x, want),
            E::Index(a, b) => {
                let v = self.lower(a, None)?;
                let i = self.lower(b, None)?;
                if let Some(k) = i.konst.as_ref().and_then(|k| k.to_usize()) {
                    return self.select(v, k, k);
                }
                if v.konst.is_some() && v.is_flex() {
                    return self.err("bit index into an unsized literal");
                }
                let w = v.w.unwrap_or(1);
                if w == 1 {
                    let _ = self.txt(&i);
                    return self.select(v, 0, 0);
                }
                let s = self.named(v)?;
                let si = s.sym.unwrap_or_default();
                self.mark_all(si);
                let i = self.unsigned_of(i);
                let it = self.fit(i, index_bits(w))?;
                let it = self.txt_top(&it);
                Ok(Ex::expr(
                    format!("{}[{}]", self.syms[si].vname, it),
                    1,
                    false,
                    false,
                ))
            }
            E::Slice(a, width, off) => {
                let v = self.lower(a, None)?;
                let o = self.lower(off, None)?;
                if let Some(k) = o.konst.as_ref().and_then(|k| k.to_usize()) {
                    return self.select(v, k + width - 1, k);
                }
                let w = match v.w {
                    Some(w) => w,
                    None => return self.err("part-select of an unsized literal"),
                };
                if *width > w {
                    return self.err(format!("{width}-bit slice of a {w}-bit value"));
                }
                let s = self.named(v)?;
                let si = s.sym.unwrap_or_default();
                self.mark_all(si);
                let o = self.unsigned_of(o);
                let ot = self.fit(o, index_bits(w))?;
                let ot = self.txt_top(&ot);
                Ok(Ex::expr(
                    format!("{}[{} +: {}]", self.syms[si].vname, ot, width),
                    *width,
                    false,
                    false,
                ))
            }
            E::IndexReplace(a, n, val) => {
                let v = self.lower(a, want)?;
                let v = match v.w {
                    Some(_) => v,
                    None => {
                        let w = want.unwrap_or(v.own_w);
                        self.fit(v, w)?
                    }
                };
                let w = v.w.unwrap_or(1);
                let x = self.lower(val, Some(1))?;
                let x = self.fit(x, 1)?;
                let n = self.lower(n, None)?;
                if let Some(k) = n.konst.as_ref().and_then(|k| k.to_usize()) {
                    if k >= w {
                        return self.err(format!("replace_bit({k}) on a {w}-bit value"));
                    }
                    if w == 1 {
                        return Ok(x);
                    }
                    let s = self.simple(v)?;
                    let mut parts = vec![];
                    if k + 1 < w {
                        let hi = self.select(s.clone(), w - 1, k + 1)?;
                        parts.push(hi.text);
                    }
                    parts.push(self.txt(&x));
                    if k > 0 {
                        let lo = self.select(s, k - 1, 0)?;
                        parts.push(lo.text);
                    }
                    return Ok(Ex::expr(
                        format!("{{{}}}", parts.join(", ")),
                        w,
                        false,
                        false,
                    ));
                }
                let s = self.simple(v)?;
                let st = self.txt(&s);
                let nt = self.txt(&n);
                let xe = self.fit(x, w)?;
                let xt = self.txt(&xe);
                let one = fmt(&BigInt::one(), w, false);
                Ok(Ex::expr(
                    format!("(({st} & ~({one} << {nt})) | ({xt} << {nt}))"),
                    w,
                    false,
                    true,
                ))
            }
        }
    }

    pub(super) fn unary(
        &mut self,
        op: &VerilogOpUnary,
        x: &VerilogExpression,
        want: Option<usize>,
    ) -> R<Ex> {
        let v = self.lower(x, want)?;
        let v = if v.is_flex() {
            let w = want.unwrap_or(v.own_w).max(1);
            self.fit(v, w)?
        } else {
            v
        };
        let w = v.w.unwrap_or(1);
        if let Some(k) = v.konst.clone() {
            let mask = (BigInt::one() << w) - 1u32;
            let r = match op {
                VerilogOpUnary::Not => Some((&mask ^ &k, w)),
                VerilogOpUnary::Neg => Some((wrap(&(-k), w), w)),
                VerilogOpUnary::All => Some((BigInt::from(u8::from(k == mask)), 1)),
                VerilogOpUnary::Any => Some((BigInt::from(u8::from(!k.is_zero())), 1)),
                VerilogOpUnary::Xor => None,
            };
            if let Some((r, rw)) = r {
                return Ok(Ex::sized(&r, rw, v.signed && rw == w));
            }
        }
        let t = self.txt(&v);
        Ok(match op {
            VerilogOpUnary::Not => Ex::expr(format!("(~{t})"), w, v.signed, true),
            VerilogOpUnary::Neg => Ex::expr(format!("(-{t})"), w, v.signed, true),
            VerilogOpUnary::All => Ex::expr(format!("(&{t})"), 1, false, true),
            VerilogOpUnary::Any => Ex::expr(format!("(|{t})"), 1, false, true),
            VerilogOpUnary::Xor => Ex::expr(format!("(^{t})"), 1, false, true),
        })
    }

    pub(super) fn binary(
        &mut self,
        l: &VerilogExpression,
        op: &VerilogOp,
        r: &VerilogExpression,
        want: Option<usize>,
    ) -> R<Ex> {
        use VerilogOp::*;
        let sym = match op {
            Add => "+",
            Sub => "-",
            Mul => "*",
            LogicalAnd => "&&",
            LogicalOr => "||",
            BitXor => "^",
            BitAnd => "&",
            BitOr => "|",
            Shl => "<<",
            Shr => ">>",
            Eq => "==",
            Lt => "<",
            Le => "<=",
            Ne => "!=",
            Ge => ">=",
            Gt => ">",
        };
        match op {
            Add | Sub | BitAnd | BitOr | BitXor | Mul => {
                let is_mul = matches!(op, Mul);
                let sub_want = if is_mul { None } else { want };
                let a = self.lower(l, sub_want)?;
                let b = self.lower(r, sub_want)?;
                if a.is_flex() && b.is_flex() {
                    let (x, y) = (
                        a.konst.clone().unwrap_or_default(),
                        b.konst.clone().unwrap_or_default(),
                    );
                    let v = match op {
                        Add => x + y,
                        Sub => x - y,
                        Mul => x * y,
                        BitAnd => x & y,
                        BitOr => x | y,
                        _ => x ^ y,
                    };
                    return Ok(Ex::flex(v, a.own_w.max(b.own_w)));
                }
                let (a, b) = adopt_signedness(a, b);
                let signed = a.signed && b.signed;
                let w = if is_mul {
                    let wa = a.w.or(b.w).unwrap_or(1);
                    let wb = b.w.or(a.w).unwrap_or(1);
                    wa + wb
                } else {
                    a.w.unwrap_or(0).max(b.w.unwrap_or(0))
                };
                let a = self.fit(a, w)?;
                let b = self.fit(b, w)?;
                let (ta, tb) = (self.txt(&a), self.txt(&b));
                Ok(Ex::expr(format!("({ta} {sym} {tb})"), w, signed, true))
            }
            Shl | Shr => {
                let a = self.lower(l, want)?;
                let b = self.lower(r, None)?;
                if a.is_flex() {
                    if let (Some(x), Some(k)) =
                        (&a.konst, b.konst.as_ref().and_then(|k| k.to_usize()))
                    {
                        let v = if matches!(op, Shl) { x << k } else { x >> k };
                        return Ok(Ex::flex(v, a.own_w));
                    }
                }
                let a = match a.w {
                    Some(_) => a,
                    None => {
                        let w = want.unwrap_or(a.own_w).max(1);
                        self.fit(a, w)?
                    }
                };
                let w = a.w.unwrap_or(1);
                let ta = self.txt(&a);
                let tb = match &b.konst {
                    Some(k) => {
                        let kw = if fits(k, w) { w } else { k.bits() as usize };
                        fmt(k, kw.max(1), false)
                    }
                    None => self.txt(&b),
                };
                Ok(Ex::expr(format!("({ta} {sym} {tb})"), w, a.signed, true))
            }
            Eq | Ne | Lt | Le | Gt | Ge => {
                let a = self.lower(l, None)?;
                let b = self.lower(r, None)?;
                if a.is_flex() && b.is_flex() {
                    let (x, y) = (
                        a.konst.clone().unwrap_or_default(),
                        b.konst.clone().unwrap_or_default(),
                    );
                    let v = match op {
                        Eq => x == y,
                        Ne => x != y,
                        Lt => x < y,
                        Le => x <= y,
                        Gt => x > y,
                        _ => x >= y,
                    };
                    return Ok(Ex::sized(&BigInt::from(u8::from(v)), 1, false));
                }
                let (a, b) = adopt_signedness(a, b);
                let w = a.w.unwrap_or(0).max(b.w.unwrap_or(0));
                let a = self.fit(a, w)?;
                let b = self.fit(b, w)?;
                let (ta, tb) = (self.txt(&a), self.txt(&b));
                Ok(Ex::expr(format!("({ta} {sym} {tb})"), 1, false, true))
            }
            LogicalAnd | LogicalOr => {
                let a = self.lower(l, Some(1))?;
                let b = self.lower(r, Some(1))?;
                let a = if a.is_flex() { self.fit(a, 1)? } else { a };
                let b = if b.is_flex() { self.fit(b, 1)? } else { b };
                let (ta, tb) = (self.txt(&a), self.txt(&b));
                Ok(Ex::expr(format!("({ta} {sym} {tb})"), 1, false, true))
            }
        }
    }
}

/// A flexible literal meeting a signed operand is a signed literal.
pub(super) fn adopt_signedness(a: Ex, b: Ex) -> (Ex, Ex) {
    match (a.is_flex(), b.is_flex()) {
        (true, false) => (
            Ex {
                signed: b.signed,
                ..a
            },
            b,
        ),
        (false, true) => {
            let s = a.signed;
            (a, Ex { signed: s, ..b })
        }
        _ => (a, b),
    }
}
