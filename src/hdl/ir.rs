//! The typed statement IR of a kernel (the body of `always @(*)`).
//!
//! The lowering ([`super::lower`]) builds these statements from rust-hdl's
//! AST; passes rewrite them; [`super::print`] writes them as Verilog. A
//! statement knows its structure (targets, conditions, arms, loops) and the
//! symbols it assigns; an expression knows its width and signedness and is
//! carried as its rendered text (every extension and cast explicit in it).

/// A typed expression, as rendered.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Expr {
    pub text: String,
    pub width: usize,
    pub signed: bool,
}

impl Expr {
    pub fn new(text: impl Into<String>, width: usize, signed: bool) -> Expr {
        Expr {
            text: text.into(),
            width,
            signed,
        }
    }

    /// An unsigned one-bit expression (tests only look at the text).
    #[cfg(test)]
    pub fn bit(text: impl Into<String>) -> Expr {
        Expr::new(text, 1, false)
    }
}

/// What an assignment writes: symbol `sym` of the module (whole, or the
/// bits `text` names).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Target {
    pub sym: usize,
    /// Whether the assignment writes all of the symbol.
    pub whole: bool,
    /// How the target is written (`x`, `bus[8 +: 8]`, `x[i +: 4]`).
    pub text: String,
}

/// The `else` branch of an `if`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Else {
    None,
    Block(Vec<Stmt>),
    /// A nested `if` written as `end else if (...)`.
    If(Box<Stmt>),
}

/// One arm of a `case`: its label (`2'd1`, `default`) and body.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Arm {
    pub label: String,
    pub body: Vec<Stmt>,
}

/// A kernel statement.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Stmt {
    /// `target = value;`
    Assign {
        target: Target,
        value: Expr,
    },
    If {
        cond: Expr,
        then: Vec<Stmt>,
        otherwise: Else,
    },
    /// A `case` with every arm, the empty `default` included.
    Case {
        sel: Expr,
        arms: Vec<Arm>,
    },
    /// A rust-hdl loop lowered one iteration at a time (each iteration's
    /// statements at the loop's own level): [`super::roll::roll`] writes
    /// it as a Verilog `for` where the iterations allow.
    Unrolled {
        index: String,
        from: usize,
        to: usize,
        iters: Vec<(usize, Vec<Stmt>)>,
    },
    /// `for (var = from; var < to; var = var + 1) begin body end`: a
    /// rolled loop ([`super::roll::roll_all`]), its body written in `var`.
    For {
        var: String,
        from: usize,
        to: usize,
        body: Vec<Stmt>,
    },
    Comment(String),
}

impl Stmt {
    pub fn assign(sym: usize, whole: bool, target: impl Into<String>, value: Expr) -> Stmt {
        Stmt::Assign {
            target: Target {
                sym,
                whole,
                text: target.into(),
            },
            value,
        }
    }

    /// `Some((target, value))` for an assignment.
    pub fn as_assign(&self) -> Option<(&Target, &Expr)> {
        match self {
            Stmt::Assign { target, value } => Some((target, value)),
            _ => None,
        }
    }
}

/// Visits statements in the order they are printed, each with whether it
/// sits at the kernel's top level: not inside an `if` or a `case`
/// (an unrolled loop's iterations are top level where the loop is, as
/// their statements run unconditionally).
pub(crate) fn walk<'a>(stmts: &'a [Stmt], top: bool, f: &mut dyn FnMut(&'a Stmt, bool)) {
    for s in stmts {
        f(s, top);
        match s {
            Stmt::If {
                then, otherwise, ..
            } => {
                walk(then, false, f);
                match otherwise {
                    Else::None => {}
                    Else::Block(b) => walk(b, false, f),
                    Else::If(s) => walk(std::slice::from_ref(s.as_ref()), false, f),
                }
            }
            Stmt::Case { arms, .. } => {
                for a in arms {
                    walk(&a.body, false, f);
                }
            }
            Stmt::Unrolled { iters, .. } => {
                for (_, body) in iters {
                    walk(body, top, f);
                }
            }
            // (A rolled body writes one lane an iteration: not top level.)
            Stmt::For { body, .. } => walk(body, false, f),
            Stmt::Assign { .. } | Stmt::Comment(_) => {}
        }
    }
}

/// Visits every statement, nested ones included, each before its children.
pub(crate) fn visit_mut(stmts: &mut [Stmt], f: &mut dyn FnMut(&mut Stmt)) {
    for s in stmts {
        f(s);
        match s {
            Stmt::If {
                then, otherwise, ..
            } => {
                visit_mut(then, f);
                match otherwise {
                    Else::None => {}
                    Else::Block(b) => visit_mut(b, f),
                    Else::If(s) => visit_mut(std::slice::from_mut(s.as_mut()), f),
                }
            }
            Stmt::Case { arms, .. } => {
                for a in arms {
                    visit_mut(&mut a.body, f);
                }
            }
            Stmt::Unrolled { iters, .. } => {
                for (_, body) in iters {
                    visit_mut(body, f);
                }
            }
            Stmt::For { body, .. } => visit_mut(body, f),
            Stmt::Assign { .. } | Stmt::Comment(_) => {}
        }
    }
}

/// The top-level assignments in printed order, with their position in the
/// walk ([`walk`]) so a later statement can be told from an earlier one.
pub(crate) fn top_assigns(stmts: &[Stmt]) -> Vec<(usize, &Target, &Expr)> {
    let mut out = vec![];
    let mut n = 0;
    walk(stmts, true, &mut |s, top| {
        if let (true, Some((t, v))) = (top, s.as_assign()) {
            out.push((n, t, v));
        }
        n += 1;
    });
    out
}

/// Drops the top-level assignments at these walk positions ([`top_assigns`]).
pub(crate) fn remove_top(stmts: &mut Vec<Stmt>, gone: &std::collections::BTreeSet<usize>) {
    fn go(
        stmts: &mut Vec<Stmt>,
        top: bool,
        n: &mut usize,
        gone: &std::collections::BTreeSet<usize>,
    ) {
        let old = std::mem::take(stmts);
        for mut s in old {
            let here = *n;
            *n += 1;
            match &mut s {
                Stmt::If {
                    then, otherwise, ..
                } => {
                    go(then, false, n, gone);
                    match otherwise {
                        Else::None => {}
                        Else::Block(b) => go(b, false, n, gone),
                        Else::If(inner) => {
                            let mut v = vec![std::mem::replace(
                                inner.as_mut(),
                                Stmt::Comment(String::new()),
                            )];
                            go(&mut v, false, n, gone);
                            if let Some(x) = v.pop() {
                                **inner = x;
                            }
                        }
                    }
                }
                Stmt::Case { arms, .. } => {
                    for a in arms {
                        go(&mut a.body, false, n, gone);
                    }
                }
                Stmt::Unrolled { iters, .. } => {
                    for (_, body) in iters {
                        go(body, top, n, gone);
                    }
                }
                Stmt::For { body, .. } => go(body, false, n, gone),
                Stmt::Assign { .. } | Stmt::Comment(_) => {}
            }
            let drop = top && gone.contains(&here) && s.as_assign().is_some();
            if !drop {
                stmts.push(s);
            }
        }
    }
    let mut n = 0;
    go(stmts, true, &mut n, gone);
}

/// Whether a statement after walk position `pos` ([`top_assigns`]) assigns
/// `name` or bits of it: a target `name` or `name[...]` (or a `case` label
/// that starts `name[`, which reads like one).
pub(crate) fn assigned_after(stmts: &[Stmt], pos: usize, name: &str) -> bool {
    let bits = format!("{name}[");
    let mut n = 0;
    let mut found = false;
    walk(stmts, true, &mut |s, _| {
        if n > pos && !found {
            found = match s {
                Stmt::Assign { target, .. } => {
                    target.text == name || target.text.starts_with(&bits)
                }
                Stmt::Case { arms, .. } => arms.iter().any(|a| a.label.starts_with(&bits)),
                _ => false,
            };
        }
        n += 1;
    });
    found
}

/// Every piece of text the statements print, in order: how often a name
/// occurs in a kernel is counted over these.
pub(crate) fn texts<'a>(stmts: &'a [Stmt], f: &mut dyn FnMut(&str)) {
    walk(stmts, true, &mut |s, _| match s {
        Stmt::Assign { target, value } => {
            f(&target.text);
            f(&value.text);
        }
        Stmt::If { cond, .. } => f(&cond.text),
        Stmt::Case { sel, arms } => {
            f(&sel.text);
            for a in arms {
                f(&a.label);
            }
        }
        // The loop index is a name of the kernel too.
        Stmt::Unrolled { index, .. } => f(index),
        // (`for (k = 0; k < N; k = k + 1)` names it four times.)
        Stmt::For { var, .. } => (0..4).for_each(|_| f(var)),
        Stmt::Comment(c) => f(c),
    });
}

/// How often each identifier occurs in the statements.
pub(crate) fn word_counts(stmts: &[Stmt]) -> std::collections::BTreeMap<String, usize> {
    let mut count: std::collections::BTreeMap<String, usize> = Default::default();
    texts(stmts, &mut |t| {
        for word in t.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
            if !word.is_empty() {
                *count.entry(word.to_string()).or_default() += 1;
            }
        }
    });
    count
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn set(sym: usize, target: &str, value: &str) -> Stmt {
        Stmt::assign(sym, !target.contains('['), target, Expr::bit(value))
    }

    /// A loop lowered one iteration at a time over `k`, from 0.
    pub(crate) fn unrolled(iters: Vec<Vec<Stmt>>) -> Stmt {
        Stmt::Unrolled {
            index: "k".into(),
            from: 0,
            to: iters.len(),
            iters: iters.into_iter().enumerate().collect(),
        }
    }

    #[test]
    fn iterations_are_top_level_branches_are_not() {
        let k = vec![
            set(0, "a", "b"),
            Stmt::If {
                cond: Expr::bit("c"),
                then: vec![set(1, "d", "e")],
                otherwise: Else::None,
            },
            unrolled(vec![vec![set(2, "f[0]", "g")], vec![set(2, "f[1]", "h")]]),
        ];
        let tops: Vec<(usize, &str)> = top_assigns(&k)
            .iter()
            .map(|(n, t, _)| (*n, t.text.as_str()))
            .collect();
        assert_eq!(tops, [(0, "a"), (4, "f[0]"), (5, "f[1]")]);
    }

    #[test]
    fn remove_top_drops_only_those_statements() {
        let mut k = vec![
            set(0, "a", "b"),
            unrolled(vec![vec![set(2, "f[0]", "g")], vec![set(2, "f[1]", "h")]]),
            set(3, "x", "y"),
        ];
        remove_top(&mut k, &[0, 3].into_iter().collect());
        assert_eq!(
            k,
            vec![
                unrolled(vec![vec![set(2, "f[0]", "g")], vec![]]),
                set(3, "x", "y"),
            ]
        );
    }

    #[test]
    fn assigned_after_sees_later_and_nested_stores_only() {
        let k = vec![
            set(0, "a", "b"),
            set(1, "x", "1'b0"),
            Stmt::If {
                cond: Expr::bit("c"),
                then: vec![set(0, "a[2]", "1'b1")],
                otherwise: Else::None,
            },
        ];
        assert!(assigned_after(&k, 1, "a"));
        assert!(!assigned_after(&k, 1, "x"));
        assert!(!assigned_after(&k, 1, "b"));
        assert!(!assigned_after(&k, 3, "a"));
    }

    #[test]
    fn words_are_counted_over_every_printed_text() {
        let k = vec![
            set(0, "a", "(a + b)"),
            Stmt::Case {
                sel: Expr::bit("s"),
                arms: vec![Arm {
                    label: "default".into(),
                    body: vec![set(1, "b[3]", "1'b0")],
                }],
            },
        ];
        let c = word_counts(&k);
        assert_eq!(c.get("a"), Some(&2));
        assert_eq!(c.get("b"), Some(&2));
        assert_eq!(c.get("s"), Some(&1));
    }
}
