//! Walks a rust-hdl block with the `Probe` visitor and records, per block
//! instance, its atoms (ports, locals, constants), its children and its
//! kernel AST. Nothing here is rendered yet.

use std::collections::BTreeMap;

use rust_hdl::core::ast::{Verilog, VerilogLiteral};
use rust_hdl::core::atom::{is_atom_signed, Atom, AtomKind};
use rust_hdl::core::block::Block;
use rust_hdl::core::probe::Probe;
use rust_hdl::core::type_descriptor::{TypeDescriptor, TypeKind};

#[derive(Clone, Debug)]
pub(crate) struct RawAtom {
    /// rust-hdl's name inside the block, interface namespaces joined with `$`.
    pub name: String,
    pub kind: AtomKind,
    pub width: usize,
    pub signed: bool,
    /// The current value: the value of a `Constant`.
    pub value: VerilogLiteral,
    /// rust-hdl's `Clock` type.
    pub clock: bool,
}

/// One enum discriminant usable in a kernel, e.g. `State$Idle`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct EnumValue {
    pub width: usize,
    pub value: usize,
}

#[derive(Debug)]
pub(crate) struct RawNode {
    /// Instance path from the root, e.g. `["top", "units$3", "reg"]`.
    pub path: Vec<String>,
    pub atoms: Vec<RawAtom>,
    pub enums: BTreeMap<String, EnumValue>,
    pub children: Vec<usize>,
    pub code: Verilog,
}

impl RawNode {
    /// Human-readable instance path: `top.units[3].r`.
    pub fn path_str(&self) -> String {
        let mut s = String::new();
        for (k, comp) in self.path.iter().enumerate() {
            for (j, piece) in comp.split('$').enumerate() {
                if j > 0 && !piece.is_empty() && piece.chars().all(|c| c.is_ascii_digit()) {
                    s.push_str(&format!("[{piece}]"));
                } else {
                    if k > 0 || j > 0 {
                        s.push('.');
                    }
                    s.push_str(piece);
                }
            }
        }
        s
    }
    pub fn inst_name(&self) -> &str {
        self.path.last().map(|s| s.as_str()).unwrap_or("top")
    }
}

#[derive(Default)]
pub(crate) struct Collector {
    pub nodes: Vec<RawNode>,
    stack: Vec<usize>,
    namespaces: Vec<Vec<String>>,
}

fn clog2(n: usize) -> usize {
    // rust-hdl's enum width: ceil(log2(n)).
    let mut w = 0;
    while (1usize << w) < n {
        w += 1;
    }
    w
}

fn collect_enums(d: &TypeDescriptor, out: &mut BTreeMap<String, EnumValue>) {
    match &d.kind {
        TypeKind::Enum(labels) => {
            let width = clog2(labels.len()).max(1);
            for (value, label) in labels.iter().enumerate() {
                out.insert(label.replace("::", "$"), EnumValue { width, value });
            }
        }
        TypeKind::Composite(fields) => {
            for f in fields {
                collect_enums(&f.kind, out);
            }
        }
        _ => {}
    }
}

impl Probe for Collector {
    fn visit_start_scope(&mut self, name: &str, node: &dyn Block) {
        let mut path = match self.stack.last() {
            Some(&p) => self.nodes[p].path.clone(),
            None => vec![],
        };
        path.push(name.to_string());
        let idx = self.nodes.len();
        self.nodes.push(RawNode {
            path,
            atoms: vec![],
            enums: BTreeMap::new(),
            children: vec![],
            code: node.hdl(),
        });
        if let Some(&p) = self.stack.last() {
            self.nodes[p].children.push(idx);
        }
        self.stack.push(idx);
        self.namespaces.push(vec![]);
    }

    fn visit_start_namespace(&mut self, name: &str, _node: &dyn Block) {
        if let Some(ns) = self.namespaces.last_mut() {
            ns.push(name.to_string());
        }
    }

    fn visit_atom(&mut self, name: &str, signal: &dyn Atom) {
        let Some(&me) = self.stack.last() else {
            return;
        };
        let ns = self.namespaces.last().cloned().unwrap_or_default();
        let full = if ns.is_empty() {
            name.to_string()
        } else {
            format!("{}${}", ns.join("$"), name)
        };
        let kind = signal.kind();
        let desc = signal.descriptor();
        let mut enums = BTreeMap::new();
        collect_enums(&desc, &mut enums);
        // A parent's kernel may name the enum values of its children's ports.
        if kind.is_parameter() && self.stack.len() >= 2 {
            let parent = self.stack[self.stack.len() - 2];
            self.nodes[parent].enums.extend(enums.clone());
        }
        self.nodes[me].enums.extend(enums);
        self.nodes[me].atoms.push(RawAtom {
            name: full,
            kind,
            width: signal.bits(),
            signed: is_atom_signed(signal),
            value: signal.verilog(),
            clock: desc.name == "clock",
        });
    }

    fn visit_end_namespace(&mut self, _name: &str, _node: &dyn Block) {
        if let Some(ns) = self.namespaces.last_mut() {
            ns.pop();
        }
    }

    fn visit_end_scope(&mut self, _name: &str, _node: &dyn Block) {
        self.stack.pop();
        self.namespaces.pop();
    }
}
