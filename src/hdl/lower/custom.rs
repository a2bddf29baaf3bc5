//! Custom Verilog blocks: bare registers and re-indented text.

use super::*;

/// Recognises a bare register: ports `clock`, `d`, `q` (same type) and custom
/// text that only copies `d` to `q` on the clock edge.
pub(super) fn bare_register(node: &RawNode) -> Option<BareRegister> {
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

/// Re-indents a custom Verilog snippet by four spaces, dropping blank edges
/// and trailing whitespace.
pub(super) fn indent_custom(code: &str, out: &mut String) {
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
