//! One parameterised module for bodies that differ only in numbers.
//!
//! After deduplication by text, a design still holds one module per distinct
//! width or constant: a delay line of depth 6 and one of depth 22, a DSP stage
//! at 18x14 and one at 18x12. Here modules whose texts are equal except for
//! decimal numbers become one module; each number that differs between them
//! becomes a `parameter`, and every instance passes its own values
//! (`#(.DEPTH(22))`). Sized literals (`8'h3f`) and comments are compared as
//! whole words, so a module whose literals depend on a width stays its own.
//!
//! Parameters are named from where they first occur:
//! - `localparam integer DEPTH = 6;` becomes `parameter integer DEPTH = 6`
//!   (the localparam line goes);
//! - a declared width `[7:0] data` becomes `[DATA_W-1:0]` with `DATA_W = 8`;
//! - an array `mem [0:1279]` becomes `[0:MEM_DEPTH-1]`;
//! - a value passed on to a child, `.DEPTH(6)`, keeps the child's name;
//! - a select `x[11:4]` gives `X_HI`, `X_LO` (`X_BIT` for `x[3]`), a
//!   replication count `REPEAT`;
//! - any other number is `N<k>`.
//!
//! Positions that carry the same values in every member share one parameter.

use std::collections::{BTreeMap, BTreeSet};

#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Tok {
    Num(u64),
    Text(String),
}

impl Tok {
    fn text(&self) -> Option<&str> {
        match self {
            Tok::Text(t) => Some(t),
            Tok::Num(_) => None,
        }
    }
    fn is_space(&self) -> bool {
        matches!(self, Tok::Text(t) if t.chars().all(char::is_whitespace))
    }
}

/// Splits Verilog text into numbers and everything else. Identifiers, sized
/// literals and `//` comments are single words.
pub(crate) fn tokenize(s: &str) -> Vec<Tok> {
    let b = s.as_bytes();
    let mut out = vec![];
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c.is_ascii_digit() {
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'_') {
                i += 1;
            }
            if b.get(i) == Some(&b'\'') {
                // A sized literal: width, base, digits.
                i += 1;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'?')
                {
                    i += 1;
                }
            } else if let Ok(v) = s[start..i].parse::<u64>() {
                out.push(Tok::Num(v));
                continue;
            }
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'$') {
                i += 1;
            }
        } else if c.is_ascii_whitespace() {
            while i < b.len() && b[i].is_ascii_whitespace() {
                i += 1;
            }
        } else {
            // One character (UTF-8 safe: advance to the next boundary).
            i += 1;
            while i < b.len() && !s.is_char_boundary(i) {
                i += 1;
            }
        }
        out.push(Tok::Text(s[start..i].to_string()));
    }
    out
}

/// The text with every number replaced by one marker: equal keys mean the
/// texts differ in numbers only.
pub(crate) fn shape_key(toks: &[Tok]) -> String {
    let mut k = String::new();
    for t in toks {
        match t {
            Tok::Num(_) => k.push('\u{3}'),
            Tok::Text(s) => k.push_str(s),
        }
    }
    k
}

fn numbers(toks: &[Tok]) -> Vec<(usize, u64)> {
    toks.iter()
        .enumerate()
        .filter_map(|(i, t)| match t {
            Tok::Num(v) => Some((i, *v)),
            _ => None,
        })
        .collect()
}

/// An unsigned sized literal `W'<base><digits>`: its width and value (None
/// for signed or over-64-bit literals).
fn sized_literal(t: &str) -> Option<(u64, u64)> {
    let lit = super::literal::parse_text(t).ok()?;
    Some((lit.width as u64, u64::try_from(lit.value).ok()?))
}

// The pieces of the width-generic forms, written by [`width_generic`] and
// recognised by [`context`]: `~({W{1'b1}} << K)` and `{W{1'b0}}`.
const ONES_OPEN: &str = "~({";
const ONES_SHIFT: &str = "{1'b1}} << ";
const ZERO_OPEN: &str = "{";
const ZERO_CLOSE: &str = "{1'b0}}";

fn text_tok(s: &str) -> Tok {
    Tok::Text(s.to_string())
}

/// The same module with its sized literals written so that their widths and
/// values are numbers (which [`merge`] can turn into parameters): Verilog
/// cannot size `8'd0` by a parameter, but `{8{1'b0}}` it can. Applied only
/// to modules that differ in such literals, so every other module keeps the
/// plain form. The rewrites keep every value and width:
/// - an unsigned zero of W >= 2 bits is `{W{1'b0}}`;
/// - `localparam [n:0] name = <literal>;` takes the value as a plain decimal
///   (below 2^31; the declared range sizes it), a `*mask*` of K ones as
///   `~({W{1'b1}} << K)`;
/// - a 1-bit `localparam name = 1'b1;` is `localparam [0:0] name = 1;`.
pub(crate) fn width_generic(toks: &[Tok]) -> Vec<Tok> {
    let words: Vec<usize> = (0..toks.len()).filter(|&i| !toks[i].is_space()).collect();
    let word = |k: usize| words.get(k).and_then(|&i| toks[i].text());
    let num = |k: usize| match words.get(k).map(|&i| &toks[i]) {
        Some(Tok::Num(v)) => Some(*v),
        _ => None,
    };
    // Token index -> replacement tokens.
    let mut replace: BTreeMap<usize, Vec<Tok>> = BTreeMap::new();
    for (k, &i) in words.iter().enumerate() {
        let Some((width, v)) = toks[i].text().and_then(sized_literal) else {
            continue;
        };
        // `localparam [n:0] name = lit ;` or `localparam name = lit ;`
        let assigned = k >= 3 && word(k + 1) == Some(";") && word(k - 1) == Some("=");
        let name = word(k.wrapping_sub(2)).unwrap_or_default().to_string();
        let ranged = assigned
            && k >= 8
            && word(k - 8) == Some("localparam")
            && word(k - 7) == Some("[")
            && num(k - 6) == Some(width - 1)
            && word(k - 5) == Some(":")
            && num(k - 4) == Some(0)
            && word(k - 3) == Some("]");
        let bit = assigned && word(k - 3) == Some("localparam") && width == 1;
        if !ranged && !bit {
            if v == 0 && width >= 2 {
                replace.insert(
                    i,
                    vec![text_tok(ZERO_OPEN), Tok::Num(width), text_tok(ZERO_CLOSE)],
                );
            }
        } else if bit {
            // `localparam` `name` -> `localparam [0:0] name`.
            replace.insert(
                words[k - 2],
                vec![text_tok("[0:0]"), text_tok(" "), text_tok(&name)],
            );
            replace.insert(i, vec![Tok::Num(v)]);
        } else if ranged {
            let ones = (v + 1).is_power_of_two() && v > 0;
            if name.contains("mask") && ones {
                let bits = u64::from((v + 1).trailing_zeros());
                replace.insert(
                    i,
                    vec![
                        text_tok(ONES_OPEN),
                        Tok::Num(width),
                        text_tok(ONES_SHIFT),
                        Tok::Num(bits),
                        text_tok(")"),
                    ],
                );
            } else if v < 1 << 31 {
                replace.insert(i, vec![Tok::Num(v)]);
            }
        }
    }
    let mut out = vec![];
    for (i, t) in toks.iter().enumerate() {
        match replace.remove(&i) {
            Some(r) => out.extend(r),
            None => out.push(t.clone()),
        }
    }
    out
}

/// A parameter of a merged module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Param {
    pub name: String,
    /// Its declared range (`[5:0]`) where it sets a ranged localparam (an
    /// `integer` there would be 32 bits wide), else None: `integer`.
    pub range: Option<String>,
    /// Its value in each member, in member order.
    pub values: Vec<u64>,
}

/// Where a differing number stands, from the words around it.
enum Context {
    /// `localparam integer NAME = n;` spanning tokens `from..to` (with the
    /// line's indentation and newline).
    LocalParam {
        name: String,
        from: usize,
        to: usize,
    },
    /// `[n:0] name`: a declared width, so the parameter is `n + 1`.
    Width {
        name: String,
    },
    /// `.NAME(n)`: passed on to a child.
    Passed {
        name: String,
    },
    /// `x [0:n]`: an array of `n + 1` words.
    Depth {
        name: String,
    },
    /// A select or a replication count, named after what it selects.
    Named {
        name: String,
    },
    /// A localparam's value or mask length: named after the localparam and
    /// never shared with another position that happens to carry the same
    /// values (`kv` is not `SIP_MASK_BITS`).
    Own {
        name: String,
        /// For a value (not a mask length): the token index of its
        /// localparam's high bound, or None for `[0:0]`.
        value_of: Option<Option<usize>>,
    },
    Other,
}

fn context(toks: &[Tok], at: usize) -> Context {
    let words: Vec<usize> = (0..toks.len()).filter(|&i| !toks[i].is_space()).collect();
    let Some(w) = words.iter().position(|&i| i == at) else {
        return Context::Other;
    };
    let word = |k: isize| -> Option<&str> {
        let j = w as isize + k;
        if j < 0 {
            return None;
        }
        words.get(j as usize).and_then(|&i| toks[i].text())
    };
    let is_zero = |k: isize| {
        let j = w as isize + k;
        j >= 0 && words.get(j as usize).map(|&i| &toks[i]) == Some(&Tok::Num(0))
    };
    if word(-4) == Some("localparam")
        && word(-3) == Some("integer")
        && word(-1) == Some("=")
        && word(1) == Some(";")
    {
        let name = word(-2).unwrap_or_default().to_string();
        // From the indentation before `localparam` to the newline after `;`.
        let mut from = words[w - 4];
        if from > 0 && toks[from - 1].is_space() {
            from -= 1;
        }
        let semi = words[w + 1];
        let to = semi + 1;
        return Context::LocalParam { name, from, to };
    }
    if word(-1) == Some("[") && word(1) == Some(":") && is_zero(2) && word(3) == Some("]") {
        let decl = matches!(
            word(-2),
            Some("wire" | "reg" | "signed" | "input" | "output" | "inout" | "localparam")
        );
        if decl {
            if let Some(name) = word(4) {
                if name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
                    return Context::Width {
                        name: format!("{}_W", name.to_ascii_uppercase()),
                    };
                }
            }
        }
    }
    if word(-2).is_some() && word(-1) == Some("(") && word(-3) == Some(".") && word(1) == Some(")")
    {
        return Context::Passed {
            name: word(-2).unwrap_or_default().to_string(),
        };
    }
    let upper = |k: isize| word(k).map(str::to_ascii_uppercase);
    // The forms of [`width_generic`]: `localparam [n:0] name = v;`,
    // `~({W{1'b1}} << K)` and `{W{1'b0}}`.
    let ident =
        |k: isize| word(k).filter(|a| a.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'));
    if word(-1) == Some("=") && word(1) == Some(";") && matches!(word(-3), Some("]" | "[0:0]")) {
        if let Some(n) = ident(-2) {
            // `[ hi : 0 ] name = v ;`: hi is 6 words before v.
            let hi = if word(-3) == Some("]") {
                words.get(w.wrapping_sub(6)).copied()
            } else {
                None
            };
            return Context::Own {
                name: n.to_ascii_uppercase(),
                value_of: Some(hi),
            };
        }
    }
    match (word(-1), word(1)) {
        (Some(ONES_OPEN), _) if word(-2) == Some("=") => {
            if let Some(n) = ident(-3) {
                return Context::Named {
                    name: format!("{}_W", n.to_ascii_uppercase()),
                };
            }
        }
        (Some(ONES_SHIFT), Some(")")) if word(-3) == Some(ONES_OPEN) => {
            if let Some(n) = ident(-5) {
                return Context::Own {
                    value_of: None,
                    name: format!("{}_BITS", n.to_ascii_uppercase()),
                };
            }
        }
        (Some(ZERO_OPEN), Some(ZERO_CLOSE)) => {
            return Context::Named {
                name: "ZERO_W".into(),
            }
        }
        _ => {}
    }
    // `mem [0:n]`: an array of n + 1 words.
    if word(-1) == Some(":") && is_zero(-2) && word(-3) == Some("[") && word(1) == Some("]") {
        if let Some(a) = upper(-4) {
            return Context::Depth {
                name: format!("{a}_DEPTH"),
            };
        }
    }
    // Selects: `x[n:m]`, `x[n]`.
    let named = |suffix: &str, k: isize| {
        upper(k)
            .filter(|a| a.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
            .map(|a| Context::Named {
                name: format!("{a}_{suffix}"),
            })
    };
    let found = match (word(-1), word(1)) {
        (Some("["), Some(":")) => named("HI", -2),
        (Some(":"), Some("]")) if word(-3) == Some("[") => named("LO", -4),
        (Some("["), Some("]")) => named("BIT", -2),
        (Some("{"), Some("{")) => Some(Context::Named {
            name: "REPEAT".into(),
        }),
        _ => None,
    };
    found.unwrap_or(Context::Other)
}

/// One merged module: its text after `module <name>` and its parameters.
pub(crate) struct Merged {
    pub body: String,
    pub params: Vec<Param>,
}

/// Merges `members` (token lists with equal [`shape_key`]s) into one body.
/// With one member, or no differing number, the body is member 0's text.
pub(crate) fn merge(members: &[Vec<Tok>]) -> Merged {
    let nums: Vec<Vec<(usize, u64)>> = members.iter().map(|t| numbers(t)).collect();
    let first = &members[0];
    // Names in use, except a child's parameter names (`.D_W(8)`): passing
    // `.D_W(D_W)` on is the usual form.
    let mut taken: BTreeSet<String> = BTreeSet::new();
    let mut prev: Option<&str> = None;
    for t in first.iter().filter(|t| !t.is_space()) {
        if let Some(x) = t.text() {
            let ident = x.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
            if ident && prev != Some(".") {
                taken.insert(x.to_string());
            }
        }
        prev = t.text();
    }
    let mut params: Vec<Param> = vec![];
    // Value parameters and their localparam's high bound (see Param::range).
    let mut ranges: Vec<(usize, Option<usize>)> = vec![];
    // The parameter of each value vector (shared by positions).
    let mut by_values: BTreeMap<(Vec<u64>, Option<String>), usize> = BTreeMap::new();
    // Replacement text per token index of member 0.
    let mut replace: BTreeMap<usize, String> = BTreeMap::new();
    let mut drop: Vec<(usize, usize)> = vec![];
    let mut others = 0usize;
    // The differing positions with their contexts. A `localparam integer`
    // is named first, so a width elsewhere with the same values (`[7:0] d`
    // beside `localparam integer D_W = 8;`) takes the localparam's name.
    let mut positions: Vec<(usize, Context, Vec<u64>, bool)> = vec![];
    for p in 0..nums[0].len() {
        let raw: Vec<u64> = nums.iter().map(|n| n[p].1).collect();
        if raw.iter().all(|&v| v == raw[0]) {
            continue;
        }
        let at = nums[0][p].0;
        let ctx = context(first, at);
        let width = matches!(ctx, Context::Width { .. } | Context::Depth { .. });
        let values: Vec<u64> = if width {
            raw.iter().map(|v| v + 1).collect()
        } else {
            raw
        };
        positions.push((at, ctx, values, width));
    }
    // Localparams first, then the other named positions, and selects,
    // replication counts and other numbers last: those may be written as
    // an expression of the parameters named before them (`x[D_W-1]`).
    // The widths of the body's own signals count as the latter (`reg
    // [A_W+B_W-1:0] m_q`), the ports' as the former.
    let ports_end = first
        .iter()
        .position(|t| t.text() == Some(")"))
        .unwrap_or(0);
    let rank = |c: &Context, at: usize| match c {
        Context::LocalParam { .. } => 0,
        Context::Named { .. } | Context::Other => 2,
        Context::Width { .. } if at > ports_end => 2,
        _ => 1,
    };
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by_key(|&i| rank(&positions[i].1, positions[i].0));
    // Parameters an expression may use: a localparam's, a width's, a depth's
    // or a child's (never a localparam's value, nor one derived itself).
    let mut bases: Vec<usize> = vec![];
    // Token index of each parameter's first position, to list them in text order.
    let mut first_at: Vec<usize> = vec![];
    for i in order {
        let (at, ctx, values, width) = &positions[i];
        let own = match ctx {
            Context::Own { name, .. } => Some(name.clone()),
            _ => None,
        };
        let k = match by_values.get(&(values.clone(), own.clone())) {
            Some(&k) => k,
            None => {
                // A width is derived as its high bound (`A_W+B_W-1`).
                let bound: Vec<u64> = values.iter().map(|v| v - u64::from(*width)).collect();
                let found = (rank(ctx, *at) == 2)
                    .then(|| derived(&bound, &params, &bases))
                    .flatten();
                if let Some((expr, two_terms)) = found {
                    let repeat = matches!(ctx, Context::Named { name } if name == "REPEAT");
                    let text = if repeat && two_terms {
                        format!("({expr})")
                    } else {
                        expr
                    };
                    replace.insert(*at, text);
                    continue;
                }
                let (wanted, dropped) = match ctx {
                    Context::LocalParam { name, from, to } => (name.clone(), Some((*from, *to))),
                    Context::Width { name }
                    | Context::Passed { name }
                    | Context::Depth { name }
                    | Context::Named { name }
                    | Context::Own { name, .. } => (name.clone(), None),
                    Context::Other => {
                        others += 1;
                        (format!("N{others}"), None)
                    }
                };
                let name = match dropped {
                    // The localparam's own name becomes the parameter.
                    Some(span) => {
                        drop.push(span);
                        wanted
                    }
                    None => unique(&mut taken, &wanted),
                };
                taken.insert(name.clone());
                if let Context::Own {
                    value_of: Some(hi), ..
                } = ctx
                {
                    ranges.push((params.len(), *hi));
                }
                if !matches!(
                    ctx,
                    Context::Own { .. } | Context::Named { .. } | Context::Other
                ) {
                    bases.push(params.len());
                }
                params.push(Param {
                    name,
                    range: None,
                    values: values.clone(),
                });
                first_at.push(*at);
                by_values.insert((values.clone(), own), params.len() - 1);
                params.len() - 1
            }
        };
        first_at[k] = first_at[k].min(*at);
        let name = &params[k].name;
        replace.insert(
            *at,
            if *width {
                format!("{name}-1")
            } else {
                name.clone()
            },
        );
    }
    // A value parameter takes its localparam's range, as written after the
    // replacements (the bound may be a width parameter itself).
    for (k, hi) in ranges {
        let hi = match hi {
            None => "0".to_string(),
            Some(at) => match (replace.get(&at), &first[at]) {
                (Some(r), _) => r.clone(),
                (None, Tok::Num(v)) => v.to_string(),
                (None, Tok::Text(t)) => t.clone(),
            },
        };
        params[k].range = Some(format!("[{hi}:0]"));
    }
    let mut listed: Vec<(usize, Param)> = first_at.into_iter().zip(params).collect();
    listed.sort_by_key(|(at, _)| *at);
    let params: Vec<Param> = listed.into_iter().map(|(_, p)| p).collect();
    let mut body = String::new();
    let mut i = 0;
    while i < first.len() {
        if let Some(&(_, to)) = drop.iter().find(|(from, _)| *from == i) {
            i = to;
            continue;
        }
        match (&first[i], replace.get(&i)) {
            (_, Some(r)) => body.push_str(r),
            (Tok::Num(v), None) => body.push_str(&v.to_string()),
            (Tok::Text(t), None) => body.push_str(t),
        }
        i += 1;
    }
    Merged { body, params }
}

/// `values` as an expression of the parameters `bases` (indices into
/// `params`) in every member: `P+k` or `P+Q+k` (|k| <= 2), else `P-Q+k`
/// or `P-Q-R+k` (|k| <= 1); with whether it has more than one term. The first
/// form found wins.
fn derived(values: &[u64], params: &[Param], bases: &[usize]) -> Option<(String, bool)> {
    let v: Vec<i64> = values.iter().map(|&x| x as i64).collect();
    let of = |k: usize| -> Vec<i64> { params[k].values.iter().map(|&x| x as i64).collect() };
    let offset = |d: Vec<i64>| -> Option<i64> {
        let k = d[0];
        d.iter().all(|&x| x == k).then_some(k)
    };
    let tail = |k: i64| match k {
        0 => String::new(),
        k if k > 0 => format!("+{k}"),
        k => format!("{k}"),
    };
    for &p in bases {
        let pv = of(p);
        if let Some(k) = offset(v.iter().zip(&pv).map(|(a, b)| a - b).collect()) {
            if k != 0 && k.abs() <= 2 {
                return Some((format!("{}{}", params[p].name, tail(k)), false));
            }
        }
    }
    for &p in bases {
        for &q in bases {
            if p == q {
                continue;
            }
            let (pv, qv) = (of(p), of(q));
            let diff = v
                .iter()
                .zip(pv.iter().zip(&qv))
                .map(|(a, (b, c))| a - (b - c));
            if let Some(k) = offset(diff.collect()) {
                if k.abs() <= 1 {
                    let (a, b) = (&params[p].name, &params[q].name);
                    return Some((format!("{a}-{b}{}", tail(k)), true));
                }
            }
            let sum = v
                .iter()
                .zip(pv.iter().zip(&qv))
                .map(|(a, (b, c))| a - (b + c));
            if let Some(k) = offset(sum.collect()) {
                if k.abs() <= 2 && p < q {
                    let (a, b) = (&params[p].name, &params[q].name);
                    return Some((format!("{a}+{b}{}", tail(k)), true));
                }
            }
        }
    }
    // `P-Q-R+k`: a count that fills a width past the sum of two others.
    for &p in bases {
        for &q in bases {
            for &r in bases {
                if p == q || p == r || q >= r {
                    continue;
                }
                let (pv, qv, rv) = (of(p), of(q), of(r));
                let diff = (0..v.len()).map(|m| v[m] - (pv[m] - qv[m] - rv[m]));
                if let Some(k) = offset(diff.collect()) {
                    if k.abs() <= 1 {
                        let (a, b, c) = (&params[p].name, &params[q].name, &params[r].name);
                        return Some((format!("{a}-{b}-{c}{}", tail(k)), true));
                    }
                }
            }
        }
    }
    None
}

fn unique(taken: &mut BTreeSet<String>, want: &str) -> String {
    if !taken.contains(want) {
        return want.to_string();
    }
    (2..)
        .map(|k| format!("{want}_{k}"))
        .find(|n| !taken.contains(n))
        .unwrap_or_default()
}

/// `#(.A(1), .B(2))` as written before an instance name (empty without
/// parameters): on the instance's line when it is short, one parameter a
/// line otherwise.
pub(crate) fn overrides(params: &[Param], member: usize) -> String {
    if params.is_empty() {
        return String::new();
    }
    let each: Vec<String> = params
        .iter()
        .map(|p| format!(".{}({})", p.name, p.values[member]))
        .collect();
    let line = format!(" #({})", each.join(", "));
    if line.len() <= 48 {
        return line;
    }
    let mut s = String::from(" #(\n");
    for (k, p) in params.iter().enumerate() {
        let sep = if k + 1 < params.len() { "," } else { "" };
        s.push_str(&format!("        .{}({}){sep}\n", p.name, p.values[member]));
    }
    s.push_str("    )");
    s
}

/// The `#(parameter ...)` list written after `module <name>`.
pub(crate) fn declarations(params: &[Param]) -> String {
    if params.is_empty() {
        return String::new();
    }
    let mut s = String::from(" #(\n");
    for (k, p) in params.iter().enumerate() {
        let sep = if k + 1 < params.len() { "," } else { "" };
        let ty = p.range.as_deref().unwrap_or("integer");
        s.push_str(&format!(
            "    parameter {ty} {} = {}{sep}\n",
            p.name, p.values[0]
        ));
    }
    s.push(')');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sized_literals_and_comments_are_words() {
        let t = tokenize("x[7:0] = 8'h3f; // 12 taps\n");
        assert_eq!(
            numbers(&t).iter().map(|p| p.1).collect::<Vec<_>>(),
            vec![7, 0]
        );
        assert!(t.contains(&Tok::Text("8'h3f".into())));
        assert!(t.contains(&Tok::Text("// 12 taps".into())));
    }

    #[test]
    fn bodies_differing_in_sized_literals_merge_through_the_width_generic_form() {
        // The prefix window's shape: a width, a mask of that width, zeros
        // of that width and a 1-bit flag.
        let a = " (\n    input wire [39:0] d\n);\n    localparam [39:0] mask = 40'h3ffffffff;\n    localparam [5:0] kv = 6'd18;\n    localparam shared = 1'b1;\n    reg [39:0] sum;\n    always @(*) sum = shared ? (d & mask) + kv : 40'd0;\nendmodule\n";
        let b = a
            .replace("[39:0]", "[23:0]")
            .replace("40'h3ffffffff", "24'hffff")
            .replace("6'd18", "6'd19")
            .replace("1'b1", "1'b0")
            .replace("40'd0", "24'd0");
        let (ta, tb) = (tokenize(a), tokenize(&b));
        assert_ne!(shape_key(&ta), shape_key(&tb), "sized literals are words");
        let (ga, gb) = (width_generic(&ta), width_generic(&tb));
        assert_eq!(shape_key(&ga), shape_key(&gb));
        let m = merge(&[ga, gb]);
        let got: Vec<(&str, Option<&str>, &[u64])> = m
            .params
            .iter()
            .map(|p| (p.name.as_str(), p.range.as_deref(), p.values.as_slice()))
            .collect();
        assert_eq!(
            got,
            [
                ("D_W", None, &[40, 24][..]),
                ("MASK_BITS", None, &[34, 16][..]),
                ("KV", Some("[5:0]"), &[18, 19][..]),
                ("SHARED", Some("[0:0]"), &[1, 0][..]),
            ],
            "{}",
            m.body
        );
        for line in [
            "localparam [D_W-1:0] mask = ~({D_W{1'b1}} << MASK_BITS);",
            "localparam [5:0] kv = KV;",
            "localparam [0:0] shared = SHARED;",
            "(d & mask) + kv : {D_W{1'b0}};",
        ] {
            assert!(m.body.contains(line), "{line} in\n{}", m.body);
        }
        assert!(declarations(&m.params).contains("parameter [5:0] KV = 18,"));
        // The rewrite keeps values: 34 ones, and a zero stays a zero.
        let one = width_generic(&tokenize("localparam [7:0] k = 8'd200;\n"));
        assert_eq!(numbers(&one).last().map(|p| p.1), Some(200));
        let big = tokenize("localparam [39:0] k = 40'h3ffffffff;\n");
        assert_eq!(width_generic(&big), big, "not a mask by name: unchanged");
    }

    #[test]
    fn a_width_takes_the_name_of_the_localparam_with_its_values() {
        // The delay line's shape: its port width is also a localparam the
        // body computes with; both become one parameter, named by the
        // localparam, listed where the port first uses it.
        let a = " (\n    input wire [7:0] d\n);\n    localparam integer D_W = 8;\n    localparam integer DEPTH = 6;\n    reg [D_W*DEPTH-1:0] line;\nendmodule\n";
        let b = a
            .replace("[7:0]", "[15:0]")
            .replace("= 8;", "= 16;")
            .replace("= 6;", "= 4;");
        let m = merge(&[tokenize(a), tokenize(&b)]);
        let names: Vec<&str> = m.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["D_W", "DEPTH"], "{}", m.body);
        assert_eq!(m.params[0].values, [8, 16]);
        assert!(m.body.contains("input wire [D_W-1:0] d"), "{}", m.body);
        assert!(m.body.contains("reg [D_W*DEPTH-1:0] line;"), "{}", m.body);
        assert!(!m.body.contains("localparam"), "{}", m.body);
    }

    #[test]
    fn widths_and_localparams_become_parameters() {
        let a = " (\n    input wire [7:0] d\n);\n    localparam integer DEPTH = 6;\n    reg [7:0] line [0:DEPTH-1];\nendmodule\n";
        let b = a.replace("[7:0]", "[11:0]").replace("= 6;", "= 22;");
        let (ta, tb) = (tokenize(a), tokenize(&b));
        assert_eq!(shape_key(&ta), shape_key(&tb));
        let m = merge(&[ta, tb]);
        assert_eq!(
            m.params,
            vec![
                Param {
                    name: "D_W".into(),
                    range: None,
                    values: vec![8, 12]
                },
                Param {
                    name: "DEPTH".into(),
                    range: None,
                    values: vec![6, 22]
                },
            ]
        );
        assert!(m.body.contains("input wire [D_W-1:0] d"), "{}", m.body);
        assert!(
            m.body.contains("reg [D_W-1:0] line [0:DEPTH-1]"),
            "{}",
            m.body
        );
        assert!(!m.body.contains("localparam"), "{}", m.body);
        assert_eq!(overrides(&m.params, 1), " #(.D_W(12), .DEPTH(22))");
        let long: Vec<Param> = ["WRITE_ADDRESS_W", "WRITE_DATA_W", "MEM_DEPTH"]
            .iter()
            .map(|n| Param {
                name: n.to_string(),
                range: None,
                values: vec![1280],
            })
            .collect();
        assert_eq!(
            overrides(&long, 0),
            " #(\n        .WRITE_ADDRESS_W(1280),\n        .WRITE_DATA_W(1280),\n        .MEM_DEPTH(1280)\n    )"
        );
    }

    #[test]
    fn selects_and_counts_that_follow_the_widths_are_written_from_them() {
        // The DSP stage's shape: c sign-extended to p's width.
        let a = " (\n    input wire [31:0] c,\n    output wire [33:0] p\n);\n    assign p = {{3{c[31]}}, c[30:0]};\n    wire [9:0] k = {1'b0, c[9:1]};\nendmodule\n";
        let b = a
            .replace("[31:0] c", "[39:0] c")
            .replace("[33:0] p", "[39:0] p")
            .replace("{{3{c[31]}}, c[30:0]}", "{{1{c[39]}}, c[38:0]}")
            .replace("c[9:1]", "c[11:3]");
        let m = merge(&[tokenize(a), tokenize(&b)]);
        let names: Vec<&str> = m.params.iter().map(|p| p.name.as_str()).collect();
        // c[9:1] / c[11:3] follows no width: parameters of their own.
        assert_eq!(names, ["C_W", "P_W", "C_HI", "C_LO"], "{}", m.body);
        assert!(
            m.body
                .contains("assign p = {{(P_W-C_W+1){c[C_W-1]}}, c[C_W-2:0]};"),
            "{}",
            m.body
        );
        assert!(m.body.contains("{1'b0, c[C_HI:C_LO]}"), "{}", m.body);
    }

    #[test]
    fn equal_numbers_stay_literal_and_one_member_is_unchanged() {
        let a = " (\n    input wire [7:0] d\n);\nendmodule\n";
        let m = merge(&[tokenize(a), tokenize(a)]);
        assert!(m.params.is_empty());
        assert_eq!(m.body, a);
    }
}
