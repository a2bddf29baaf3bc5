//! Renders one block instance as a Verilog module body.
//!
//! Every expression is typed (width, signedness) from the module's symbol
//! table, so the printer can
//! - size every literal at the width of the operand it meets,
//! - parenthesise every binary expression (rust-hdl prints `a & b == c`),
//! - zero- or sign-extend and truncate explicitly (no `& 16'hffff` masks,
//!   no context-dependent `$signed`),
//! - part-select an expression through a temporary register,
//! - size bit indices exactly (`clog2(width)` bits, as Verilator wants),
//! - track which bits are read, so unread bits are collected in one
//!   `unused_ok` net instead of a lint waiver.
//!
//! Child module names are left as placeholders (`\x01<index>\x02`) so that
//! structurally identical blocks give identical text and can be deduplicated.

use std::collections::{BTreeMap, BTreeSet};

use num_bigint::BigInt;
use num_traits::{One, ToPrimitive, Zero};
use rust_hdl::core::ast::{
    Verilog, VerilogBlock, VerilogBlockOrConditional, VerilogConditional, VerilogExpression,
    VerilogMatch, VerilogOp, VerilogOpUnary, VerilogStatement,
};
use rust_hdl::core::atom::AtomKind;

use super::collect::RawNode;
use super::error::HdlError;
use super::lanes;
use super::literal::{self, fits, fmt, wrap};
use super::names::NameSet;
use super::{PortDir, PORT_PLACEHOLDER_END, PORT_PLACEHOLDER_START};

/// A port of a rendered module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct PortInfo {
    pub raw: String,
    pub vname: String,
    pub dir: PortDir,
    pub width: usize,
    pub signed: bool,
    /// The packed bus this port is an element of (`wd` for `wd$3`).
    pub bus: Option<String>,
    /// The element's lowest bit in that bus.
    pub lsb: usize,
}

/// A rendered module, without its name.
#[derive(Clone, Debug)]
pub(crate) struct Built {
    pub ports: Vec<PortInfo>,
    /// Everything after `module <name>`, child module names as placeholders.
    pub body: String,
    /// `Some` when the block is a bare register (`q <= d` on `clock`): its
    /// parent writes it in place and no module is emitted for it.
    pub register: Option<BareRegister>,
    /// The function a custom block names itself by ([`super::named`]).
    pub function: Option<String>,
}

/// A block whose whole body is `always @(posedge clock) q <= d;` (the
/// project's `Reg`, rust-hdl's `DFF`), possibly with an `initial` value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct BareRegister {
    /// The power-up value literal of a `DFF` (`1'h0`), none for a `Reg`.
    pub init: Option<String>,
}

/// Recognises a bare register: ports `clock`, `d`, `q` (same type) and custom
/// text that only copies `d` to `q` on the clock edge.
fn bare_register(node: &RawNode) -> Option<BareRegister> {
    let Verilog::Custom(code) = &node.code else {
        return None;
    };
    if !node.children.is_empty() {
        return None;
    }
    let ports: Vec<_> = node
        .atoms
        .iter()
        .filter(|a| a.kind.is_parameter())
        .collect();
    let find = |n: &str| ports.iter().find(|a| a.name == n);
    let (clock, d, q) = (find("clock")?, find("d")?, find("q")?);
    if ports.len() != 3
        || !clock.clock
        || clock.kind != AtomKind::InputParameter
        || d.kind != AtomKind::InputParameter
        || q.kind != AtomKind::OutputParameter
        || d.width != q.width
        || d.signed != q.signed
    {
        return None;
    }
    let flat: String = code.chars().filter(|c| !c.is_whitespace()).collect();
    let edge = "always@(posedgeclock)beginq<=d;end";
    if flat == edge {
        return Some(BareRegister { init: None });
    }
    let init = flat
        .strip_suffix(edge)?
        .strip_prefix("initialbeginq=")?
        .strip_suffix(";end")?;
    let literal = init
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '\'' || c == '_');
    (literal && !init.is_empty()).then(|| BareRegister {
        init: Some(init.to_string()),
    })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SymKind {
    Input,
    Output,
    InOut,
    Const,
    Local,
    ChildIn,
    ChildOut,
    ChildInOut,
    Enum,
    Temp,
}

#[derive(Clone, Debug)]
struct Sym {
    /// The name, or for a lane the bits of its bus (`col_en[3]`,
    /// `in_cost[24 +: 8]`): what it is assigned through.
    vname: String,
    width: usize,
    signed: bool,
    kind: SymKind,
    value: Option<BigInt>,
    /// An element of a packed bus (or array): the bus and its lowest bit
    /// there (element k of an array of W-bit elements: k * W).
    lane: Option<(usize, usize)>,
    /// A sub-block input lane the kernel only copies from this symbol: the
    /// sub-block connects to it ([`forward_copied_lanes`]).
    src: Option<usize>,
    /// A single sub-block's input the kernel only copies from this value (a
    /// signal, bits of one, or a literal): the port connects to it
    /// ([`forward_copied_inputs`]), and the symbol is not declared.
    src_text: Option<String>,
}

/// Elements of one type gathered in a packed bus ([`lanes`]).
#[derive(Clone, Debug)]
struct Bus {
    name: String,
    /// Element width; the bus is `members.len() * elem` bits.
    elem: usize,
    /// Element symbols, lowest bits first.
    members: Vec<usize>,
    /// Its declaration keyword: `reg` or `wire` (ports: the direction).
    decl: &'static str,
    /// An unpacked array (`reg [23:0] tap [0:5]`, element k is `tap[k]`)
    /// instead of a packed bus: locals and in-place registers, which no
    /// port connects. Verilator keeps each element a machine word then;
    /// a packed bus of 24-bit lanes made it shift and mask across words
    /// (the column taps took 1.4x the instructions of one signal per lane).
    array: bool,
    /// Sub-block inputs the kernel only copies from one signal: the
    /// sub-blocks connect to that signal, and the bus is not written.
    source: Option<BusSource>,
}

#[derive(Clone, Debug)]
enum BusSource {
    /// `bus = {N{x}};`: every element is `x`.
    Broadcast(String),
    /// Every element is a copy of one signal or lane (`Sym::src`).
    Lanes,
}

/// A typed, rendered expression.
#[derive(Clone, Debug)]
struct Ex {
    text: String,
    /// `None`: a literal that takes the width of whatever it meets.
    w: Option<usize>,
    signed: bool,
    /// The value, when known at generation time (flexible or sized literal).
    konst: Option<BigInt>,
    /// A plain reference to this symbol (can be bit-selected directly). Its
    /// read is recorded when the text is used, so a later part-select can
    /// record only the bits it takes.
    sym: Option<usize>,
    /// Text is a parenthesised binary/unary expression.
    paren: bool,
    /// Width of a flexible literal as rust-hdl typed it (fallback only).
    own_w: usize,
}

impl Ex {
    fn flex(v: BigInt, own_w: usize) -> Ex {
        Ex {
            text: String::new(),
            w: None,
            signed: false,
            konst: Some(v),
            sym: None,
            paren: false,
            own_w,
        }
    }
    fn sized(v: &BigInt, w: usize, signed: bool) -> Ex {
        let u = wrap(v, w);
        Ex {
            text: fmt(&u, w, signed),
            w: Some(w),
            signed,
            konst: Some(u),
            sym: None,
            paren: false,
            own_w: w,
        }
    }
    fn expr(text: String, w: usize, signed: bool, paren: bool) -> Ex {
        Ex {
            text,
            w: Some(w),
            signed,
            konst: None,
            sym: None,
            paren,
            own_w: w,
        }
    }
    fn is_flex(&self) -> bool {
        self.w.is_none()
    }
}

/// Bits needed to index `w` positions (at least 1).
fn index_bits(w: usize) -> usize {
    let mut b = 1;
    while (1usize << b) < w {
        b += 1;
    }
    b
}

/// Lines of code with an indent level each.
#[derive(Default)]
struct Lines {
    v: Vec<(usize, String)>,
    level: usize,
}

impl Lines {
    fn at(level: usize) -> Lines {
        Lines { v: vec![], level }
    }
    fn line(&mut self, s: impl Into<String>) {
        self.v.push((self.level, s.into()));
    }
    fn render(&self, out: &mut String) {
        for (lvl, s) in &self.v {
            for _ in 0..*lvl {
                out.push_str("    ");
            }
            out.push_str(s);
            out.push('\n');
        }
    }
}

struct Ctx {
    module: String,
    syms: Vec<Sym>,
    by_raw: BTreeMap<String, usize>,
    names: NameSet,
    loops: Vec<(String, i64)>,
    pre: Vec<String>,
    read: Vec<Vec<bool>>,
    written: Vec<bool>,
    /// Assignments to each symbol (a copy forwards only a lane written once).
    writes: Vec<u32>,
    temps: Vec<usize>,
    buses: Vec<Bus>,
}

type R<T> = Result<T, HdlError>;

impl Ctx {
    fn err<T>(&self, message: impl Into<String>) -> R<T> {
        Err(HdlError::Emit {
            module: self.module.clone(),
            message: message.into(),
        })
    }

    fn add_sym(&mut self, raw: Option<String>, vname: String, sym: Sym) -> usize {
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

    fn declare(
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

    fn mark_all(&mut self, s: usize) {
        self.read[s].iter_mut().for_each(|b| *b = true);
    }

    fn mark_bits(&mut self, s: usize, hi: usize, lo: usize) {
        for b in lo..=hi {
            if let Some(x) = self.read[s].get_mut(b) {
                *x = true;
            }
        }
    }

    /// Bits `hi..=lo` of symbol `i` (a lane's counted from its own bit 0).
    fn bits_text(&self, i: usize, hi: usize, lo: usize) -> String {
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
    fn named(&mut self, e: Ex) -> R<Ex> {
        match e.sym {
            Some(i) if self.syms[i].lane.is_some() => {
                let e = Ex { sym: None, ..e };
                self.simple(e)
            }
            _ => self.simple(e),
        }
    }

    fn sym_ex(&self, i: usize) -> Ex {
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
    fn txt(&mut self, e: &Ex) -> String {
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
    fn txt_top(&mut self, e: &Ex) -> String {
        let t = self.txt(e);
        if e.paren {
            t[1..t.len() - 1].to_string()
        } else {
            t
        }
    }

    // ----- names -------------------------------------------------------

    fn loop_value(&self, name: &str) -> Option<i64> {
        self.loops
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// rust-hdl's raw reference (`self.v[i-1].q` arrives as `v[i-1]$q`,
    /// `x$next`, `State$Idle`) to a symbol or a loop value.
    fn resolve(&mut self, raw: &str) -> R<Ex> {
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
    fn subst_indices(&self, name: &str) -> R<String> {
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
    fn simple(&mut self, e: Ex) -> R<Ex> {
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
        self.pre.push(format!("{vname} = {text};"));
        Ok(self.sym_ex(t))
    }

    /// Bits `hi..=lo` of `e`, unsigned.
    fn select(&mut self, e: Ex, hi: usize, lo: usize) -> R<Ex> {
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

    fn unsigned_of(&mut self, e: Ex) -> Ex {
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
    fn fit(&mut self, e: Ex, width: usize) -> R<Ex> {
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

    // ----- expressions -------------------------------------------------

    fn lower(&mut self, e: &VerilogExpression, want: Option<usize>) -> R<Ex> {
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

    fn unary(&mut self, op: &VerilogOpUnary, x: &VerilogExpression, want: Option<usize>) -> R<Ex> {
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

    fn binary(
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

    // ----- statements --------------------------------------------------

    fn flush_pre(&mut self, out: &mut Lines) {
        for p in std::mem::take(&mut self.pre) {
            out.line(p);
        }
    }

    fn lvalue(&mut self, e: &VerilogExpression) -> R<usize> {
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

    fn block(&mut self, b: &VerilogBlock, out: &mut Lines) -> R<()> {
        for s in b {
            self.stmt(s, out)?;
        }
        Ok(())
    }

    fn stmt(&mut self, s: &VerilogStatement, out: &mut Lines) -> R<()> {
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

    fn if_chain(&mut self, c: &VerilogConditional, out: &mut Lines) -> R<()> {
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

    fn case(&mut self, m: &VerilogMatch, out: &mut Lines) -> R<()> {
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

/// A flexible literal meeting a signed operand is a signed literal.
fn adopt_signedness(a: Ex, b: Ex) -> (Ex, Ex) {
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

/// Integer evaluator for the index expressions rust-hdl leaves in names:
/// literals, loop variables, `+ - * / %` and parentheses.
struct IndexEval<'a> {
    s: &'a [u8],
    p: usize,
    ctx: &'a Ctx,
}

impl IndexEval<'_> {
    fn run(mut self) -> Result<i64, String> {
        let v = self.expr()?;
        if self.p != self.s.len() {
            return Err(format!(
                "unexpected `{}`",
                String::from_utf8_lossy(&self.s[self.p..])
            ));
        }
        Ok(v)
    }
    fn peek(&self) -> Option<u8> {
        self.s.get(self.p).copied()
    }
    fn expr(&mut self) -> Result<i64, String> {
        let mut v = self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.p += 1;
            let r = self.term()?;
            v = if c == b'+' { v + r } else { v - r };
        }
        Ok(v)
    }
    fn term(&mut self) -> Result<i64, String> {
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
    fn factor(&mut self) -> Result<i64, String> {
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

/// A child's clock that the kernel only copies from the module's clock
/// (`x_clock = clock;`, rust-hdl's `x.clock.next = clock.val()`) is connected
/// to `clock` itself: no copy through `always @(*)`, so simulators see one
/// clock, not one derived clock per register.
/// Indentation level of the kernel's top-level statements (`Lines::at`).
const KERNEL_TOP: usize = 2;

fn connect_clocks_directly(
    ctx: &Ctx,
    node: &RawNode,
    always: &mut Lines,
    stubs: &mut [Vec<(String, Vec<usize>)>],
) {
    let clocks: Vec<usize> = node
        .atoms
        .iter()
        .filter(|a| a.clock && a.kind == AtomKind::InputParameter)
        .filter_map(|a| ctx.by_raw.get(&a.name).copied())
        .filter(|&i| ctx.syms[i].kind == SymKind::Input && ctx.syms[i].width == 1)
        .collect();
    for clock in clocks {
        connect_clock(ctx, clock, always, stubs);
    }
}

/// How often each identifier occurs in a kernel.
fn word_counts(always: &Lines) -> BTreeMap<String, usize> {
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for (_, line) in &always.v {
        for word in line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if !word.is_empty() {
                *count.entry(word.to_string()).or_default() += 1;
            }
        }
    }
    count
}

fn connect_clock(
    ctx: &Ctx,
    clock: usize,
    always: &mut Lines,
    stubs: &mut [Vec<(String, Vec<usize>)>],
) {
    let src = ctx.syms[clock].vname.clone();
    // How often each identifier occurs in the kernel: a copy qualifies only
    // if its target occurs nowhere else.
    let count = word_counts(always);
    let mut direct = BTreeSet::new();
    for conns in stubs.iter() {
        for (_, v) in conns {
            let [i] = v[..] else {
                continue;
            };
            let sym = &ctx.syms[i];
            if sym.kind != SymKind::ChildIn || sym.width != 1 || sym.signed || sym.lane.is_some() {
                continue;
            }
            let copy = format!("{} = {src};", sym.vname);
            let at_top = always
                .v
                .iter()
                .any(|(lvl, l)| *lvl == KERNEL_TOP && *l == copy);
            if at_top && count.get(sym.vname.as_str()) == Some(&1) {
                direct.insert(i);
            }
        }
    }
    if direct.is_empty() {
        return;
    }
    let copies: BTreeSet<String> = direct
        .iter()
        .map(|&i| format!("{} = {src};", ctx.syms[i].vname))
        .collect();
    always
        .v
        .retain(|(lvl, l)| !(*lvl == KERNEL_TOP && copies.contains(l)));
    for conns in stubs.iter_mut() {
        for (_, v) in conns.iter_mut() {
            for i in v.iter_mut() {
                if direct.contains(i) {
                    *i = clock;
                }
            }
        }
    }
}

/// How a block's own `Vec` ports are written.
#[derive(Clone, Copy, PartialEq, Eq)]
enum OwnPorts {
    /// One port per element (the top's ports, plain custom text).
    PerElement,
    /// A bus where there are two elements or more.
    Buses,
    /// Always a bus, even of one element (custom text that asks for it).
    AlwaysBuses,
}

/// Whether an output port of this name is a wire (else `output reg`).
type WireOut<'a> = dyn Fn(&str) -> bool + 'a;

/// Gathers lanes into packed buses ([`lanes`]): locals, sub-block ports and,
/// below the top and outside custom text, the block's own ports. A lane's
/// symbol then names its bits of the bus. The style: how the own ports are
/// written, which outputs are wires (a wrapper's, or those custom text
/// drives with `assign`), and whether unconnected lanes become arrays (not
/// in custom text, which declares its own).
fn gather_buses(
    ctx: &mut Ctx,
    ports: &mut [PortInfo],
    registers: &BTreeSet<usize>,
    clock_stubs: &BTreeSet<usize>,
    (own, wire_out, arrays): (OwnPorts, &WireOut, bool),
) {
    let mut cands = vec![];
    for (raw, &i) in &ctx.by_raw {
        let sym = &ctx.syms[i];
        let decl = match sym.kind {
            SymKind::Input if own != OwnPorts::PerElement => "input wire",
            SymKind::Output if own != OwnPorts::PerElement => "output",
            SymKind::Local | SymKind::ChildIn => "reg",
            SymKind::ChildOut if registers.contains(&i) => "reg",
            SymKind::ChildOut => "wire",
            // A kernel's constant vectors (custom text names its own).
            SymKind::Const if arrays => "localparam",
            _ => continue,
        };
        if clock_stubs.contains(&i) {
            continue;
        }
        let class = format!("{decl}/{}/{}", sym.width, sym.signed);
        let port = matches!(sym.kind, SymKind::Input | SymKind::Output);
        cands.push((i, raw.clone(), class, own == OwnPorts::AlwaysBuses && port));
    }
    for g in lanes::grids(&cands) {
        if follows_index(ctx, &g) {
            continue;
        }
        let b = ctx.buses.len();
        let name = ctx.names.claim(&lanes::bus_raw(&g.pattern));
        let elem = ctx.syms[g.members[0]].width;
        let decl = match ctx.syms[g.members[0]].kind {
            SymKind::Input => "input wire",
            SymKind::Output if wire_out(&name) => "output wire",
            SymKind::Output => "output reg",
            SymKind::ChildOut if !registers.contains(&g.members[0]) => "wire",
            SymKind::Const => "localparam",
            _ => "reg",
        };
        // Multi-bit lanes that no port connects are an array.
        let array = arrays
            && elem > 1
            && g.members.iter().all(|i| match ctx.syms[*i].kind {
                SymKind::Local => true,
                SymKind::ChildOut | SymKind::ChildIn => registers.contains(i),
                _ => false,
            });
        for (k, &i) in g.members.iter().enumerate() {
            let lsb = k * elem;
            let s = &mut ctx.syms[i];
            s.lane = Some((b, lsb));
            s.vname = if array {
                format!("{name}[{k}]")
            } else if elem == 1 {
                format!("{name}[{lsb}]")
            } else {
                format!("{name}[{lsb} +: {elem}]")
            };
        }
        ctx.buses.push(Bus {
            name,
            elem,
            members: g.members,
            decl,
            array,
            source: None,
        });
    }
    for p in ports.iter_mut() {
        let Some(&i) = ctx.by_raw.get(&p.raw) else {
            continue;
        };
        if let Some((b, lsb)) = ctx.syms[i].lane {
            p.vname = ctx.syms[i].vname.clone();
            p.bus = Some(ctx.buses[b].name.clone());
            p.lsb = lsb;
        }
    }
}

/// Whether `g` is a vector of unsigned constants whose element `k` is
/// `k + c` or `c - k` (`slot_id`: 0, 1, 2, ...). Such a vector stays one
/// localparam per element, and a loop over it writes the element from its
/// index ([`lanes::reroll`]); any other constant vector is one packed
/// localparam ([`packed_localparam`]).
fn follows_index(ctx: &Ctx, g: &lanes::Grid) -> bool {
    let syms: Vec<&Sym> = g.members.iter().map(|&i| &ctx.syms[i]).collect();
    if g.pattern.matches('#').count() != 1 || syms.iter().any(|s| s.kind != SymKind::Const) {
        return false;
    }
    let pairs: Option<Vec<(i128, i128)>> = syms
        .iter()
        .enumerate()
        .map(|(k, s)| match (&s.value, s.signed) {
            (Some(v), false) => Some((k as i128, v.to_i128()?)),
            _ => None,
        })
        .collect();
    pairs.is_some_and(|p| lanes::follows_index(&p).is_some())
}

/// The declaration of a packed constant vector, lane k at `[k * W +: W]`:
/// `localparam [127:0] ni_bits = {16'd0, ..., 16'hffff};`, the lanes filled
/// into lines of up to 100 columns where that is longer.
fn packed_localparam(ctx: &Ctx, b: usize) -> String {
    let bus = &ctx.buses[b];
    let head = format!(
        "{} = ",
        decl("localparam", false, bus.members.len() * bus.elem, &bus.name)
    );
    let lanes: Vec<String> = bus
        .members
        .iter()
        .rev()
        .map(|&m| {
            let v = ctx.syms[m].value.clone().unwrap_or_default();
            fmt(&wrap(&v, bus.elem), bus.elem, false)
        })
        .collect();
    let one = format!("{head}{{{}}};", lanes.join(", "));
    if one.len() + 4 <= 100 {
        return one;
    }
    let mut text = format!("{head}{{");
    let mut line = String::new();
    for (k, lane) in lanes.iter().enumerate() {
        let piece = if k + 1 < lanes.len() {
            format!("{lane},")
        } else {
            lane.clone()
        };
        if !line.is_empty() && 8 + line.len() + 1 + piece.len() > 100 {
            text.push_str(&format!("\n        {line}"));
            line.clear();
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&piece);
    }
    text.push_str(&format!("\n        {line}\n    }};"));
    text
}

/// How an instance is written: as the first of a generate loop over a
/// `Vec` of sub-blocks, or not at all (a later element of such a loop).
#[derive(Clone, Debug)]
enum Looped {
    First {
        count: usize,
        /// The field's name (`col` for `col[0..33]`).
        base: String,
        ports: Vec<LoopPort>,
    },
    Skip,
}

/// A port connection inside a generate loop.
#[derive(Clone, Debug)]
enum LoopPort {
    /// The same signal for every element (the clock).
    Same(String),
    /// Element `i`'s bits `[i * stride + base +: width]` of a bus.
    Lane {
        bus: String,
        stride: usize,
        base: usize,
        width: usize,
    },
    /// A concatenation of such pieces, lowest first.
    Concat(Vec<LoopPort>),
}

impl LoopPort {
    fn text(&self, var: &str) -> String {
        match self {
            LoopPort::Same(t) => t.clone(),
            LoopPort::Concat(parts) => concat(parts.iter().map(|p| p.text(var)).collect()),
            LoopPort::Lane {
                bus,
                stride,
                base,
                width,
            } => {
                let idx = match (stride, base) {
                    (1, 0) => var.to_string(),
                    (s, 0) => format!("{var} * {s}"),
                    (1, b) => format!("{var} + {b}"),
                    (s, b) => format!("{var} * {s} + {b}"),
                };
                if *width == 1 {
                    format!("{bus}[{idx}]")
                } else {
                    format!("{bus}[{idx} +: {width}]")
                }
            }
        }
    }
}

/// Per child: whether it is written in a generate loop. A `Vec` of
/// sub-blocks loops when its elements share one module and every port
/// connects either one signal for all or lanes at a constant stride.
fn instance_loops(
    ctx: &Ctx,
    nodes: &[RawNode],
    node: &RawNode,
    rep: &[usize],
    stubs: &[Vec<(String, Vec<usize>)>],
    in_place: &BTreeSet<usize>,
) -> Vec<Option<Looped>> {
    let mut out = vec![None; node.children.len()];
    let mut fields: BTreeMap<String, Vec<(usize, usize)>> = BTreeMap::new();
    for (k, &c) in node.children.iter().enumerate() {
        if in_place.contains(&k) {
            continue;
        }
        if let Some((pat, idx)) = lanes::pattern(nodes[c].inst_name()) {
            if let [i] = idx[..] {
                fields.entry(pat).or_default().push((i, k));
            }
        }
    }
    'field: for (pat, mut v) in fields {
        v.sort_unstable();
        let ks: Vec<usize> = v.iter().map(|&(_, k)| k).collect();
        if ks.len() < 2 || v.iter().enumerate().any(|(n, &(i, _))| i != n) {
            continue;
        }
        let r0 = rep[node.children[ks[0]]];
        let n_ports = stubs[ks[0]].len();
        if ks
            .iter()
            .any(|&k| rep[node.children[k]] != r0 || stubs[k].len() != n_ports)
        {
            continue;
        }
        let mut ports = vec![];
        for (j, _) in stubs[ks[0]].iter().enumerate() {
            let texts: Vec<String> = ks
                .iter()
                .map(|&k| connection(ctx, &stubs[k][j].1))
                .collect();
            if texts.iter().all(|t| *t == texts[0]) {
                ports.push(LoopPort::Same(texts[0].clone()));
                continue;
            }
            // Piece by piece: one text for all elements, or bits of one
            // bus at a constant stride.
            let per: Vec<Vec<Run>> = ks.iter().map(|&k| runs(ctx, &stubs[k][j].1)).collect();
            if per.iter().any(|r| r.len() != per[0].len()) {
                continue 'field;
            }
            let mut pieces = vec![];
            for p in 0..per[0].len() {
                let col: Vec<&Run> = per.iter().map(|r| &r[p]).collect();
                if col.iter().all(|r| *r == col[0]) {
                    pieces.push(LoopPort::Same(col[0].text()));
                    continue;
                }
                let lanes: Option<Vec<(&String, usize, usize)>> = col
                    .iter()
                    .map(|r| match r {
                        Run::Lane {
                            bus, lsb, width, ..
                        } => Some((bus, *lsb, *width)),
                        _ => None,
                    })
                    .collect();
                let Some(lanes) = lanes else {
                    continue 'field;
                };
                let (bus, base, width) = lanes[0];
                let stride = lanes[1].1.wrapping_sub(base);
                let affine = lanes.iter().enumerate().all(|(n, &(b, lsb, w))| {
                    b == bus && w == width && lsb == base.wrapping_add(n.wrapping_mul(stride))
                });
                if !affine || stride == 0 || stride > lanes[1].1 {
                    continue 'field;
                }
                pieces.push(LoopPort::Lane {
                    bus: bus.clone(),
                    stride,
                    base,
                    width,
                });
            }
            ports.push(if pieces.len() == 1 {
                pieces.remove(0)
            } else {
                LoopPort::Concat(pieces)
            });
        }
        let base = lanes::bus_raw(&pat);
        out[ks[0]] = Some(Looped::First {
            count: ks.len(),
            base,
            ports,
        });
        for &k in &ks[1..] {
            out[k] = Some(Looped::Skip);
        }
    }
    out
}

/// A piece of a port connection, lowest bits first in a list: bits of a
/// bus, one value repeated, or another signal.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Run {
    Lane {
        bus: String,
        lsb: usize,
        width: usize,
        /// The bus's width (a run of all of it is the bus's name).
        full: usize,
    },
    Broadcast(String, usize),
    Text(String),
}

impl Run {
    fn text(&self) -> String {
        match self {
            Run::Lane {
                bus,
                lsb,
                width,
                full,
            } => {
                if *lsb == 0 && width == full {
                    bus.clone()
                } else if *width == 1 {
                    format!("{bus}[{lsb}]")
                } else {
                    format!("{bus}[{lsb} +: {width}]")
                }
            }
            Run::Broadcast(x, 1) => x.clone(),
            Run::Broadcast(x, n) => format!("{{{n}{{{x}}}}}"),
            Run::Text(t) => t.clone(),
        }
    }
}

/// The pieces a child's port connects to, lowest first: a forwarded lane
/// (`Sym::src`) reads its source, and neighbouring bits of one bus merge.
fn runs(ctx: &Ctx, syms: &[usize]) -> Vec<Run> {
    let mut out: Vec<Run> = vec![];
    for &i in syms {
        let i = ctx.syms[i].src.unwrap_or(i);
        let sym = &ctx.syms[i];
        let run = match (&sym.src_text, sym.lane) {
            (Some(value), _) => Run::Text(value.clone()),
            (None, Some((b, lsb))) if !ctx.buses[b].array => {
                let bus = &ctx.buses[b];
                let full = bus.elem * bus.members.len();
                match &bus.source {
                    Some(BusSource::Broadcast(x)) => Run::Broadcast(x.clone(), 1),
                    _ => Run::Lane {
                        bus: bus.name.clone(),
                        lsb,
                        width: bus.elem,
                        full,
                    },
                }
            }
            _ => Run::Text(sym.vname.clone()),
        };
        match (out.last_mut(), &run) {
            (
                Some(Run::Lane {
                    bus, lsb, width, ..
                }),
                Run::Lane {
                    bus: b2,
                    lsb: l2,
                    width: w2,
                    ..
                },
            ) if bus == b2 && *lsb + *width == *l2 => *width += w2,
            (Some(Run::Broadcast(x, n)), Run::Broadcast(x2, _)) if x == x2 => *n += 1,
            _ => out.push(run),
        }
    }
    out
}

/// The text a child's port connects to: one piece, or a concatenation of
/// them (highest first).
fn connection(ctx: &Ctx, syms: &[usize]) -> String {
    concat(runs(ctx, syms).iter().map(Run::text).collect())
}

/// A long concatenation one piece a line, indented by `indent` spaces (the
/// closing brace four less), so that a port map stays readable.
fn wrap_concat(text: &str, indent: usize) -> String {
    let Some(inner) = text.strip_prefix('{').and_then(|t| t.strip_suffix('}')) else {
        return text.to_string();
    };
    if text.len() + indent <= 100 {
        return text.to_string();
    }
    let (mut parts, mut depth, mut start) = (vec![], 0i32, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' | '(' | '[' => depth += 1,
            '}' | ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(inner[start..k].trim());
                start = k + 1;
            }
            _ => {}
        }
    }
    parts.push(inner[start..].trim());
    if depth != 0 || parts.len() < 2 {
        return text.to_string();
    }
    let pad = " ".repeat(indent);
    format!(
        "{{\n{pad}{}\n{}}}",
        parts.join(&format!(",\n{pad}")),
        " ".repeat(indent - 4)
    )
}

/// `{a, b}` of pieces given lowest first; one piece as it is.
fn concat(mut parts: Vec<String>) -> String {
    if parts.len() == 1 {
        return parts.remove(0);
    }
    parts.reverse();
    format!("{{{}}}", parts.join(", "))
}

/// `$signed(x)` or `$unsigned(x)` -> `x`: a port connection copies bits, so
/// a cast means nothing there (and yosys 0.23 asserts on one).
fn strip_cast(t: &str) -> Option<&str> {
    ["$signed(", "$unsigned("]
        .iter()
        .find_map(|c| t.strip_prefix(c).and_then(|r| r.strip_suffix(')')))
}

/// `(x)` -> `x` where the outer parentheses enclose the whole text.
fn strip_parens(t: &str) -> &str {
    let Some(inner) = t.strip_prefix('(').and_then(|r| r.strip_suffix(')')) else {
        return t;
    };
    let mut depth = 0i32;
    for c in inner.chars() {
        depth += match c {
            '(' => 1,
            ')' => -1,
            _ => 0,
        };
        if depth < 0 {
            return t;
        }
    }
    inner
}

/// Finds the sub-block input buses whose every lane the kernel assigns once,
/// unconditionally, from one input or sub-block output of the same width
/// (`col2_ram_wd[k][l] = col2_write[l]`, the transposed
/// `col2_rows[l][k] = col2_ram_rd[k][l]`): the sub-blocks connect to those
/// bits (slices, or a concatenation of them) and the copies go. Runs on the
/// lowered lines before loops roll, where each lane's copy is one line.
/// Verilator copies a bus into slices of another every cycle: at core-64
/// these copies were 5.6 % of the simulation's instructions.
fn forward_copied_lanes(
    ctx: &mut Ctx,
    always: &mut Lines,
    registers: &BTreeSet<usize>,
    loops: &dyn Fn(&Ctx) -> usize,
) {
    // Values no statement of the kernel writes, by the text that reads them.
    let mut stable: BTreeMap<String, usize> = BTreeMap::new();
    for (j, sym) in ctx.syms.iter().enumerate() {
        let packed = sym.lane.is_none_or(|(b, _)| !ctx.buses[b].array);
        if matches!(sym.kind, SymKind::Input | SymKind::ChildOut) && packed && sym.value.is_none() {
            stable.insert(ctx.sym_ex(j).text, j);
        }
    }
    // `x = y;` at the kernel's top level (unconditional), by target.
    let mut copies: BTreeMap<&str, (usize, &str)> = BTreeMap::new();
    for (k, (lvl, line)) in always.v.iter().enumerate() {
        if *lvl != KERNEL_TOP {
            continue;
        }
        if let Some((x, y)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) {
            copies.insert(x, (k, y));
        }
    }
    let mut forwarded = vec![];
    for (b, bus) in ctx.buses.iter().enumerate() {
        if bus.array || bus.source.is_some() {
            continue;
        }
        let mut srcs = vec![];
        for &i in &bus.members {
            let sym = &ctx.syms[i];
            if sym.kind != SymKind::ChildIn || registers.contains(&i) || ctx.writes[i] != 1 {
                break;
            }
            let Some(&(k, y)) = copies.get(sym.vname.as_str()) else {
                break;
            };
            match stable.get(y) {
                Some(&j) if ctx.syms[j].width == sym.width => srcs.push((i, j, k)),
                _ => break,
            }
        }
        if srcs.len() == bus.members.len() {
            forwarded.push((b, srcs));
        }
    }
    // A forwarding that would break a generate loop into instances (a chain
    // whose first element reads the input) is not taken.
    let mut gone = BTreeSet::new();
    let before = loops(ctx);
    for (b, srcs) in forwarded {
        for &(i, j, _) in &srcs {
            ctx.syms[i].src = Some(j);
        }
        ctx.buses[b].source = Some(BusSource::Lanes);
        if loops(ctx) < before {
            for &(i, _, _) in &srcs {
                ctx.syms[i].src = None;
            }
            ctx.buses[b].source = None;
        } else {
            gone.extend(srcs.iter().map(|&(_, _, k)| k));
        }
    }
    remove_lines(always, &gone);
}

/// Finds the inputs of single sub-blocks that the kernel sets once, at its
/// top level, to a value that no later statement changes: a signal of the
/// same width, bits of one, or a literal (`col_g_en = en_a;`,
/// `col_g_p_last = history_b_rd[1024 +: 32];`, `col_g_hi = 1'b0;`). The
/// port connects to the value (`.en(en_a)`), as one would write it, and
/// the copy and its declaration go. (A row of sub-blocks is
/// [`forward_copied_lanes`]; their ports are buses.)
fn forward_copied_inputs(ctx: &mut Ctx, always: &mut Lines, registers: &BTreeSet<usize>) {
    // Symbols by the text that reads them, and their widths.
    let mut by_text: BTreeMap<String, usize> = BTreeMap::new();
    for j in 0..ctx.syms.len() {
        let sym = &ctx.syms[j];
        // (An in-place register's q is a sub-block output here.)
        let readable = matches!(
            sym.kind,
            SymKind::Input | SymKind::ChildOut | SymKind::Const | SymKind::Local
        );
        if readable {
            by_text.insert(ctx.sym_ex(j).text, j);
        }
    }
    // The single sub-blocks' inputs, by name.
    let inputs: BTreeMap<&str, usize> = (0..ctx.syms.len())
        .filter(|&i| ctx.syms[i].kind == SymKind::ChildIn && ctx.syms[i].lane.is_none())
        .map(|i| (ctx.syms[i].vname.as_str(), i))
        .collect();
    // A copy qualifies only if its target occurs nowhere else.
    let count = word_counts(always);
    let mut found = vec![];
    let mut gone = BTreeSet::new();
    for (k, (lvl, line)) in always.v.iter().enumerate() {
        if *lvl != KERNEL_TOP {
            continue;
        }
        let Some((x, y)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
            continue;
        };
        let Some(&i) = inputs.get(x) else {
            continue;
        };
        let once = ctx.writes[i] == 1 && count.get(x) == Some(&1);
        if registers.contains(&i) || !once || ctx.syms[i].src.is_some() {
            continue;
        }
        let width = ctx.syms[i].width;
        let bare = strip_cast(y).unwrap_or(y);
        let value = if let Some(&j) = by_text.get(bare).or_else(|| by_text.get(y)) {
            (ctx.syms[j].width == width).then(|| ctx.syms[j].vname.clone())
        } else {
            super::literal::parse_text(bare)
                .ok()
                .filter(|l| l.width == width)
                .map(|_| bare.to_string())
        };
        let Some(value) = value else {
            continue;
        };
        // The sub-block sees the value's final state: it must be the one at
        // this line.
        if written_after(always, k, &value) {
            continue;
        }
        found.push((i, value));
        gone.insert(k);
    }
    for (i, value) in found {
        ctx.syms[i].src_text = Some(value);
    }
    remove_lines(always, &gone);
}

/// The header of the loop that ends an edge block's lines, if they end in
/// one whose body is plain stores.
fn last_loop_header(v: &[String]) -> Option<&String> {
    if v.last().map(String::as_str) != Some("end") {
        return None;
    }
    let h = v.iter().rposition(|l| l.starts_with("for ("))?;
    let body = &v[h + 1..v.len() - 1];
    body.iter()
        .all(|l| l.starts_with("    ") && l.ends_with(';'))
        .then(|| &v[h])
}

/// Identifiers of a line, without Verilog keywords and system functions.
fn identifiers(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '$' || c == '\''))
        .filter(|w| w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
        .filter(|w| !matches!(*w, "if" | "else" | "begin" | "end" | "for"))
}

/// Consecutive kernel loops with the same header become one loop when
/// their bodies are independent (no body reads or writes what another
/// writes), as in `for (k = 1; k < 6; k = k + 1)` shifting six pipeline
/// flags: one loop over all of them, as it would be written by hand.
fn merge_loops(v: Vec<(usize, String)>) -> Vec<(usize, String)> {
    // The index of the `end` closing the loop that starts at `i`.
    let end_of = |v: &[(usize, String)], i: usize| {
        (i + 1..v.len()).find(|&j| v[j].0 == v[i].0 && v[j].1 == "end")
    };
    // Names a body writes (a statement's target) and reads (all the rest).
    let uses = |body: &[(usize, String)], index: &str| {
        let (mut w, mut r) = (BTreeSet::new(), BTreeSet::new());
        for (_, l) in body {
            let target = l
                .split_once(" = ")
                .map(|(t, _)| t.split('[').next().unwrap_or(t));
            for id in identifiers(l) {
                if Some(id) == target {
                    w.insert(id.to_string());
                } else if id != index {
                    r.insert(id.to_string());
                }
            }
        }
        (w, r)
    };
    let mut out = vec![];
    let mut i = 0;
    while i < v.len() {
        let (lvl, head) = &v[i];
        let index = head
            .strip_prefix("for (")
            .and_then(|h| h.split(" = ").next())
            .filter(|_| head.ends_with(") begin"));
        let (Some(index), Some(end)) = (index, end_of(&v, i)) else {
            out.push(v[i].clone());
            i += 1;
            continue;
        };
        let mut body: Vec<(usize, String)> = v[i + 1..end].to_vec();
        let (mut w, mut r) = uses(&body, index);
        // Plain statements between two such loops go before the merged
        // loop when the loops above them do not touch what they do.
        let clash = |w: &BTreeSet<String>,
                     r: &BTreeSet<String>,
                     w2: &BTreeSet<String>,
                     r2: &BTreeSet<String>| {
            w.iter().any(|x| w2.contains(x) || r2.contains(x)) || w2.iter().any(|x| r.contains(x))
        };
        let mut between: Vec<(usize, String)> = vec![];
        let mut next = end + 1;
        loop {
            let mut j = next;
            while j < v.len() && v[j].0 == *lvl && v[j].1.ends_with(';') {
                j += 1;
            }
            if j >= v.len() || v[j] != (*lvl, head.clone()) {
                break;
            }
            let Some(e2) = end_of(&v, j) else { break };
            let (mid, b2) = (&v[next..j], &v[j + 1..e2]);
            let (wm, rm) = uses(mid, "");
            let (w2, r2) = uses(b2, index);
            if clash(&w, &r, &w2, &r2) || clash(&w, &r, &wm, &rm) {
                break;
            }
            between.extend_from_slice(mid);
            body.extend_from_slice(b2);
            w.extend(w2);
            r.extend(r2);
            next = e2 + 1;
        }
        out.extend(between);
        out.push(v[i].clone());
        out.extend(merge_loops(body));
        out.push(v[end].clone());
        i = next;
    }
    out
}

/// `reg [7:0] x_d;` and `reg [7:0] x_q;` (or two arrays of one shape) as
/// one declaration, `reg [7:0] x_d, x_q;`.
fn pair_decl(d: &str, q: &str) -> Option<String> {
    // (type and range, name, array range)
    let parts = |t: &str| -> Option<(String, String, String)> {
        let t = t.strip_suffix(';')?;
        let (rest, array) = match t.rfind(" [0:") {
            Some(at) if t.ends_with(']') => (&t[..at], &t[at..]),
            _ => (t, ""),
        };
        let (ty, name) = rest.rsplit_once(' ')?;
        Some((ty.to_string(), name.to_string(), array.to_string()))
    };
    let (ty, dn, da) = parts(d)?;
    let (tq, qn, qa) = parts(q)?;
    let stem = dn.strip_suffix("_d")?;
    let pair = ty == tq && da == qa && qn == format!("{stem}_q") && ty.starts_with("reg");
    pair.then(|| format!("{ty} {dn}{da}, {qn}{qa};"))
}

/// Drops an assignment of a literal that a later one to the same target in
/// the same block, not inside a condition, replaces before anything mentions
/// the target (`c_valid = 1'b0;` ... `c_valid = vc_q[22];`, also in one
/// iteration of a loop): a default that rust-hdl code writes for safety,
/// dead in the sequential always block.
fn drop_dead_stores(always: &mut Lines) {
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

/// Whether a statement after line `k` writes a name in `value`.
fn written_after(always: &Lines, k: usize, value: &str) -> bool {
    let names: Vec<&str> = identifiers(value).collect();
    always.v[k + 1..].iter().any(|(_, l)| {
        names
            .iter()
            .any(|w| l.starts_with(&format!("{w} = ")) || l.starts_with(&format!("{w}[")))
    })
}

/// Drops the lines at these indices.
fn remove_lines(always: &mut Lines, gone: &BTreeSet<usize>) {
    let mut k = 0;
    always.v.retain(|_| {
        k += 1;
        !gone.contains(&(k - 1))
    });
}

/// Finds the sub-block input buses that the kernel sets to one value in every
/// lane (`coef_en = {32{en_c}};`): the sub-blocks connect to the value and
/// the broadcast goes. (Copies lane by lane are [`forward_copied_lanes`].)
fn forward_copied_buses(ctx: &mut Ctx, always: &mut Lines, registers: &BTreeSet<usize>) {
    let count = word_counts(always);
    let mut forwarded = BTreeSet::new();
    for (k, (lvl, line)) in always.v.iter().enumerate() {
        if *lvl != KERNEL_TOP {
            continue;
        }
        let Some((x, rhs)) = line.strip_suffix(';').and_then(|t| t.split_once(" = ")) else {
            continue;
        };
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
        let source = if let Some(inner) = rhs
            .strip_prefix(&format!("{{{n}{{"))
            .and_then(|r| r.strip_suffix("}}"))
        {
            let inner = strip_parens(inner);
            let bare = strip_cast(inner)
                .filter(|x| x.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
            // The sub-blocks see the value's final state: it must be the
            // one at this line.
            if written_after(always, k, inner) {
                continue;
            }
            BusSource::Broadcast(bare.unwrap_or(inner).to_string())
        } else {
            continue;
        };
        ctx.buses[b].source = Some(source);
        forwarded.insert(k);
    }
    remove_lines(always, &forwarded);
}

fn decl(kind: &str, signed: bool, width: usize, name: &str) -> String {
    let s = if signed { " signed" } else { "" };
    if width == 1 {
        format!("{kind}{s} {name}")
    } else {
        format!("{kind}{s} [{}:0] {name}", width - 1)
    }
}

fn placeholder(rep: usize) -> String {
    format!("{PORT_PLACEHOLDER_START}{rep}{PORT_PLACEHOLDER_END}")
}

/// Re-indents a custom Verilog snippet by four spaces, dropping blank edges
/// and trailing whitespace.
fn indent_custom(code: &str, out: &mut String) {
    let lines: Vec<&str> = code.lines().map(|l| l.trim_end()).collect();
    let first = lines
        .iter()
        .position(|l| !l.is_empty())
        .unwrap_or(lines.len());
    let last = lines
        .iter()
        .rposition(|l| !l.is_empty())
        .map_or(0, |p| p + 1);
    let body = if first < last {
        &lines[first..last]
    } else {
        &[][..]
    };
    let common = body
        .iter()
        .filter(|l| !l.is_empty())
        .map(|l| l.len() - l.trim_start().len())
        .min()
        .unwrap_or(0);
    let mut blank = false;
    for l in body {
        if l.is_empty() {
            // collapse runs of blank lines
            if !blank {
                out.push('\n');
            }
            blank = true;
            continue;
        }
        blank = false;
        out.push_str("    ");
        out.push_str(&l[common..]);
        out.push('\n');
    }
}

/// Renders node `idx`. `built[c]` holds every child's rendering and `rep[c]`
/// its representative (the module it will instantiate).
pub(crate) fn build(
    nodes: &[RawNode],
    idx: usize,
    built: &[Option<Built>],
    rep: &[usize],
) -> Result<Built, HdlError> {
    let node = &nodes[idx];
    let mut ctx = Ctx {
        module: node.path_str(),
        syms: vec![],
        by_raw: BTreeMap::new(),
        names: NameSet::default(),
        loops: vec![],
        pre: vec![],
        read: vec![],
        written: vec![],
        writes: vec![],
        temps: vec![],
        buses: vec![],
    };
    match &node.code {
        Verilog::Blackbox(b) => {
            return ctx.err(format!(
                "black box `{}` is not supported; wrap the IP in a Verilog::Custom block",
                b.name
            ))
        }
        Verilog::Wrapper(w) if !w.cores.trim().is_empty() => {
            return ctx.err("Verilog::Wrapper with black-box `cores` is not supported")
        }
        Verilog::Custom(_) | Verilog::Wrapper(_) if !node.children.is_empty() => {
            return ctx.err("a custom-Verilog block cannot also have rust-hdl sub-blocks")
        }
        Verilog::Empty
            if node
                .atoms
                .iter()
                .any(|a| a.kind == AtomKind::OutputParameter) =>
        {
            return ctx.err(
                "the block has outputs but no HDL (hdl() is Verilog::Empty: is #[hdl_gen] missing on update()?)",
            )
        }
        _ => {}
    }

    // Ports first: their names must not depend on anything else.
    let mut ports = vec![];
    for a in node.atoms.iter().filter(|a| a.kind.is_parameter()) {
        let (kind, dir) = match a.kind {
            AtomKind::InputParameter => (SymKind::Input, PortDir::In),
            AtomKind::InOutParameter => (SymKind::InOut, PortDir::InOut),
            _ => (SymKind::Output, PortDir::Out),
        };
        let i = ctx.declare(&a.name, a.width, a.signed, kind, None);
        ports.push(PortInfo {
            raw: a.name.clone(),
            vname: ctx.syms[i].vname.clone(),
            dir,
            width: a.width,
            signed: a.signed,
            bus: None,
            lsb: 0,
        });
    }
    // Instance names share the module's name space.
    let mut instances = vec![];
    for &c in &node.children {
        let iname = ctx.names.claim(nodes[c].inst_name());
        instances.push((c, iname));
    }
    let mut consts = vec![];
    let mut locals = vec![];
    for a in &node.atoms {
        match a.kind {
            AtomKind::Constant => {
                let v = literal::parse(&a.value).map_err(|m| HdlError::Emit {
                    module: ctx.module.clone(),
                    message: m,
                })?;
                consts.push(ctx.declare(&a.name, a.width, a.signed, SymKind::Const, Some(v.value)));
            }
            AtomKind::LocalSignal => {
                locals.push(ctx.declare(&a.name, a.width, a.signed, SymKind::Local, None));
            }
            _ => {}
        }
    }
    // Per child: its ports, each with the stub symbols it connects (one,
    // or a bus port's elements, lowest first).
    let mut stubs: Vec<Vec<(String, Vec<usize>)>> = vec![];
    let mut clock_stubs: BTreeSet<usize> = BTreeSet::new();
    for &c in &node.children {
        let Some(cb) = built[c].as_ref() else {
            return ctx.err("internal: child rendered after its parent");
        };
        let mut conns: Vec<(String, Vec<(usize, usize)>)> = vec![];
        for p in &cb.ports {
            let raw = format!("{}${}", nodes[c].inst_name(), p.raw);
            let kind = match p.dir {
                PortDir::In => SymKind::ChildIn,
                PortDir::Out => SymKind::ChildOut,
                PortDir::InOut => SymKind::ChildInOut,
            };
            let i = ctx.declare(&raw, p.width, p.signed, kind, None);
            if nodes[c].atoms.iter().any(|a| a.name == p.raw && a.clock) {
                clock_stubs.insert(i);
            }
            match (&p.bus, conns.last_mut()) {
                (Some(b), Some((name, v))) if name == b => v.push((p.lsb, i)),
                (Some(b), _) => conns.push((b.clone(), vec![(p.lsb, i)])),
                (None, _) => conns.push((p.vname.clone(), vec![(0, i)])),
            }
        }
        stubs.push(
            conns
                .into_iter()
                .map(|(n, mut v)| {
                    v.sort_unstable();
                    (n, v.into_iter().map(|(_, i)| i).collect())
                })
                .collect(),
        );
    }
    // Bare-register children are written in place (`x_q <= x_d` below).
    let in_place: BTreeSet<usize> = node
        .children
        .iter()
        .enumerate()
        .filter(|(_, &c)| built[c].as_ref().is_some_and(|b| b.register.is_some()))
        .map(|(k, _)| k)
        .collect();
    // Their ports (d, q, clock): registers of this module, not connections.
    let registers: BTreeSet<usize> = in_place
        .iter()
        .flat_map(|&k| stubs[k].iter().flat_map(|(_, v)| v.clone()))
        .collect();
    let mut enums = vec![];
    for (raw, e) in &node.enums {
        if !ctx.by_raw.contains_key(raw) {
            enums.push(ctx.declare(
                raw,
                e.width,
                false,
                SymKind::Enum,
                Some(BigInt::from(e.value)),
            ));
        }
    }

    // Custom text names its ports itself: per element (`wd_3`), or as
    // buses where it says so (`super::BUS_PORTS`), also at the top.
    let custom_code = matches!(node.code, Verilog::Custom(_) | Verilog::Wrapper(_));
    let bus_ports = matches!(&node.code, Verilog::Custom(c) if super::has_bus_ports(c));
    // An output is a wire in a wrapper, and where custom text drives it with
    // `assign` (a constant, say: `always @(*)` that reads nothing never runs
    // in an event-driven simulator).
    let wire_out = |name: &str| match &node.code {
        Verilog::Wrapper(_) => true,
        Verilog::Custom(c) => c.contains(&format!("assign {name} =")),
        _ => false,
    };
    gather_buses(
        &mut ctx,
        &mut ports,
        &registers,
        &clock_stubs,
        (
            if bus_ports {
                OwnPorts::AlwaysBuses
            } else if idx == 0 || custom_code {
                OwnPorts::PerElement
            } else {
                OwnPorts::Buses
            },
            &wire_out,
            !custom_code,
        ),
    );

    // The kernel.
    let mut always = Lines::at(KERNEL_TOP);
    let custom = match &node.code {
        Verilog::Combinatorial(code) => {
            ctx.block(code, &mut always)?;
            None
        }
        Verilog::Custom(c) => Some(c.clone()),
        Verilog::Wrapper(w) => Some(w.code.clone()),
        _ => None,
    };
    // `// @module <function>` on the first line names the module.
    let (custom, function) = match custom {
        Some(code) => match super::split_function_name(&code) {
            Some((f, rest)) => (
                Some(super::strip_bus_ports(rest).to_string()),
                Some(f.to_string()),
            ),
            None => (Some(super::strip_bus_ports(&code).to_string()), None),
        },
        None => (None, None),
    };
    let mut loop_vars: Vec<String> = vec![];
    if custom.is_none() {
        connect_clocks_directly(&ctx, node, &mut always, &mut stubs);
        let loops = |ctx: &Ctx| {
            instance_loops(ctx, nodes, node, rep, &stubs, &in_place)
                .iter()
                .filter(|g| matches!(g, Some(Looped::First { .. })))
                .count()
        };
        forward_copied_lanes(&mut ctx, &mut always, &registers, &loops);
        forward_copied_inputs(&mut ctx, &mut always, &registers);
        let mut by_index: BTreeMap<String, String> = BTreeMap::new();
        let widths: BTreeMap<String, usize> = ctx
            .buses
            .iter()
            .filter(|b| !b.array)
            .map(|b| (b.name.clone(), b.elem * b.members.len()))
            .collect();
        // Unsigned scalar constants (a loop may write one that follows its
        // index from the index: `slot_id[k]` of an identity vector is `k[5:0]`).
        let konsts: BTreeMap<String, (u64, usize)> = ctx
            .syms
            .iter()
            .filter(|s| s.kind == SymKind::Const && !s.signed && s.lane.is_none())
            .filter_map(|s| Some((s.vname.clone(), (s.value.as_ref()?.to_u64()?, s.width))))
            .collect();
        let names = &mut ctx.names;
        let v = std::mem::take(&mut always.v);
        always.v = lanes::reroll(
            v,
            &mut |index: &str| {
                by_index
                    .entry(index.to_string())
                    .or_insert_with(|| {
                        let n = names.claim(index);
                        loop_vars.push(n.clone());
                        n
                    })
                    .clone()
            },
            &|name: &str| widths.get(name).copied(),
            &|name: &str| konsts.get(name).copied(),
        );
        forward_copied_buses(&mut ctx, &mut always, &registers);
        drop_dead_stores(&mut always);
        always.v = merge_loops(std::mem::take(&mut always.v));
    }
    if custom.is_some() {
        // Custom text is opaque: assume it uses everything it declares.
        for i in 0..ctx.syms.len() {
            ctx.mark_all(i);
            ctx.written[i] = true;
        }
    }

    // ----- assemble ----------------------------------------------------
    // A bus is declared once, at its lowest element.
    let bus_decl = |ctx: &Ctx, i: usize| -> Option<String> {
        let (b, lsb) = ctx.syms[i].lane?;
        let bus = &ctx.buses[b];
        Some(if lsb == 0 && bus.array {
            let signed = ctx.syms[bus.members[0]].signed;
            let n = bus.members.len();
            format!(
                "{} [0:{}]",
                decl(bus.decl, signed, bus.elem, &bus.name),
                n - 1
            )
        } else if lsb == 0 && bus.source.is_none() {
            decl(bus.decl, false, bus.members.len() * bus.elem, &bus.name)
        } else {
            String::new()
        })
    };
    let mut s = String::new();
    if ports.is_empty() {
        s.push_str(";\n");
    } else {
        s.push_str(" (\n");
        let mut lines = vec![];
        for p in &ports {
            let kind = match p.dir {
                PortDir::In => "input wire",
                PortDir::InOut => "inout wire",
                PortDir::Out if wire_out(&p.vname) => "output wire",
                PortDir::Out => "output reg",
            };
            match ctx.by_raw.get(&p.raw).and_then(|&i| bus_decl(&ctx, i)) {
                Some(d) if d.is_empty() => {}
                Some(d) => lines.push(d),
                None => lines.push(decl(kind, p.signed, p.width, &p.vname)),
            }
        }
        for (k, l) in lines.iter().enumerate() {
            s.push_str("    ");
            s.push_str(l);
            s.push_str(if k + 1 < lines.len() { ",\n" } else { "\n" });
        }
        s.push_str(");\n");
    }
    let used = |ctx: &Ctx, i: usize| ctx.read[i].iter().any(|b| *b);
    let mut decls: Vec<String> = vec![];
    // The kernel's localparams by name (with their index in `decls`): one
    // that no line reads once the loops have rolled goes, below.
    let mut params: Vec<(usize, String)> = vec![];
    for &i in consts.iter().chain(enums.iter()) {
        // An unread localparam is an UNUSEDPARAM warning. Custom text is
        // opaque: it may use its constants, but not our enum names.
        let keep = match (&custom, ctx.syms[i].lane) {
            (None, Some((b, _))) => ctx.buses[b].members.iter().any(|&m| used(&ctx, m)),
            (None, None) => used(&ctx, i),
            (Some(_), _) => ctx.syms[i].kind == SymKind::Const,
        };
        if !keep {
            continue;
        }
        let sym = &ctx.syms[i];
        let (name, line) = match sym.lane {
            Some((b, 0)) => (ctx.buses[b].name.clone(), packed_localparam(&ctx, b)),
            Some(_) => continue,
            None => {
                let v = sym.value.clone().unwrap_or_default();
                let line = format!(
                    "{} = {};",
                    decl("localparam", sym.signed, sym.width, &sym.vname),
                    fmt(&v, sym.width, sym.signed)
                );
                (sym.vname.clone(), line)
            }
        };
        if custom.is_none() {
            params.push((decls.len(), name));
        }
        decls.push(line);
    }
    for &i in &locals {
        if let Some((b, _)) = ctx.syms[i].lane {
            let any = ctx.buses[b]
                .members
                .iter()
                .any(|&m| used(&ctx, m) || ctx.written[m]);
            match bus_decl(&ctx, i) {
                Some(d) if any && !d.is_empty() => decls.push(format!("{d};")),
                _ => {}
            }
            continue;
        }
        if !used(&ctx, i) && !ctx.written[i] {
            continue;
        }
        let sym = &ctx.syms[i];
        decls.push(format!(
            "{};",
            decl("reg", sym.signed, sym.width, &sym.vname)
        ));
    }
    // Bare-register children are written here: `x_q <= x_d` on their clock,
    // a whole bus at once where every element is such a register.
    let port_syms = |k: usize, port: &str| -> Option<usize> {
        stubs[k]
            .iter()
            .find(|(p, _)| p == port)
            .and_then(|(_, v)| v.first().copied())
    };
    let mut d_of_q: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    for &k in &in_place {
        if let (Some(c), Some(d), Some(q)) =
            (port_syms(k, "clock"), port_syms(k, "d"), port_syms(k, "q"))
        {
            d_of_q.insert(q, (d, c));
        }
    }
    let whole_bus = |ctx: &Ctx, q: usize| -> Option<(usize, usize)> {
        let (bq, _) = ctx.syms[q].lane?;
        let (d0, c0) = *d_of_q.get(&ctx.buses[bq].members[0])?;
        let (bd, _) = ctx.syms[d0].lane?;
        let (mq, md) = (&ctx.buses[bq].members, &ctx.buses[bd].members);
        let same = mq.len() == md.len()
            && mq
                .iter()
                .zip(md)
                .all(|(q, d)| d_of_q.get(q) == Some(&(*d, c0)));
        same.then_some((bq, bd))
    };
    let mut edges: Vec<(String, Vec<String>)> = vec![];
    let mut inits: Vec<String> = vec![];
    let mut done_buses: BTreeSet<usize> = BTreeSet::new();
    let mut edge_vars: Vec<(String, String)> = vec![];
    for (k, &c) in node.children.iter().enumerate() {
        let Some(reg) = built[c].as_ref().and_then(|b| b.register.as_ref()) else {
            continue;
        };
        let (Some(ci), Some(di), Some(qi)) =
            (port_syms(k, "clock"), port_syms(k, "d"), port_syms(k, "q"))
        else {
            return ctx.err("internal: a bare register without clock, d or q");
        };
        let clock = ctx.syms[ci].vname.clone();
        let lines = match whole_bus(&ctx, qi) {
            Some((bq, _)) if done_buses.contains(&bq) => vec![],
            Some((bq, bd)) if ctx.buses[bq].array => {
                // Verilog-2005 assigns an array element by element; one
                // loop variable an edge block (Verilator: one driver).
                done_buses.insert(bq);
                let i = match edge_vars.iter().find(|(c, _)| *c == clock) {
                    Some((_, i)) => i.clone(),
                    None => {
                        let i = ctx.names.claim("i");
                        edge_vars.push((clock.clone(), i.clone()));
                        i
                    }
                };
                let (q, d) = (&ctx.buses[bq].name, &ctx.buses[bd].name);
                let n = ctx.buses[bq].members.len();
                vec![
                    format!("for ({i} = 0; {i} < {n}; {i} = {i} + 1) begin"),
                    format!("    {q}[{i}] <= {d}[{i}];"),
                    "end".to_string(),
                ]
            }
            Some((bq, bd)) => {
                done_buses.insert(bq);
                vec![format!("{} <= {};", ctx.buses[bq].name, ctx.buses[bd].name)]
            }
            None => vec![format!("{} <= {};", ctx.syms[qi].vname, ctx.syms[di].vname)],
        };
        if !lines.is_empty() {
            match edges.iter_mut().find(|(c, _)| *c == clock) {
                // Same-length array loops share one loop: the last loop of
                // the block, when it has this header.
                Some((_, v)) if lines.len() == 3 && last_loop_header(v) == Some(&lines[0]) => {
                    let end = v.pop().unwrap_or_default();
                    v.push(lines[1].clone());
                    v.push(end);
                }
                Some((_, v)) => v.extend(lines),
                None => edges.push((clock, lines)),
            }
        }
        if let Some(init) = &reg.init {
            inits.push(format!("{} = {init};", ctx.syms[qi].vname));
        }
    }
    for conns in &stubs {
        for (_, v) in conns {
            for &i in v {
                let sym = &ctx.syms[i];
                if sym.kind == SymKind::Input || sym.src_text.is_some() {
                    continue; // connected to the module's own input, or forwarded
                }
                if let Some(d) = bus_decl(&ctx, i) {
                    if !d.is_empty() {
                        decls.push(format!("{d};"));
                    }
                    continue;
                }
                let kind = if sym.kind == SymKind::ChildIn || d_of_q.contains_key(&i) {
                    "reg"
                } else {
                    "wire"
                };
                decls.push(format!(
                    "{};",
                    decl(kind, sym.signed, sym.width, &sym.vname)
                ));
            }
        }
    }
    for &i in &ctx.temps {
        let sym = &ctx.syms[i];
        decls.push(format!(
            "{};",
            decl("reg", sym.signed, sym.width, &sym.vname)
        ));
    }
    for v in loop_vars.iter().chain(edge_vars.iter().map(|(_, i)| i)) {
        decls.push(format!("integer {v};"));
    }
    // Replicated sub-blocks (`col[0..33]`) as one generate loop.
    let groups = instance_loops(&ctx, nodes, node, rep, &stubs, &in_place);
    let genvar = if groups.iter().any(|g| g.is_some()) {
        let g = ctx.names.claim("g");
        decls.push(format!("genvar {g};"));
        g
    } else {
        String::new()
    };
    // Everything after the declarations.
    let mut body = String::new();

    for (k, (c, iname)) in instances.iter().enumerate() {
        if in_place.contains(&k) {
            continue;
        }
        match &groups[k] {
            Some(Looped::Skip) => {}
            Some(Looped::First { count, base, ports }) => {
                let block = ctx.names.claim(&format!("g_{base}"));
                let inner = ctx.names.claim(base);
                body.push('\n');
                body.push_str("    generate\n");
                body.push_str(&format!(
                    "        for ({genvar} = 0; {genvar} < {count}; {genvar} = {genvar} + 1) begin : {block}\n"
                ));
                body.push_str(&format!("            {} {inner} (\n", placeholder(rep[*c])));
                for (j, p) in ports.iter().enumerate() {
                    let sep = if j + 1 < ports.len() { "," } else { "" };
                    let text = wrap_concat(&p.text(&genvar), 20);
                    body.push_str(&format!(
                        "                .{}({text}){sep}\n",
                        stubs[k][j].0
                    ));
                }
                body.push_str("            );\n");
                body.push_str("        end\n");
                body.push_str("    endgenerate\n");
            }
            None => {
                body.push('\n');
                body.push_str(&format!("    {} {iname} (\n", placeholder(rep[*c])));
                let conns = &stubs[k];
                for (j, (port, v)) in conns.iter().enumerate() {
                    let sep = if j + 1 < conns.len() { "," } else { "" };
                    let text = wrap_concat(&connection(&ctx, v), 12);
                    body.push_str(&format!("        .{port}({text}){sep}\n"));
                }
                body.push_str("    );\n");
            }
        }
    }

    if !inits.is_empty() {
        body.push_str("\n    initial begin\n");
        for l in &inits {
            body.push_str(&format!("        {l}\n"));
        }
        body.push_str("    end\n");
    }
    for (clock, regs) in &edges {
        body.push_str(&format!("\n    always @(posedge {clock}) begin\n"));
        for l in regs {
            body.push_str(&format!("        {l}\n"));
        }
        body.push_str("    end\n");
    }

    if let Some(code) = &custom {
        body.push('\n');
        indent_custom(code, &mut body);
    } else if !always.v.is_empty() {
        body.push_str("\n    always @(*) begin\n");
        let mut head = Lines::at(2);
        for &i in &ctx.temps {
            // Temporaries are assigned where used; a default keeps every
            // path assigned (no latch, no Verilator LATCH warning).
            let sym = &ctx.syms[i];
            head.line(format!(
                "{} = {};",
                sym.vname,
                fmt(&BigInt::zero(), sym.width, sym.signed)
            ));
        }
        head.render(&mut body);
        always.render(&mut body);
        body.push_str("    end\n");
    }

    // Bits nothing reads: inputs, sub-block outputs, written locals, temps;
    // a bus's lanes are listed as ranges of the bus.
    let mut unused = vec![];
    let relevant = |ctx: &Ctx, i: usize| match ctx.syms[i].kind {
        SymKind::Input | SymKind::ChildOut | SymKind::Temp => true,
        SymKind::Local => ctx.written[i],
        _ => false,
    };
    let mut ranges = |name: &str, width: usize, bits: &[bool]| {
        let mut b = 0;
        while b < bits.len() {
            if bits[b] {
                b += 1;
                continue;
            }
            let lo = b;
            while b < bits.len() && !bits[b] {
                b += 1;
            }
            let hi = b - 1;
            unused.push(if width == 1 || (lo == 0 && hi + 1 == width) {
                name.to_string()
            } else if hi == lo {
                format!("{name}[{lo}]")
            } else {
                format!("{name}[{hi}:{lo}]")
            });
        }
    };
    for i in 0..ctx.syms.len() {
        let sym = &ctx.syms[i];
        match sym.lane {
            Some((b, 0)) if ctx.buses[b].array => {
                let bus = &ctx.buses[b];
                for (k, &m) in bus.members.iter().enumerate() {
                    let r = relevant(&ctx, m);
                    let bits: Vec<bool> = ctx.read[m].iter().map(|&x| x || !r).collect();
                    ranges(&format!("{}[{k}]", bus.name), bus.elem, &bits);
                }
            }
            Some((b, 0)) => {
                let bus = &ctx.buses[b];
                let mut bits = vec![];
                for &m in &bus.members {
                    let r = relevant(&ctx, m);
                    bits.extend(ctx.read[m].iter().map(|&x| x || !r));
                }
                ranges(&bus.name, bits.len(), &bits);
            }
            Some(_) => {}
            None if relevant(&ctx, i) => ranges(&sym.vname, sym.width, &ctx.read[i]),
            None => {}
        }
    }
    if !unused.is_empty() && custom.is_none() {
        let name = ctx.names.claim("unused_ok");
        body.push_str(
            "\n    // Values nothing reads, collected so that verilator -Wall stays quiet\n",
        );
        body.push_str("    // without waivers; synthesis removes this net.\n");
        body.push_str(&format!(
            "    wire {name} = &{{1'b0, {}, 1'b0}};\n",
            unused.join(", ")
        ));
    }
    // A localparam that no line reads (a constant a rolled loop now writes
    // from its index) goes: unread, it is an UNUSEDPARAM warning.
    let words: BTreeSet<&str> = identifiers(&body).collect();
    let unread: BTreeSet<usize> = params
        .iter()
        .filter(|(_, name)| !words.contains(name.as_str()))
        .map(|(k, _)| *k)
        .collect();
    let decls: Vec<String> = decls
        .into_iter()
        .enumerate()
        .filter(|(k, _)| !unread.contains(k))
        .map(|(_, d)| d)
        .collect();
    // A register's next value and state on one line (`reg [11:0] ax_d, ax_q;`).
    let mut k = 0;
    while k < decls.len() {
        let line = match decls.get(k + 1).and_then(|q| pair_decl(&decls[k], q)) {
            Some(both) => {
                k += 1;
                both
            }
            None => decls[k].clone(),
        };
        s.push_str("    ");
        s.push_str(&line);
        s.push('\n');
        k += 1;
    }
    s.push_str(&body);
    s.push_str("endmodule\n");
    Ok(Built {
        ports,
        body: s,
        register: bare_register(node),
        function,
    })
}
