//! Sub-block port connections and generate loops over `Vec`s of sub-blocks.

use super::*;

/// How an instance is written: as the first of a generate loop over a
/// `Vec` of sub-blocks, or not at all (a later element of such a loop).
#[derive(Clone, Debug)]
pub(super) enum Looped {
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
pub(super) enum LoopPort {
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
    pub(super) fn text(&self, var: &str) -> String {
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
pub(super) fn instance_loops(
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
pub(super) enum Run {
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
    pub(super) fn text(&self) -> String {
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
pub(super) fn runs(ctx: &Ctx, syms: &[usize]) -> Vec<Run> {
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
pub(super) fn connection(ctx: &Ctx, syms: &[usize]) -> String {
    concat(runs(ctx, syms).iter().map(Run::text).collect())
}

/// A long concatenation one piece a line, indented by `indent` spaces (the
/// closing brace four less), so that a port map stays readable.
pub(super) fn wrap_concat(text: &str, indent: usize) -> String {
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
pub(super) fn concat(mut parts: Vec<String>) -> String {
    if parts.len() == 1 {
        return parts.remove(0);
    }
    parts.reverse();
    format!("{{{}}}", parts.join(", "))
}
