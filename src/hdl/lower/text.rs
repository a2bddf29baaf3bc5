//! Helpers on printed text: the words of an expression's text, casts of a
//! port connection, paired declarations, a loop's header.

/// `$signed(x)` or `$unsigned(x)` -> `x`: a port connection copies bits, so
/// a cast means nothing there (and yosys 0.23 asserts on one).
pub(super) fn strip_cast(t: &str) -> Option<&str> {
    ["$signed(", "$unsigned("]
        .iter()
        .find_map(|c| t.strip_prefix(c).and_then(|r| r.strip_suffix(')')))
}

/// `(x)` -> `x` where the outer parentheses enclose the whole text.
pub(super) fn strip_parens(t: &str) -> &str {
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

/// The header of the loop that ends an edge block's lines, if they end in
/// one whose body is plain stores.
pub(super) fn last_loop_header(v: &[String]) -> Option<&String> {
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
pub(super) fn identifiers(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '$' || c == '\''))
        .filter(|w| w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
        .filter(|w| !matches!(*w, "if" | "else" | "begin" | "end" | "for"))
}

/// `reg [7:0] x_d;` and `reg [7:0] x_q;` (or two arrays of one shape) as
/// one declaration, `reg [7:0] x_d, x_q;`.
pub(super) fn pair_decl(d: &str, q: &str) -> Option<String> {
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
