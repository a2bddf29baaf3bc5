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

/// A parameter of a merged module.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Param {
    pub name: String,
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
    let mut taken: BTreeSet<String> = first
        .iter()
        .filter_map(|t| t.text())
        .filter(|t| t.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_'))
        .map(str::to_string)
        .collect();
    let mut params: Vec<Param> = vec![];
    // The parameter of each value vector (shared by positions).
    let mut by_values: BTreeMap<Vec<u64>, usize> = BTreeMap::new();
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
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by_key(|&i| !matches!(positions[i].1, Context::LocalParam { .. }));
    // Token index of each parameter's first position, to list them in text order.
    let mut first_at: Vec<usize> = vec![];
    for i in order {
        let (at, ctx, values, width) = &positions[i];
        let k = match by_values.get(values) {
            Some(&k) => k,
            None => {
                let (wanted, dropped) = match ctx {
                    Context::LocalParam { name, from, to } => (name.clone(), Some((*from, *to))),
                    Context::Width { name }
                    | Context::Passed { name }
                    | Context::Depth { name }
                    | Context::Named { name } => (name.clone(), None),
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
                params.push(Param {
                    name,
                    values: values.clone(),
                });
                first_at.push(*at);
                by_values.insert(values.clone(), params.len() - 1);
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
/// parameters).
pub(crate) fn overrides(params: &[Param], member: usize) -> String {
    if params.is_empty() {
        return String::new();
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
        s.push_str(&format!(
            "    parameter integer {} = {}{sep}\n",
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
                    values: vec![8, 12]
                },
                Param {
                    name: "DEPTH".into(),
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
        assert_eq!(
            overrides(&m.params, 1),
            " #(\n        .D_W(12),\n        .DEPTH(22)\n    )"
        );
    }

    #[test]
    fn equal_numbers_stay_literal_and_one_member_is_unchanged() {
        let a = " (\n    input wire [7:0] d\n);\nendmodule\n";
        let m = merge(&[tokenize(a), tokenize(a)]);
        assert!(m.params.is_empty());
        assert_eq!(m.body, a);
    }
}
