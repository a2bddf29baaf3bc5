//! Symbols of a module being lowered: declaration, names, read bits, and
//! the resizing of typed expressions (selects, extension, truncation).

use super::*;
use crate::hdl::ir::{Expr, Stmt};

impl Ctx {
    pub(super) fn err<T>(&self, message: impl Into<String>) -> R<T> {
        Err(HdlError::Emit {
            module: self.module.clone(),
            message: message.into(),
        })
    }

    pub(super) fn add_sym(&mut self, raw: Option<String>, vname: String, sym: Sym) -> usize {
        let i = self.syms.len();
        self.read.push(vec![false; sym.width.max(1)]);
        self.written.push(false);
        self.writes.push(0);
        self.syms.push(Sym { vname, ..sym });
        if let Some(raw) = raw {
            self.by_raw.insert(raw, i);
        }
        i
    }

    pub(super) fn declare(
        &mut self,
        raw: &str,
        width: usize,
        signed: bool,
        kind: SymKind,
        value: Option<BigInt>,
    ) -> usize {
        let vname = self.names.claim(raw);
        self.add_sym(
            Some(raw.to_string()),
            vname.clone(),
            Sym {
                vname,
                width,
                signed,
                kind,
                value,
                lane: None,
                src: None,
                src_text: None,
            },
        )
    }

    pub(super) fn mark_all(&mut self, s: usize) {
        self.read[s].iter_mut().for_each(|b| *b = true);
    }

    pub(super) fn mark_bits(&mut self, s: usize, hi: usize, lo: usize) {
        for b in lo..=hi {
            if let Some(x) = self.read[s].get_mut(b) {
                *x = true;
            }
        }
    }

    /// Bits `hi..=lo` of symbol `i` (a lane's counted from its own bit 0).
    pub(super) fn bits_text(&self, i: usize, hi: usize, lo: usize) -> String {
        let s = &self.syms[i];
        match s.lane {
            Some((b, lsb)) if self.buses[b].array => {
                let bus = &self.buses[b];
                let k = lsb / bus.elem;
                if hi == lo {
                    format!("{}[{k}][{lo}]", bus.name)
                } else {
                    format!("{}[{k}][{hi}:{lo}]", bus.name)
                }
            }
            Some((b, lsb)) => {
                let bus = &self.buses[b].name;
                if hi == lo {
                    format!("{bus}[{}]", lsb + lo)
                } else {
                    format!("{bus}[{} +: {}]", lsb + lo, hi - lo + 1)
                }
            }
            None if hi == lo => format!("{}[{lo}]", s.vname),
            // In a loop, `+:` lets the loop roll (an index may vary there).
            None if !self.loops.is_empty() => format!("{}[{lo} +: {}]", s.vname, hi - lo + 1),
            None => format!("{}[{hi}:{lo}]", s.vname),
        }
    }

    /// `e` as a plain named symbol: a lane or an expression goes through a
    /// temporary (a variable index needs a name to index).
    pub(super) fn named(&mut self, e: Ex) -> R<Ex> {
        match e.sym {
            Some(i) if self.syms[i].lane.is_some() => {
                let e = Ex { sym: None, ..e };
                self.simple(e)
            }
            _ => self.simple(e),
        }
    }

    pub(super) fn sym_ex(&self, i: usize) -> Ex {
        let s = &self.syms[i];
        // A part-select is unsigned: a signed lane reads through $signed
        // (an array element keeps the array's signedness).
        let packed = s.lane.is_some_and(|(b, _)| !self.buses[b].array);
        let text = if packed && s.signed {
            format!("$signed({})", s.vname)
        } else {
            s.vname.clone()
        };
        Ex {
            text,
            w: Some(s.width),
            signed: s.signed,
            konst: None,
            sym: Some(i),
            paren: false,
            own_w: s.width,
        }
    }

    /// The text of an expression used whole (records the read).
    pub(super) fn txt(&mut self, e: &Ex) -> String {
        if let Some(s) = e.sym {
            self.mark_all(s);
        }
        if e.is_flex() {
            let v = e.konst.clone().unwrap_or_default();
            let w = e.own_w.max(v.bits() as usize).max(1);
            return fmt(&v, w, e.signed);
        }
        e.text.clone()
    }

    /// As `txt`, without the outer parentheses where the context delimits it.
    pub(super) fn txt_top(&mut self, e: &Ex) -> String {
        let t = self.txt(e);
        if e.paren {
            t[1..t.len() - 1].to_string()
        } else {
            t
        }
    }

    // ----- names -------------------------------------------------------

    pub(super) fn loop_value(&self, name: &str) -> Option<i64> {
        self.loops
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// rust-hdl's raw reference (`self.v[i-1].q` arrives as `v[i-1]$q`,
    /// `x$next`, `State$Idle`) to a symbol or a loop value.
    pub(super) fn resolve(&mut self, raw: &str) -> R<Ex> {
        let mut name = raw
            .trim_start_matches('.')
            .replace('.', "$")
            .replace("::", "$")
            .replace(' ', "");
        if let Some(n) = name.strip_suffix("$next") {
            name = n.to_string();
        }
        if let Some(v) = self.loop_value(&name) {
            return Ok(Ex::flex(BigInt::from(v), 32));
        }
        let name = self.subst_indices(&name)?;
        match self.by_raw.get(&name) {
            Some(&i) => Ok(self.sym_ex(i)),
            None => self.err(format!(
                "the kernel refers to `{raw}`, which is not a signal, constant or loop index of this block"
            )),
        }
    }

    /// `v[(i*9)+k]$q` -> `v$12$q`: every index, nested or not (rust-hdl
    /// itself only rewrites the first one, which breaks `m[i][j]`).
    pub(super) fn subst_indices(&self, name: &str) -> R<String> {
        let mut out = String::new();
        let mut rest = name;
        while let Some(open) = rest.find('[') {
            out.push_str(&rest[..open]);
            let mut depth = 0;
            let mut close = None;
            for (k, c) in rest[open..].char_indices() {
                match c {
                    '[' => depth += 1,
                    ']' => {
                        depth -= 1;
                        if depth == 0 {
                            close = Some(open + k);
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let Some(close) = close else {
                return self.err(format!("unbalanced index in `{name}`"));
            };
            let inner = self.subst_indices(&rest[open + 1..close])?;
            let v = IndexEval {
                s: inner.as_bytes(),
                p: 0,
                ctx: self,
            }
            .run()
            .map_err(|m| HdlError::Emit {
                module: self.module.clone(),
                message: format!("cannot evaluate the index in `{name}`: {m}"),
            })?;
            if v < 0 {
                return self.err(format!("negative index in `{name}`"));
            }
            out.push('$');
            out.push_str(&v.to_string());
            rest = &rest[close + 1..];
        }
        out.push_str(rest);
        Ok(out)
    }

    // ----- resizing ----------------------------------------------------

    /// A plain symbol holding `e` (a temporary when `e` is an expression).
    pub(super) fn simple(&mut self, e: Ex) -> R<Ex> {
        if e.sym.is_some() {
            return Ok(e);
        }
        let w = match e.w {
            Some(w) => w,
            None => e.own_w.max(1),
        };
        let e = if e.is_flex() {
            Ex::sized(&e.konst.clone().unwrap_or_default(), w, e.signed)
        } else {
            e
        };
        let text = self.txt_top(&e);
        let k = self.temps.len();
        let raw = format!("tmp_{k}");
        let vname = self.names.claim(&raw);
        let t = self.add_sym(
            None,
            vname.clone(),
            Sym {
                vname: vname.clone(),
                width: w,
                signed: e.signed,
                kind: SymKind::Temp,
                value: None,
                lane: None,
                src: None,
                src_text: None,
            },
        );
        self.temps.push(t);
        self.written[t] = true;
        let value = Expr::new(text, w, e.signed);
        self.pre.push(Stmt::assign(t, true, vname, value));
        Ok(self.sym_ex(t))
    }

    /// Bits `hi..=lo` of `e`, unsigned.
    pub(super) fn select(&mut self, e: Ex, hi: usize, lo: usize) -> R<Ex> {
        let w = e.w.unwrap_or(hi + 1);
        if hi >= w || lo > hi {
            return self.err(format!("bit range [{hi}:{lo}] outside a {w}-bit value"));
        }
        let n = hi - lo + 1;
        if let Some(k) = &e.konst {
            let v = wrap(k, w) >> lo;
            return Ok(Ex::sized(&v, n, false));
        }
        if lo == 0 && hi + 1 == w {
            return Ok(self.unsigned_of(e));
        }
        let s = self.simple(e)?;
        let i = s.sym.unwrap_or_default();
        self.mark_bits(i, hi, lo);
        let text = self.bits_text(i, hi, lo);
        Ok(Ex::expr(text, n, false, false))
    }

    pub(super) fn unsigned_of(&mut self, e: Ex) -> Ex {
        if !e.signed {
            return e;
        }
        if e.is_flex() {
            return Ex { signed: false, ..e };
        }
        let w = e.w.unwrap_or(1);
        let t = self.txt_top(&e);
        Ex::expr(format!("$unsigned({t})"), w, false, false)
    }

    /// `e` at exactly `width` bits: zero/sign extension or truncation.
    pub(super) fn fit(&mut self, e: Ex, width: usize) -> R<Ex> {
        let Some(w) = e.w else {
            // A literal takes the width it meets (truncated as rust-hdl's
            // `Bits::from` would truncate it).
            let v = e.konst.clone().unwrap_or_default();
            return Ok(Ex::sized(&v, width, e.signed));
        };
        if w == width {
            return Ok(e);
        }
        if w > width {
            let signed = e.signed;
            let s = self.select(e, width - 1, 0)?;
            if signed {
                return Ok(Ex::expr(format!("$signed({})", s.text), width, true, false));
            }
            return Ok(s);
        }
        let n = width - w;
        if let Some(k) = e.konst.clone() {
            let v = if e.signed && k.bit(w as u64 - 1) {
                k - (BigInt::one() << w)
            } else {
                k
            };
            return Ok(Ex::sized(&v, width, e.signed));
        }
        if !e.signed {
            let t = self.txt(&e);
            return Ok(Ex::expr(
                format!("{{{}, {}}}", fmt(&BigInt::zero(), n, false), t),
                width,
                false,
                false,
            ));
        }
        let s = self.simple(e)?;
        let i = s.sym.unwrap_or_default();
        self.mark_all(i);
        let name = self.syms[i].vname.clone();
        let msb = if w == 1 {
            name.clone()
        } else {
            self.bits_text(i, w - 1, w - 1)
        };
        Ok(Ex::expr(
            format!("$signed({{{{{n}{{{msb}}}}}, {name}}})"),
            width,
            true,
            false,
        ))
    }
}

/// Integer evaluator for the index expressions rust-hdl leaves in names:
/// literals, loop variables, `+ - * / %` and parentheses.
pub(super) struct IndexEval<'a> {
    s: &'a [u8],
    p: usize,
    ctx: &'a Ctx,
}

impl IndexEval<'_> {
    pub(super) fn run(mut self) -> Result<i64, String> {
        let v = self.expr()?;
        if self.p != self.s.len() {
            return Err(format!(
                "unexpected `{}`",
                String::from_utf8_lossy(&self.s[self.p..])
            ));
        }
        Ok(v)
    }
    pub(super) fn peek(&self) -> Option<u8> {
        self.s.get(self.p).copied()
    }
    pub(super) fn expr(&mut self) -> Result<i64, String> {
        let mut v = self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.p += 1;
            let r = self.term()?;
            v = if c == b'+' { v + r } else { v - r };
        }
        Ok(v)
    }
    pub(super) fn term(&mut self) -> Result<i64, String> {
        let mut v = self.factor()?;
        while let Some(c @ (b'*' | b'/' | b'%')) = self.peek() {
            self.p += 1;
            let r = self.factor()?;
            v = match c {
                b'*' => v * r,
                _ if r == 0 => return Err("division by zero".into()),
                b'/' => v / r,
                _ => v % r,
            };
        }
        Ok(v)
    }
    pub(super) fn factor(&mut self) -> Result<i64, String> {
        match self.peek() {
            Some(b'(') => {
                self.p += 1;
                let v = self.expr()?;
                if self.peek() != Some(b')') {
                    return Err("missing `)`".into());
                }
                self.p += 1;
                Ok(v)
            }
            Some(b'-') => {
                self.p += 1;
                Ok(-self.factor()?)
            }
            Some(c) if c.is_ascii_digit() => {
                let start = self.p;
                while self
                    .peek()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_')
                {
                    self.p += 1;
                }
                let t = String::from_utf8_lossy(&self.s[start..self.p]).to_string();
                literal::parse_rust_int(&t)
                    .and_then(|v| v.to_i64())
                    .ok_or_else(|| format!("bad number `{t}`"))
            }
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                let start = self.p;
                while self
                    .peek()
                    .is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_')
                {
                    self.p += 1;
                }
                let t = String::from_utf8_lossy(&self.s[start..self.p]).to_string();
                self.ctx.loop_value(&t).ok_or_else(|| {
                    format!(
                        "`{t}` is not a loop variable (only loop variables and literals can index)"
                    )
                })
            }
            _ => Err("expected a number, a loop variable or `(`".into()),
        }
    }
}
