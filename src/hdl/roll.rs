//! Replicated kernels as loops.
//!
//! A kernel `for` loop is lowered one iteration at a time (that keeps every
//! width, index check and read bit exact, see [`super::ir::Stmt::Unrolled`]);
//! the printer hands [`roll`] each iteration's lines, and it writes the loop
//! back as a Verilog `for` loop when its iterations differ only in bus
//! indices that are affine in the loop index. (It still compares the
//! iterations as printed text.)

use num_bigint::BigInt;

use super::lanes::follows_index;
use super::literal::fmt;

// ----- loops ---------------------------------------------------------------

/// The marker line opening a lowered loop (tests write loops this way).
#[cfg(test)]
const MARK: char = '\u{3}';

#[cfg(test)]
pub(crate) fn loop_begin(index: &str, from: usize, to: usize) -> String {
    format!("{MARK}loop {index} {from} {to}")
}

#[cfg(test)]
pub(crate) fn iteration(k: usize) -> String {
    format!("{MARK}iter {k}")
}

#[cfg(test)]
pub(crate) fn loop_end() -> String {
    format!("{MARK}end")
}

pub(crate) type Line = (usize, String);

/// Marked lines (tests write loops between markers) through [`roll`] and
/// [`finish`]: every marked loop rolled where it can be.
#[cfg(test)]
pub(crate) fn reroll(
    lines: Vec<Line>,
    var: &mut dyn FnMut(&str) -> String,
    bus_width: &dyn Fn(&str) -> Option<usize>,
    konst: &dyn Fn(&str) -> Option<(u64, usize)>,
) -> Vec<Line> {
    let mut ctx = Roll {
        var,
        bus_width,
        konst,
    };
    finish(reroll_marked(lines, &mut ctx))
}

/// The kernel's lines once every loop is rolled ([`roll`]): the zero offsets
/// kept for enclosing loops go.
pub(crate) fn finish(lines: Vec<Line>) -> Vec<Line> {
    lines
        .into_iter()
        .map(|(l, s)| {
            let s = s.replace(&format!(" + {ZERO}0"), "").replace(ZERO, "");
            (l, s)
        })
        .collect()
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

#[cfg(test)]
fn reroll_marked(lines: Vec<Line>, var: &mut Roll) -> Vec<Line> {
    let mut out = vec![];
    let mut it = lines.into_iter().peekable();
    while let Some(l) = it.next() {
        if let Some(head) = l.1.strip_prefix(MARK).and_then(|s| s.strip_prefix("loop ")) {
            let body = take_loop(&mut it);
            out.extend(roll_marked(l.0, head, body, var));
        } else {
            out.push(l);
        }
    }
    out
}

/// The lines of one loop up to its end marker, nested loops included.
#[cfg(test)]
fn take_loop(it: &mut std::iter::Peekable<std::vec::IntoIter<Line>>) -> Vec<Line> {
    let mut depth = 0;
    let mut body = vec![];
    for l in it.by_ref() {
        if l.1.starts_with(MARK) {
            if l.1[MARK.len_utf8()..].starts_with("loop ") {
                depth += 1;
            } else if l.1[MARK.len_utf8()..] == *"end" {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            }
        }
        body.push(l);
    }
    body
}

#[cfg(test)]
fn roll_marked(level: usize, head: &str, body: Vec<Line>, var: &mut Roll) -> Vec<Line> {
    let mut h = head.split(' ');
    let (index, from, to) = (
        h.next().unwrap_or("i").to_string(),
        h.next().and_then(|x| x.parse::<usize>().ok()).unwrap_or(0),
        h.next().and_then(|x| x.parse::<usize>().ok()).unwrap_or(0),
    );
    // Split into iterations (nested markers stay inside an iteration).
    let mut iters: Vec<(i64, Vec<Line>)> = vec![];
    let mut depth = 0;
    for l in body {
        if let Some(rest) = l.1.strip_prefix(MARK) {
            if depth == 0 {
                if let Some(k) = rest.strip_prefix("iter ") {
                    iters.push((k.parse().unwrap_or(0), vec![]));
                    continue;
                }
            }
            if rest.starts_with("loop ") {
                depth += 1;
            } else if rest == "end" {
                depth -= 1;
            }
        }
        if let Some(last) = iters.last_mut() {
            last.1.push(l);
        }
    }
    let iters: Vec<(i64, Vec<Line>)> = iters
        .into_iter()
        .map(|(k, ls)| (k, reroll_marked(ls, var)))
        .collect();
    roll(level, &index, from, to, iters, var)
}

/// One loop of the kernel at `level`, given its iterations' lines (their
/// own loops rolled already): a Verilog `for` where the iterations differ
/// only in affine bus indices (or in constants that follow the index, see
/// [`index_constant`]), else the iterations one after the other. The lines
/// may keep zero offsets for enclosing loops until [`finish`].
pub(crate) fn roll(
    level: usize,
    index: &str,
    from: usize,
    to: usize,
    iters: Vec<(i64, Vec<Line>)>,
    var: &mut Roll,
) -> Vec<Line> {
    if iters.len() >= 2 && iters.iter().all(|(_, ls)| !ls.is_empty()) {
        if let Some(lines) = unify(&iters, index, from, to, level, var) {
            return lines;
        }
    }
    iters.into_iter().flat_map(|(_, ls)| ls).collect()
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

fn unify(
    iters: &[(i64, Vec<Line>)],
    index: &str,
    from: usize,
    to: usize,
    level: usize,
    var: &mut Roll,
) -> Option<Vec<Line>> {
    let first = &iters[0].1;
    if iters.iter().any(|(_, ls)| ls.len() != first.len()) {
        return None;
    }
    let toks: Vec<Vec<Vec<Tok>>> = iters
        .iter()
        .map(|(_, ls)| ls.iter().map(|(_, s)| tokens(s)).collect())
        .collect();
    // The index's name is taken only for a loop that rolls.
    let name = INDEX.to_string();
    let mut body = vec![];
    for (n, (lvl, _)) in first.iter().enumerate() {
        if iters.iter().any(|(_, ls)| ls[n].0 != *lvl) {
            return None;
        }
        let t0 = &toks[0][n];
        if toks.iter().any(|t| t[n].len() != t0.len()) {
            return None;
        }
        let free = variable_positions(t0);
        let mut text = String::new();
        for (p, tok) in t0.iter().enumerate() {
            let same = toks.iter().all(|t| match (&t[n][p], tok) {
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
                    .zip(iters)
                    .map(|(t, (k, _))| match &t[n][p] {
                        Tok::Other(s) => (var.konst)(s).map(|(v, w)| (*k, v, w)),
                        Tok::Int(..) => None,
                    })
                    .collect::<Option<_>>()?;
                text.push_str(&index_constant(&consts, &name)?);
                continue;
            };
            if !free[p] {
                return None;
            }
            let vals: Vec<(i64, i64)> = toks
                .iter()
                .zip(iters)
                .map(|(t, (k, _))| match t[n][p] {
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
            let next = (p + 1..t0.len())
                .find(|&q| !matches!(&t0[q], Tok::Other(s) if s.trim().is_empty()));
            let (prev, next) = (neighbour(prev), neighbour(next));
            if let Some((a, b)) = affine_fit(&vals) {
                text.push_str(&affine(a, b, &name, prev, next));
            } else {
                // A group of lanes' copy (`stall[l / 4]`): `k / d + b`.
                let (d, b) = quotient_fit(&vals)?;
                text.push_str(&quotient(d, b, &name, prev, next));
            }
        }
        body.push((lvl + 1, text));
    }
    let mut out = vec![];
    let mut name: Option<String> = None;
    for part in independent_parts(body, level + 1, INDEX) {
        if let [(_, line)] = &part[..] {
            let whole = whole_bus(line, INDEX, from, to, var.bus_width);
            if let Some(copy) = whole {
                out.push((level, copy));
                continue;
            }
        }
        let name = name.get_or_insert_with(|| (var.var)(index)).clone();
        out.push((
            level,
            format!("for ({name} = {from}; {name} < {to}; {name} = {name} + 1) begin"),
        ));
        out.extend(part.into_iter().map(|(l, t)| (l, t.replace(INDEX, &name))));
        out.push((level, "end".to_string()));
    }
    Some(out)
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
/// unrolling limits out of the way of big lane loops.
fn independent_parts(body: Vec<Line>, base: usize, index: &str) -> Vec<Vec<Line>> {
    // Statements: a line at the base level starts one, unless it closes one.
    let mut stmts: Vec<Vec<Line>> = vec![];
    for l in body {
        let opens = l.0 == base && !l.1.trim_start().starts_with("end");
        match stmts.last_mut() {
            Some(s) if !opens => s.push(l),
            _ => stmts.push(vec![l]),
        }
    }
    let sets: Vec<(Vec<String>, Vec<String>)> = stmts.iter().map(|s| names_of(s, index)).collect();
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
    let mut parts: Vec<(usize, Vec<Line>)> = vec![];
    for (k, s) in stmts.into_iter().enumerate() {
        let g = root(&mut group, k);
        match parts.iter_mut().find(|(r, _)| *r == g) {
            Some((_, p)) => p.extend(s),
            None => parts.push((g, s)),
        }
    }
    parts.into_iter().map(|(_, p)| p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rerolled with names as they are and no constants.
    pub(super) fn reroll_plain(v: Vec<Line>) -> Vec<Line> {
        reroll(
            v,
            &mut |i: &str| i.to_string(),
            &|_: &str| None,
            &|_: &str| None,
        )
    }

    fn run(lines: &[(usize, &str)]) -> Vec<String> {
        let v: Vec<Line> = lines.iter().map(|(l, s)| (*l, s.to_string())).collect();
        reroll_plain(v)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect()
    }

    #[test]
    fn affine_bus_indices_roll_and_anything_else_unrolls() {
        let rolled = run(&[
            (2, &loop_begin("l", 0, 3)),
            (2, &iteration(0)),
            (2, "x[0 +: 8] = a[8 +: 8] & e[2];"),
            (2, &iteration(1)),
            (2, "x[8 +: 8] = a[16 +: 8] & e[1];"),
            (2, &iteration(2)),
            (2, "x[16 +: 8] = a[24 +: 8] & e[0];"),
            (2, &loop_end()),
        ]);
        assert_eq!(
            rolled,
            [
                "2:for (l = 0; l < 3; l = l + 1) begin",
                "3:x[l * 8 +: 8] = a[l * 8 + 8 +: 8] & e[2 - l];",
                "2:end"
            ]
        );
        // A literal or a name that changes, or a [hi:lo] range: unrolled.
        for (a, b) in [
            ("x[0] = 8'd0;", "x[1] = 8'd1;"),
            ("x_0 = y;", "x_1 = y;"),
            ("x[7:0] = y;", "x[15:8] = y;"),
        ] {
            let out = run(&[
                (2, &loop_begin("l", 0, 2)),
                (2, &iteration(0)),
                (2, a),
                (2, &iteration(1)),
                (2, b),
                (2, &loop_end()),
            ]);
            assert_eq!(out, [format!("2:{a}"), format!("2:{b}")]);
        }
    }

    #[test]
    fn an_index_of_a_group_of_lanes_rolls_as_a_quotient() {
        let mut v = vec![(2, loop_begin("l", 0, 8))];
        for l in 0..8 {
            v.push((2, iteration(l)));
            v.push((2, format!("en[{l}] = g_en[{}];", l / 4 + 1)));
        }
        v.push((2, loop_end()));
        let v: Vec<(usize, &str)> = v.iter().map(|(l, s)| (*l, s.as_str())).collect();
        assert_eq!(
            run(&v),
            [
                "2:for (l = 0; l < 8; l = l + 1) begin",
                "3:en[l] = g_en[l / 4 + 1];",
                "2:end"
            ]
        );
        // Neither affine nor a quotient: unrolled.
        let out = run(&[
            (2, &loop_begin("l", 0, 3)),
            (2, &iteration(0)),
            (2, "x[0] = y[0];"),
            (2, &iteration(1)),
            (2, "x[1] = y[0];"),
            (2, &iteration(2)),
            (2, "x[2] = y[2];"),
            (2, &loop_end()),
        ]);
        assert_eq!(out.len(), 3, "{out:?}");
    }

    #[test]
    fn nested_loops_roll_inside_out() {
        let mut v = vec![(2, loop_begin("l", 0, 2))];
        for l in 0..2 {
            v.push((2, iteration(l)));
            v.push((2, loop_begin("k", 0, 2)));
            for k in 0..2 {
                v.push((2, iteration(k)));
                v.push((2, format!("r[{} +: 4] = w[{}];", (l * 2 + k) * 4, l)));
            }
            v.push((2, loop_end()));
        }
        v.push((2, loop_end()));
        let out: Vec<String> = reroll_plain(v)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect();
        assert_eq!(
            out,
            [
                "2:for (l = 0; l < 2; l = l + 1) begin",
                "3:for (k = 0; k < 2; k = k + 1) begin",
                "4:r[k * 4 + l * 8 +: 4] = w[l];",
                "3:end",
                "2:end"
            ]
        );
    }
}

#[cfg(test)]
mod index_tests {
    use super::*;

    /// One line an iteration of a loop `k` over `from..from + lines.len()`,
    /// rolled with the constants `s_*` (0, 1, 2, ...: their suffix), `d_*`
    /// (9, 8, ...), `o_*` (1, 2, ...), `p_*` (1, 2, 4, 8) and `w_*` (their
    /// suffix, 2 bits), all 6 bits wide but `w_*`.
    fn roll_consts(from: usize, lines: &[String]) -> Vec<String> {
        let mut v = vec![(2, loop_begin("k", from, from + lines.len()))];
        for (n, l) in lines.iter().enumerate() {
            v.push((2, iteration(from + n)));
            v.push((2, l.clone()));
        }
        v.push((2, loop_end()));
        let konst = |name: &str| -> Option<(u64, usize)> {
            let (stem, k) = name.split_once('_')?;
            let k: u64 = k.parse().ok()?;
            match stem {
                "s" => Some((k, 6)),
                "d" => Some((9 - k, 6)),
                "o" => Some((k + 1, 6)),
                "p" => Some((1 << k, 6)),
                "w" => Some((k, 2)),
                _ => None,
            }
        };
        reroll(v, &mut |i: &str| i.to_string(), &|_: &str| None, &konst)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect()
    }

    #[test]
    fn constants_that_follow_the_index_are_written_from_it() {
        let lines = |f: &dyn Fn(usize) -> String| (0..4).map(f).collect::<Vec<_>>();
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("e[{k}] = a == s_{k};"))),
            [
                "2:for (k = 0; k < 4; k = k + 1) begin",
                "3:e[k] = a == k[5:0];",
                "2:end"
            ]
        );
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("x[{k}] = a >> d_{k};")))[1],
            "3:x[k] = a >> (6'd9 - k[5:0]);"
        );
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("x[{k}] = a + o_{k};")))[1],
            "3:x[k] = a + (k[5:0] + 6'd1);"
        );
        // The index's own constants from 1, and the index less one.
        let from_one: Vec<String> = (1..4)
            .map(|k| format!("x[{k}] = s_{k} + o_{};", k - 1))
            .collect();
        assert_eq!(roll_consts(1, &from_one)[1], "3:x[k] = k[5:0] + k[5:0];");
        let less: Vec<String> = (1..4).map(|k| format!("x[{k}] = s_{};", k - 1)).collect();
        assert_eq!(roll_consts(1, &less)[1], "3:x[k] = (k[5:0] - 6'd1);");
        // Not the index: values that do not follow it, a select of the
        // constant, or an index the constant's width does not hold.
        for (from, l) in [
            (0, lines(&|k| format!("x[{k}] = a & p_{k};"))),
            (0, lines(&|k| format!("x[{k}] = s_{k}[0];"))),
            (
                2,
                (2..6).map(|k| format!("x[{k}] = w_{};", k - 2)).collect(),
            ),
        ] {
            let out = roll_consts(from, &l);
            assert_eq!(out.len(), l.len(), "{out:?}");
        }
    }

    #[test]
    fn statements_writing_one_name_stay_in_one_loop() {
        // `c_x` is written by the second and third statements: one loop,
        // in their order (the third's value last), though only the first
        // and third share a name otherwise.
        let mut v = vec![(2, loop_begin("k", 0, 2))];
        for k in 0..2 {
            v.push((2, iteration(k)));
            v.push((2, format!("t[{k}] = a[{k}];")));
            v.push((2, format!("c_x[{k}] = e[{k}];")));
            v.push((2, format!("c_x[{k}] = t[{k}];")));
        }
        v.push((2, loop_end()));
        let out: Vec<String> = super::tests::reroll_plain(v)
            .into_iter()
            .map(|(_, s)| s)
            .collect();
        assert_eq!(
            out,
            [
                "for (k = 0; k < 2; k = k + 1) begin",
                "t[k] = a[k];",
                "c_x[k] = e[k];",
                "c_x[k] = t[k];",
                "end"
            ]
        );
    }
}

#[cfg(test)]
mod copy_tests {
    use super::*;

    #[test]
    fn a_loop_copying_every_lane_is_one_assignment() {
        assert_eq!(
            whole_bus("va_d[k] = va_q[k];", "k", 0, 6, &|_| Some(6)),
            Some("va_d = va_q;".into())
        );
        assert_eq!(
            whole_bus(
                "x_d[k * 16 + \u{4}0 +: 16] = x_q[k * 16 + \u{4}0 +: 16];",
                "k",
                0,
                6,
                &|_| Some(96)
            ),
            Some("x_d = x_q;".into())
        );
        // not every lane, or another lane
        assert_eq!(whole_bus("a[k] = b[k];", "k", 1, 6, &|_| Some(6)), None);
        assert_eq!(whole_bus("a[k] = b[k];", "k", 0, 5, &|_| Some(6)), None);
        assert_eq!(whole_bus("a[k] = b[k + 1];", "k", 0, 6, &|_| Some(6)), None);
        // one value to every lane
        assert_eq!(
            whole_bus("a[k * 25 +: 25] = $signed(x);", "k", 0, 4, &|_| Some(100)),
            Some("a = {4{($signed(x))}};".into())
        );
        assert_eq!(
            whole_bus("a[k] = b == c;", "k", 0, 4, &|_| Some(4)),
            Some("a = {4{(b == c)}};".into())
        );
        assert_eq!(
            whole_bus("a[k] = en;", "k", 0, 4, &|_| Some(4)),
            Some("a = {4{en}};".into())
        );
        assert_eq!(whole_bus("a[k] = b[k] & c;", "k", 0, 4, &|_| Some(4)), None);
    }
}
