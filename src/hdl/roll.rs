//! Replicated kernels as loops.
//!
//! A kernel `for` loop is lowered one iteration at a time (that keeps every
//! width, index check and read bit exact, see [`super::ir::Stmt::Unrolled`]);
//! [`roll_all`] writes it back as an [`Stmt::For`] (or a whole-bus copy)
//! when its iterations have one structure and their texts differ only in
//! bus indices that are affine in the loop index. The structure is compared
//! as IR; the texts (expressions, targets, labels) token by token.

use num_bigint::BigInt;

use super::ir::{visit_mut, Else, Expr, Stmt, Target};
use super::lanes::follows_index;
use super::literal::fmt;
use super::print::{self, Line};

// ----- loops ---------------------------------------------------------------

/// The kernel once every loop is rolled ([`roll_all`]): the zero offsets
/// kept for enclosing loops go.
pub(crate) fn finish(stmts: &mut [Stmt]) {
    visit_mut(stmts, &mut |s| {
        leaves(s, &mut |t| {
            if t.contains(ZERO) {
                *t = t.replace(&format!(" + {ZERO}0"), "").replace(ZERO, "");
            }
        })
    });
}

/// A zero offset of a rolled index, kept while enclosing loops may still
/// turn it into a term of their own index (`k * 4 + 0` -> `k * 4 + l * 8`).
const ZERO: char = '\u{4}';

/// What rolling needs of the module: a loop index's name (taken when a
/// loop rolls), the width of a bus (to copy a whole bus at once) and the
/// value and width of a constant (one that follows the index is written
/// from it).
pub(crate) struct Roll<'a> {
    pub var: &'a mut dyn FnMut(&str) -> String,
    pub bus_width: &'a dyn Fn(&str) -> Option<usize>,
    pub konst: &'a dyn Fn(&str) -> Option<(u64, usize)>,
}

/// The loop index in a body being unified, named once the loop rolls.
const INDEX: &str = "\u{5}";

/// The statements with every [`Stmt::Unrolled`] rolled where it can be
/// (inner loops first, in printed order, so loop names are taken in that
/// order), else replaced by its iterations one after the other. The texts
/// may keep zero offsets for enclosing loops until [`finish`].
pub(crate) fn roll_all(stmts: Vec<Stmt>, var: &mut Roll) -> Vec<Stmt> {
    let mut out = vec![];
    for s in stmts {
        match s {
            Stmt::Unrolled {
                index,
                from,
                to,
                iters,
            } => {
                let iters: Vec<(i64, Vec<Stmt>)> = iters
                    .into_iter()
                    .map(|(k, b)| (k as i64, roll_all(b, var)))
                    .collect();
                out.extend(roll(&index, from, to, iters, var));
            }
            Stmt::If {
                cond,
                then,
                otherwise,
            } => {
                let then = roll_all(then, var);
                let otherwise = match otherwise {
                    Else::None => Else::None,
                    Else::Block(b) => Else::Block(roll_all(b, var)),
                    Else::If(inner) => {
                        let mut v = roll_all(vec![*inner], var);
                        match (v.len(), v.pop()) {
                            (1, Some(s)) => Else::If(Box::new(s)),
                            (_, s) => Else::Block(v.into_iter().chain(s).collect()),
                        }
                    }
                };
                out.push(Stmt::If {
                    cond,
                    then,
                    otherwise,
                });
            }
            Stmt::Case { sel, mut arms } => {
                for a in &mut arms {
                    a.body = roll_all(std::mem::take(&mut a.body), var);
                }
                out.push(Stmt::Case { sel, arms });
            }
            Stmt::For {
                var: v,
                from,
                to,
                body,
            } => {
                let body = roll_all(body, var);
                out.push(Stmt::For {
                    var: v,
                    from,
                    to,
                    body,
                });
            }
            s @ (Stmt::Assign { .. } | Stmt::Comment(_)) => out.push(s),
        }
    }
    out
}

/// One loop, given its iterations (their own loops rolled already): loops
/// where the iterations differ only in affine bus indices (or in constants
/// that follow the index, see [`index_constant`]), else the iterations one
/// after the other.
fn roll(
    index: &str,
    from: usize,
    to: usize,
    iters: Vec<(i64, Vec<Stmt>)>,
    var: &mut Roll,
) -> Vec<Stmt> {
    if iters.len() >= 2 && iters.iter().all(|(_, b)| !b.is_empty()) {
        if let Some(stmts) = unify(&iters, index, from, to, var) {
            return stmts;
        }
    }
    iters.into_iter().flat_map(|(_, b)| b).collect()
}

/// The texts of one statement (not of the statements inside it), in a
/// fixed order: what may differ between iterations that roll.
fn leaves(s: &mut Stmt, f: &mut dyn FnMut(&mut String)) {
    match s {
        Stmt::Assign { target, value } => {
            f(&mut target.text);
            f(&mut value.text);
        }
        Stmt::If { cond, .. } => f(&mut cond.text),
        Stmt::Case { sel, arms } => {
            f(&mut sel.text);
            for a in arms {
                f(&mut a.label);
            }
        }
        Stmt::Comment(c) => f(c),
        Stmt::Unrolled { .. } | Stmt::For { .. } => {}
    }
}

/// The statements' texts ([`leaves`]) in order, and their structure with
/// the texts (and what only the texts decide: symbols, widths) cleared.
/// Iterations that roll have one structure, as their printed lines have
/// one syntax.
fn split(stmts: &[Stmt]) -> (Vec<String>, Vec<Stmt>) {
    let mut shape = stmts.to_vec();
    let mut texts = vec![];
    visit_mut(&mut shape, &mut |s| {
        leaves(s, &mut |t| texts.push(std::mem::take(t)));
        match s {
            Stmt::Assign { target, value } => {
                (target.sym, target.whole) = (0, false);
                *value = Expr::new("", 0, false);
            }
            Stmt::If { cond: e, .. } | Stmt::Case { sel: e, .. } => *e = Expr::new("", 0, false),
            _ => {}
        }
    });
    (texts, shape)
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Tok {
    /// An integer; `true` when it is a rolled zero offset (see [`ZERO`]).
    Int(i64, bool),
    Other(String),
}

fn tokens(s: &str) -> Vec<Tok> {
    let b = s.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let marked = s[i..].starts_with(ZERO);
        if marked {
            i += ZERO.len_utf8();
        }
        let start = i;
        if i >= b.len() {
            break;
        }
        let c = if marked { b[i] } else { c };
        if c.is_ascii_alphabetic() || c == b'_' || c == b'$' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'$') {
                i += 1;
            }
            out.push(Tok::Other(s[start..i].to_string()));
        } else if c.is_ascii_digit() || c == b'\'' {
            while i < b.len() && b[i].is_ascii_digit() {
                i += 1;
            }
            if i < b.len() && b[i] == b'\'' {
                // a sized literal is one word: 8'd3, 16'hffff, 1'b1
                i += 1;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                out.push(Tok::Other(s[start..i].to_string()));
            } else {
                match s[start..i].parse() {
                    Ok(v) => out.push(Tok::Int(v, marked)),
                    Err(_) => out.push(Tok::Other(s[start..i].to_string())),
                }
            }
        } else {
            let n = s[i..].chars().next().map_or(1, char::len_utf8);
            i += n;
            out.push(Tok::Other(s[start..i].to_string()));
        }
    }
    out
}

/// Where each integer token of a line may vary: inside `[...]`, as a bit
/// index or the base of `+:`, never in a `[hi:lo]` range.
fn variable_positions(t: &[Tok]) -> Vec<bool> {
    let mut ok = vec![false; t.len()];
    let mut stack: Vec<usize> = vec![];
    for (k, tok) in t.iter().enumerate() {
        match tok {
            Tok::Other(s) if s == "[" => stack.push(k),
            Tok::Other(s) if s == "]" => {
                let Some(open) = stack.pop() else {
                    continue;
                };
                // The base ends at `+:` at this depth; a bare `:` is a range.
                let mut depth = 0;
                let mut end = k;
                let mut range = false;
                for j in open + 1..k {
                    match &t[j] {
                        Tok::Other(s) if s == "[" => depth += 1,
                        Tok::Other(s) if s == "]" => depth -= 1,
                        Tok::Other(s) if s == ":" && depth == 0 => {
                            let plus = matches!(&t[j - 1], Tok::Other(p) if p == "+");
                            if plus {
                                end = end.min(j - 1);
                            } else {
                                range = true;
                            }
                        }
                        _ => {}
                    }
                }
                if !range {
                    for o in ok.iter_mut().take(end).skip(open + 1) {
                        *o = true;
                    }
                }
            }
            _ => {}
        }
    }
    // Only the outermost decision counts for nested brackets: a position is
    // variable if its innermost bracket allows it. Ranges reset it.
    let mut inner = vec![false; t.len()];
    let mut stack: Vec<usize> = vec![];
    for (k, tok) in t.iter().enumerate() {
        match tok {
            Tok::Other(s) if s == "[" => stack.push(k),
            Tok::Other(s) if s == "]" => {
                stack.pop();
            }
            Tok::Int(..) => inner[k] = !stack.is_empty() && ok[k],
            _ => {}
        }
    }
    inner
}

/// `a * var + b` as text, bracketed when a neighbour binds tighter than `+`.
fn affine(a: i64, b: i64, var: &str, prev: Option<&str>, next: Option<&str>) -> String {
    let term = if a.abs() == 1 {
        var.to_string()
    } else {
        format!("{var} * {}", a.abs())
    };
    let text = match (a.signum(), b) {
        (0, _) => return b.to_string(),
        (1, 0) => format!("{term} + {ZERO}0"),
        (1, y) if y > 0 => format!("{term} + {y}"),
        (1, y) => format!("{term} - {}", -y),
        (_, y) => format!("{y} - {term}"),
    };
    bracketed(text, prev, next)
}

/// `v = a k + b` for every `(k, v)`.
fn affine_fit(vals: &[(i64, i64)]) -> Option<(i64, i64)> {
    let (k0, v0) = vals[0];
    let (k1, v1) = vals[1];
    if (v1 - v0) % (k1 - k0) != 0 {
        return None;
    }
    let a = (v1 - v0) / (k1 - k0);
    let b = v0 - a * k0;
    vals.iter().all(|&(k, v)| a * k + b == v).then_some((a, b))
}

/// `v = k / d + b` (floor, `k >= 0`) for every `(k, v)`, the smallest `d`
/// from 2 up to the span of `k` (larger would make every `v` equal).
fn quotient_fit(vals: &[(i64, i64)]) -> Option<(i64, i64)> {
    let (k0, v0) = vals[0];
    let span = vals.last()?.0 - k0 + 1;
    if k0 < 0 {
        return None;
    }
    (2..span).find_map(|d| {
        let b = v0 - k0 / d;
        vals.iter().all(|&(k, v)| k / d + b == v).then_some((d, b))
    })
}

/// `var / d + b` as text, bracketed like [`affine`]'s.
fn quotient(d: i64, b: i64, var: &str, prev: Option<&str>, next: Option<&str>) -> String {
    let text = match b {
        0 => format!("{var} / {d}"),
        y if y > 0 => format!("{var} / {d} + {y}"),
        y => format!("{var} / {d} - {}", -y),
    };
    bracketed(text, prev, next)
}

/// `text` (a sum), bracketed when a neighbour binds tighter than `+`.
fn bracketed(text: String, prev: Option<&str>, next: Option<&str>) -> String {
    let loose_prev = matches!(prev, None | Some("[") | Some("(") | Some(",") | Some("+"));
    let loose_next = matches!(
        next,
        None | Some("]") | Some(")") | Some(",") | Some("+") | Some("-") | Some(":")
    );
    if loose_prev && loose_next {
        text
    } else {
        format!("({text})")
    }
}

/// The loop as [`Stmt::For`] loops and whole-bus copies, if its iterations
/// have one structure and each text unifies ([`unify_text`]): one loop for
/// each group of independent statements ([`independent_parts`]).
fn unify(
    iters: &[(i64, Vec<Stmt>)],
    index: &str,
    from: usize,
    to: usize,
    var: &mut Roll,
) -> Option<Vec<Stmt>> {
    let split: Vec<(Vec<String>, Vec<Stmt>)> = iters.iter().map(|(_, b)| split(b)).collect();
    let (texts0, shape0) = &split[0];
    if split
        .iter()
        .any(|(t, s)| s != shape0 || t.len() != texts0.len())
    {
        return None;
    }
    let ks: Vec<i64> = iters.iter().map(|(k, _)| *k).collect();
    let mut texts = vec![];
    for n in 0..texts0.len() {
        let toks: Vec<Vec<Tok>> = split.iter().map(|(t, _)| tokens(&t[n])).collect();
        texts.push(unify_text(&toks, &ks, var)?);
    }
    let mut body = iters[0].1.clone();
    let mut texts = texts.into_iter();
    visit_mut(&mut body, &mut |s| {
        leaves(s, &mut |t| *t = texts.next().unwrap_or_default())
    });
    let mut out = vec![];
    // The index's name is taken only for a loop that rolls.
    let mut name: Option<String> = None;
    for mut part in independent_parts(body) {
        if let [Stmt::Assign { target, value }] = &part[..] {
            let line = format!("{} = {};", target.text, value.text);
            let copy = whole_bus(&line, INDEX, from, to, var.bus_width);
            if let Some((a, v)) = copy
                .as_deref()
                .and_then(|c| c.strip_suffix(';')?.split_once(" = "))
            {
                // (The bus has no symbol of its own: the target keeps its
                // first lane's. A concatenation is unsigned.)
                let signed = value.signed && !v.starts_with('{');
                out.push(Stmt::Assign {
                    target: Target {
                        sym: target.sym,
                        whole: true,
                        text: a.to_string(),
                    },
                    value: Expr::new(v, (var.bus_width)(a).unwrap_or(0), signed),
                });
                continue;
            }
        }
        let name = name.get_or_insert_with(|| (var.var)(index)).clone();
        visit_mut(&mut part, &mut |s| {
            leaves(s, &mut |t| {
                if t.contains(INDEX) {
                    *t = t.replace(INDEX, &name);
                }
            })
        });
        out.push(Stmt::For {
            var: name,
            from,
            to,
            body: part,
        });
    }
    Some(out)
}

/// One text as every iteration writes it (`toks`, one an iteration `ks`),
/// written in the index ([`INDEX`]): tokens all iterations share stay,
/// an integer bus index that is affine in the index (or a quotient of it)
/// and a constant that follows the index ([`index_constant`]) are written
/// from it; anything else that differs fails.
fn unify_text(toks: &[Vec<Tok>], ks: &[i64], var: &mut Roll) -> Option<String> {
    let name = INDEX;
    let t0 = &toks[0];
    if toks.iter().any(|t| t.len() != t0.len()) {
        return None;
    }
    let free = variable_positions(t0);
    let mut text = String::new();
    for (p, tok) in t0.iter().enumerate() {
        let same = toks.iter().all(|t| match (&t[p], tok) {
            (Tok::Int(a, _), Tok::Int(b, _)) => a == b,
            (x, y) => x == y,
        });
        if same {
            match tok {
                Tok::Int(v, true) => text.push_str(&format!("{ZERO}{v}")),
                Tok::Int(v, false) => text.push_str(&v.to_string()),
                Tok::Other(s) => text.push_str(s),
            }
            continue;
        }
        let Tok::Int(..) = tok else {
            // A name that changes: a constant that follows the index.
            let selected = t0[p + 1..]
                .iter()
                .find(|t| !matches!(t, Tok::Other(s) if s.trim().is_empty()))
                .is_some_and(|t| *t == Tok::Other("[".into()));
            if selected {
                return None;
            }
            let consts: Vec<(i64, u64, usize)> = toks
                .iter()
                .zip(ks)
                .map(|(t, k)| match &t[p] {
                    Tok::Other(s) => (var.konst)(s).map(|(v, w)| (*k, v, w)),
                    Tok::Int(..) => None,
                })
                .collect::<Option<_>>()?;
            text.push_str(&index_constant(&consts, name)?);
            continue;
        };
        if !free[p] {
            return None;
        }
        let vals: Vec<(i64, i64)> = toks
            .iter()
            .zip(ks)
            .map(|(t, k)| match t[p] {
                Tok::Int(v, _) => Some((*k, v)),
                Tok::Other(_) => None,
            })
            .collect::<Option<_>>()?;
        let neighbour = |q: Option<usize>| {
            q.and_then(|q| t0.get(q)).and_then(|t| match t {
                Tok::Other(s) if s.trim().is_empty() => None,
                Tok::Other(s) => Some(s.as_str()),
                Tok::Int(..) => Some("0"),
            })
        };
        let prev = (0..p)
            .rev()
            .find(|&q| !matches!(&t0[q], Tok::Other(s) if s.trim().is_empty()));
        let next =
            (p + 1..t0.len()).find(|&q| !matches!(&t0[q], Tok::Other(s) if s.trim().is_empty()));
        let (prev, next) = (neighbour(prev), neighbour(next));
        if let Some((a, b)) = affine_fit(&vals) {
            text.push_str(&affine(a, b, name, prev, next));
        } else {
            // A group of lanes' copy (`stall[l / 4]`): `k / d + b`.
            let (d, b) = quotient_fit(&vals)?;
            text.push_str(&quotient(d, b, name, prev, next));
        }
    }
    Some(text)
}

/// Constants of one width, one an iteration (`(k, value, width)`), that
/// follow the index `k` (value `k`, `k + c`, `k - c` or `c - k`), written
/// from it: `k[W-1:0]`, `(k[W-1:0] + W'dc)`, `(k[W-1:0] - W'dc)`,
/// `(W'dc - k[W-1:0])` (`slot_id[k]` of an identity vector is `k[5:0]`).
/// Exact in any context of W bits or more: every `k` and every value lies in
/// `0..2^W`, so nothing wraps and the select takes all of `k`.
fn index_constant(consts: &[(i64, u64, usize)], index: &str) -> Option<String> {
    let (_, _, w) = *consts.first()?;
    let top = 1i128 << w.min(64);
    let pairs: Vec<(i128, i128)> = consts
        .iter()
        .map(|&(k, v, _)| (i128::from(k), i128::from(v)))
        .collect();
    let (up, c) = follows_index(&pairs)?;
    let one_width = consts.iter().all(|&(_, _, wk)| wk == w);
    let in_range = pairs.iter().all(|&(k, _)| k >= 0 && k < top);
    if !one_width || !in_range || w == 0 || c.abs() >= top {
        return None;
    }
    let k = if w == 1 {
        format!("{index}[0]")
    } else {
        format!("{index}[{}:0]", w - 1)
    };
    let lit = |c: i128| fmt(&BigInt::from(c), w, false);
    Some(match (up, c) {
        (true, 0) => k,
        (true, c) if c > 0 => format!("({k} + {})", lit(c)),
        (true, c) => format!("({k} - {})", lit(-c)),
        (false, c) => format!("({} - {k})", lit(c)),
    })
}

/// The lane width of a select `k]` (1) or `k * W +: W]` (W): lane `k` whole.
fn lane_width(sel: &str, k: &str) -> Option<usize> {
    if sel == format!("{k}]") {
        return Some(1);
    }
    let w: usize = sel
        .strip_prefix(&format!("{k} * "))?
        .split_once(" +: ")?
        .0
        .parse()
        .ok()?;
    (sel == format!("{k} * {w} +: {w}]")).then_some(w)
}

/// A loop over every lane of a bus in one assignment: a copy from a bus
/// of the same layout (`a[k * 8 +: 8] = b[k * 8 +: 8];` is `a = b;`) or one
/// value to every lane (`a[k] = x;` is `a = {N{x}};`).
fn whole_bus(
    line: &str,
    k: &str,
    from: usize,
    to: usize,
    bus_width: &dyn Fn(&str) -> Option<usize>,
) -> Option<String> {
    // (A whole bus has no offset an enclosing loop could still take.)
    let line = line.replace(&format!(" + {ZERO}0"), "");
    let (lhs, rhs) = line.strip_suffix(';')?.split_once(" = ")?;
    let (a, sel) = lhs.split_once('[')?;
    let w = lane_width(sel, k)?;
    let full = |n: &str| {
        n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && bus_width(n) == Some(to * w)
    };
    if from != 0 || !full(a) {
        return None;
    }
    if let Some((b, sel_b)) = rhs.split_once('[') {
        if sel_b == sel && full(b) {
            return Some(format!("{a} = {b};"));
        }
    }
    if rhs.contains(k) || rhs.contains(ZERO) {
        return None;
    }
    let plain = rhs
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || "_[]: +".contains(c));
    let x = if plain || rhs.starts_with('(') && rhs.ends_with(')') {
        rhs.to_string()
    } else {
        format!("({rhs})")
    };
    Some(format!("{a} = {{{to}{{{x}}}}};"))
}

const KEYWORDS: &[&str] = &[
    "begin", "case", "default", "else", "end", "endcase", "for", "if", "signed", "unsigned",
];

/// The names a statement writes (assignment targets) and reads.
fn names_of(lines: &[Line], index: &str) -> (Vec<String>, Vec<String>) {
    let (mut w, mut r) = (vec![], vec![]);
    for (_, t) in lines {
        let toks = tokens(t.trim_start());
        let words: Vec<(usize, &str)> = toks
            .iter()
            .enumerate()
            .filter_map(|(k, x)| match x {
                Tok::Other(s)
                    if s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_' || c == '$')
                        && !KEYWORDS.contains(&s.as_str())
                        && s != index =>
                {
                    Some((k, s.as_str()))
                }
                _ => None,
            })
            .collect();
        // `target = ...;` or `target[...] = ...;`: the first word is written
        // (a line that opens with a keyword, `if (`, `for (`, has no word
        // there).
        let assigns = t.contains(" = ");
        for (n, (k, word)) in words.iter().enumerate() {
            if n == 0 && *k == 0 && assigns {
                w.push(word.to_string());
            } else {
                r.push(word.to_string());
            }
        }
    }
    (w, r)
}

/// A loop body cut into groups of statements that share no written name
/// (so each group can loop on its own, in any order), each group in its
/// order. One loop a group keeps Verilator's statement splitting and
/// unrolling limits out of the way of big lane loops. (The names are read
/// off the printed statements; a statement whose first line starts with
/// `end` goes with the one before, as when the lines were cut.)
fn independent_parts(body: Vec<Stmt>) -> Vec<Vec<Stmt>> {
    let mut stmts: Vec<(Vec<Stmt>, Vec<Line>)> = vec![];
    for s in body {
        let lines = print::lines(std::slice::from_ref(&s), 0);
        let opens = !lines.first().is_some_and(|l| l.1.starts_with("end"));
        match stmts.last_mut() {
            Some((ss, ls)) if !opens => {
                ss.push(s);
                ls.extend(lines);
            }
            _ => stmts.push((vec![s], lines)),
        }
    }
    let sets: Vec<(Vec<String>, Vec<String>)> =
        stmts.iter().map(|(_, ls)| names_of(ls, INDEX)).collect();
    let mut group: Vec<usize> = (0..stmts.len()).collect();
    fn root(g: &mut [usize], mut x: usize) -> usize {
        while g[x] != x {
            g[x] = g[g[x]];
            x = g[x];
        }
        x
    }
    for i in 0..stmts.len() {
        for j in i + 1..stmts.len() {
            let (wi, ri) = &sets[i];
            let (wj, rj) = &sets[j];
            let clash = wi.iter().any(|x| wj.contains(x) || rj.contains(x))
                || wj.iter().any(|x| ri.contains(x));
            if clash {
                let (a, b) = (root(&mut group, i), root(&mut group, j));
                group[a.max(b)] = a.min(b);
            }
        }
    }
    let mut parts: Vec<(usize, Vec<Stmt>)> = vec![];
    for (k, (s, _)) in stmts.into_iter().enumerate() {
        let g = root(&mut group, k);
        match parts.iter_mut().find(|(r, _)| *r == g) {
            Some((_, p)) => p.extend(s),
            None => parts.push((g, s)),
        }
    }
    parts.into_iter().map(|(_, p)| p).collect()
}

#[cfg(test)]
mod tests;
