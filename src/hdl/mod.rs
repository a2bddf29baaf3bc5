//! A project-owned Verilog backend for rust-hdl 0.46 blocks.
//!
//! rust-hdl's own `generate_verilog` prints one module per instance, with `$`
//! in names, unsized literals, unparenthesised operators and invalid
//! part-selects (see `../shared/notes/rust-hdl-0.46.md`). This backend walks the same
//! public AST (`rust_hdl::core::ast`, via the `Probe` trait) and prints:
//! - one module per structurally distinct block (identical sub-blocks share one
//!   definition, found by rendering deepest first and comparing text with
//!   children pointed at their representative), and one parameterised module
//!   for bodies that differ only in numbers (`params.rs`),
//! - registers in place: a bare register child (`Reg`, `DFF`) is no module but
//!   `x_q <= x_d` in its parent's `always @(posedge clock)`,
//! - lanes as packed buses, a `Vec` of sub-blocks as one `generate for`, and
//!   a kernel's loops as Verilog `for` loops where they roll (`lanes.rs`), so
//!   no file grows with the number of lanes,
//! - module names by function where a block gives one ([`named`],
//!   [`emit_named`]), else by the first instance's field path,
//! - plain names (`child_port`, `units_3_q`), explicit widths everywhere,
//!   parenthesised binary expressions, explicit extension and truncation,
//! - nothing that `verilator --lint-only -Wall` warns about on well-formed
//!   blocks (unread bits are gathered in one `unused_ok` net, not waived),
//! - deterministic bytes: the same block and header give the same files.

mod collect;
mod error;
mod ir;
mod lanes;
mod literal;
mod lower;
mod names;
mod params;
mod print;
mod roll;

use std::collections::BTreeMap;
use std::fs;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use rust_hdl::core::block::Block;
use rust_hdl::core::check_error::{check_all, CheckError};

pub use error::HdlError;

/// A Verilog or SystemVerilog keyword (which no emitted name may be).
pub fn is_reserved_word(s: &str) -> bool {
    names::is_keyword(s)
}

/// A name [`emit`] takes for a top module as it is: a Verilog identifier of
/// letters, digits and single underscores, starting with a letter, not a
/// reserved word.
pub fn is_valid_module_name(s: &str) -> bool {
    names::is_clean_identifier(s)
}

const FUNCTION_MARK: &str = "// @module ";

/// Custom Verilog text that names its module by function: the module is
/// emitted as `<top>_<function>` (e.g. `core16_delay_line`) instead of after
/// the first instance's field path.
pub fn named(function: &str, code: impl AsRef<str>) -> String {
    format!("{FUNCTION_MARK}{function}\n{}", code.as_ref())
}

const BUS_PORTS_MARK: &str = "// @bus-ports\n";

/// Custom Verilog text whose `Vec` ports are packed buses: lane `k` of a
/// port `wd` of `W`-bit lanes is `wd[k * W +: W]` (even a single lane), where
/// plain custom text names each lane's port (`wd_3`). Wrap it in [`named`].
pub fn bus_ports(code: impl AsRef<str>) -> String {
    format!("{BUS_PORTS_MARK}{}", code.as_ref())
}

/// Whether custom text (after its [`named`] line) asks for [`bus_ports`].
pub(crate) fn has_bus_ports(code: &str) -> bool {
    let rest = split_function_name(code).map_or(code, |(_, c)| c);
    rest.starts_with(BUS_PORTS_MARK)
}

pub(crate) fn strip_bus_ports(code: &str) -> &str {
    code.strip_prefix(BUS_PORTS_MARK).unwrap_or(code)
}

/// Splits [`named`] text into the function and the code.
pub(crate) fn split_function_name(code: &str) -> Option<(&str, &str)> {
    let rest = code.strip_prefix(FUNCTION_MARK)?;
    let (name, code) = rest.split_once('\n').unwrap_or((rest, ""));
    names::is_clean_identifier(name).then_some((name, code))
}

pub(crate) const PORT_PLACEHOLDER_START: char = '\u{1}';
pub(crate) const PORT_PLACEHOLDER_END: char = '\u{2}';

/// The generator named in every file header.
pub const GENERATOR: &str = concat!("dwt-stereo ", env!("CARGO_PKG_VERSION"));

/// Direction of a module port.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PortDir {
    In,
    Out,
    InOut,
}

/// A port of the top-level module, as emitted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Port {
    pub name: String,
    pub dir: PortDir,
    pub width: usize,
    pub signed: bool,
}

/// One emitted module: its name and the full text of its file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Module {
    pub name: String,
    pub text: String,
    /// How many instances of this module the design contains.
    pub instances: usize,
}

/// An emitted design: modules in dependency order, top last.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Design {
    top: String,
    modules: Vec<Module>,
    ports: Vec<Port>,
}

impl Design {
    /// Name of the top-level module.
    pub fn top(&self) -> &str {
        &self.top
    }
    /// Modules, children before parents, top last.
    pub fn modules(&self) -> &[Module] {
        &self.modules
    }
    pub fn module(&self, name: &str) -> Option<&Module> {
        self.modules.iter().find(|m| m.name == name)
    }
    /// Ports of the top-level module, in declaration order.
    pub fn ports(&self) -> &[Port] {
        &self.ports
    }
    pub fn port(&self, name: &str) -> Option<&Port> {
        self.ports.iter().find(|p| p.name == name)
    }
    /// File name of a module (`<name>.v`: Verilator's DECLFILENAME rule).
    pub fn file_name(module: &str) -> String {
        format!("{module}.v")
    }
    /// The `files.f` text: one file per line, dependency order, top last.
    pub fn file_list(&self) -> String {
        let mut s = String::new();
        for m in &self.modules {
            s.push_str(&Self::file_name(&m.name));
            s.push('\n');
        }
        s
    }
    /// Every module in one string (dependency order), e.g. to hash the design.
    pub fn concatenated(&self) -> String {
        self.modules.iter().map(|m| m.text.as_str()).collect()
    }

    /// The first 12 bytes of the SHA-256 of [`Self::concatenated`], in hex:
    /// which Verilog a measurement was made on (`report/` keeps it beside
    /// each figure, and a test compares it with today's Verilog).
    pub fn fingerprint(&self) -> String {
        use sha2::{Digest, Sha256};
        let h = Sha256::digest(self.concatenated().as_bytes());
        h.iter().take(12).map(|b| format!("{b:02x}")).collect()
    }

    /// Writes `<module>.v` for every module plus `files.f` into `dir`.
    ///
    /// The files are written to a fresh sibling directory which then replaces
    /// `dir` by renaming, so a reader never sees a half-written design.
    pub fn write_to(&self, dir: &Path) -> Result<(), HdlError> {
        self.write_with_extras(dir, &[])
    }

    /// As `write_to`, plus extra files (name, contents) in the same directory,
    /// written in the same all-or-nothing step (constraints, scripts).
    pub fn write_with_extras(
        &self,
        dir: &Path,
        extras: &[(String, String)],
    ) -> Result<(), HdlError> {
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let leaf = dir
            .file_name()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or_else(|| "verilog".into());
        fs::create_dir_all(&parent).map_err(|e| HdlError::io(&parent, e))?;
        let tmp = tempfile::Builder::new()
            .prefix(&format!(".{leaf}.new-"))
            .tempdir_in(&parent)
            .map_err(|e| HdlError::io(&parent, e))?;
        for m in &self.modules {
            let p = tmp.path().join(Self::file_name(&m.name));
            fs::write(&p, &m.text).map_err(|e| HdlError::io(&p, e))?;
        }
        let f = tmp.path().join("files.f");
        fs::write(&f, self.file_list()).map_err(|e| HdlError::io(&f, e))?;
        for (name, text) in extras {
            let p = tmp.path().join(name);
            fs::write(&p, text).map_err(|e| HdlError::io(&p, e))?;
        }
        // Move any previous output aside (into a directory removed on drop),
        // then move the new one in.
        let old = tempfile::Builder::new()
            .prefix(&format!(".{leaf}.old-"))
            .tempdir_in(&parent)
            .map_err(|e| HdlError::io(&parent, e))?;
        if dir.exists() {
            fs::rename(dir, old.path().join("d")).map_err(|e| HdlError::io(dir, e))?;
        }
        let new = tmp.keep();
        if let Err(e) = fs::rename(&new, dir) {
            let _ = fs::rename(old.path().join("d"), dir);
            let _ = fs::remove_dir_all(&new);
            return Err(HdlError::io(dir, e));
        }
        Ok(())
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".into()
    }
}

fn catch<T>(during: &str, f: impl FnOnce() -> T) -> Result<T, HdlError> {
    catch_unwind(AssertUnwindSafe(f)).map_err(|p| HdlError::Panic {
        during: during.into(),
        message: panic_message(p.as_ref()),
    })
}

fn describe_check(e: CheckError) -> String {
    let show = |path: &str, name: &str| {
        let path = path.replacen("uut", "top", 1).replace('$', ".");
        format!("{path}.{}", name.replace('$', "."))
    };
    match e {
        CheckError::OpenSignal(m) => {
            let mut v: Vec<String> = m.values().map(|p| show(&p.path, &p.name)).collect();
            v.sort();
            format!(
                "signals nothing drives (an input of a sub-block not assigned, or an output the kernel never assigns): {}",
                v.join(", ")
            )
        }
        CheckError::LogicLoops(l) => {
            let v: Vec<String> = l.iter().map(|p| show(&p.path, &p.name)).collect();
            format!(
                "combinational loop, or a local read before it is written (write kernels in dataflow order): {}",
                v.join(", ")
            )
        }
        CheckError::WritesToInputs(l) => {
            let v: Vec<String> = l.iter().map(|p| show(&p.path, &p.name)).collect();
            format!("a kernel writes its own inputs: {}", v.join(", "))
        }
    }
}

/// Emits `top` (and everything below it) as Verilog.
///
/// `top_name` names the top module (and prefixes every other module name);
/// `header` is a configuration description copied into every file's header.
/// `connect_all` and rust-hdl's `check_all` run first; their failures and any
/// panic inside rust-hdl or a block's `hdl()` come back as [`HdlError`].
pub fn emit<B: Block>(top: &mut B, top_name: &str, header: &str) -> Result<Design, HdlError> {
    emit_named(top, top_name, header, &[])
}

/// How to name and describe the module of a block at a field path.
#[derive(Clone, Copy, Debug)]
pub struct ModuleName {
    /// The field path, indices dropped, joined with `_`: `cvf_coef`.
    pub path: &'static str,
    /// What the block is: the module is `<top>_<function>`.
    pub function: &'static str,
    /// One or two sentences for the module's header: what it computes and
    /// the golden-model function it matches.
    pub doc: &'static str,
}

/// [`emit`], with modules named by function: a module is named (and its
/// header described) after the first of its instances found in `functions`,
/// else after the first instance's field path.
pub fn emit_named<B: Block>(
    top: &mut B,
    top_name: &str,
    header: &str,
    functions: &[ModuleName],
) -> Result<Design, HdlError> {
    if !names::is_clean_identifier(top_name) {
        return Err(HdlError::BadTopName(top_name.to_string()));
    }
    catch("connecting the block (connect_all)", || top.connect_all())?;
    catch("checking the design (check_all)", || check_all(&*top))?
        .map_err(|e| HdlError::Check(describe_check(e)))?;
    let mut col = collect::Collector::default();
    catch("walking the design (hdl() of a block)", || {
        top.accept("top", &mut col)
    })?;
    let nodes = col.nodes;
    if nodes.is_empty() {
        return Err(HdlError::Emit {
            module: top_name.into(),
            message: "the top block has no scope (is it a bare signal?)".into(),
        });
    }

    // Deepest first (post-order), so every child has a representative before
    // its parent is rendered and compared.
    let mut order = Vec::with_capacity(nodes.len());
    let mut stack = vec![(0usize, false)];
    while let Some((n, done)) = stack.pop() {
        if done {
            order.push(n);
        } else {
            stack.push((n, true));
            for &c in nodes[n].children.iter().rev() {
                stack.push((c, false));
            }
        }
    }
    let mut built: Vec<Option<lower::Built>> = vec![None; nodes.len()];
    let mut rep: Vec<usize> = (0..nodes.len()).collect();
    let mut by_body: BTreeMap<String, usize> = BTreeMap::new();
    let mut reps: Vec<usize> = vec![];
    for &n in &order {
        // rust-hdl's AST helpers (e.g. loop bounds) can panic: keep it an error.
        let b = catch("rendering a block", || {
            lower::build(&nodes, n, &built, &rep)
        })??;
        match by_body.get(&b.body) {
            Some(&r) if n != 0 => rep[n] = r,
            // A bare register is written in its parent: no module of its own.
            _ if n != 0 && b.register.is_some() => {}
            _ => {
                by_body.insert(b.body.clone(), n);
                reps.push(n);
            }
        }
        built[n] = Some(b);
    }

    // Bodies that differ only in numbers become one parameterised module.
    // Height order (leaves first) settles every child's module and values
    // before its parents are compared.
    let children_of = |r: usize| -> Vec<usize> {
        split_placeholders(built[r].as_ref().map(|b| b.body.as_str()).unwrap_or("")).1
    };
    let mut height: BTreeMap<usize, usize> = BTreeMap::new();
    for &r in &reps {
        let h = children_of(r)
            .iter()
            .map(|c| height.get(c).map_or(0, |h| h + 1))
            .max()
            .unwrap_or(0);
        height.insert(r, h);
    }
    let mut levels: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for &r in &reps {
        levels.entry(height[&r]).or_default().push(r);
    }
    let mut count: BTreeMap<usize, usize> = BTreeMap::new();
    for &r in &rep {
        *count.entry(r).or_default() += 1;
    }
    // Names: the top as asked; others `<top>_<field path without indices>`
    // of the group's first member.
    let mut taken = names::NameSet::default();
    let top_module = taken.claim(top_name);
    // Per representative: its module's name and its parameter values.
    let mut inst_of: BTreeMap<usize, (String, String)> = BTreeMap::new();
    struct Group {
        name: String,
        /// The header sentence of the listed function, if any.
        doc: Option<&'static str>,
        members: Vec<usize>,
        merged: params::Merged,
    }
    let mut groups: Vec<Group> = vec![];
    for members in levels.values() {
        let mut by_shape: BTreeMap<String, usize> = BTreeMap::new();
        // Per shape: its members, each with its plain and width-generic tokens.
        type Forms = Vec<(Vec<params::Tok>, Vec<params::Tok>)>;
        let mut found: Vec<(Vec<usize>, Forms)> = vec![];
        for &r in members {
            let body = built[r].as_ref().map(|b| b.body.as_str()).unwrap_or("");
            let text = resolve(body, &inst_of).map_err(|message| HdlError::Emit {
                module: nodes[r].path_str(),
                message,
            })?;
            let toks = params::tokenize(&text);
            // Grouped by the shape of the width-generic form, so bodies that
            // differ only in sized literals merge too (see below).
            let generic = params::width_generic(&toks);
            // The top is never merged: its name and ports are the product's.
            let key = if r == 0 {
                String::new()
            } else {
                params::shape_key(&generic)
            };
            match by_shape.get(&key) {
                Some(&g) if r != 0 => {
                    found[g].0.push(r);
                    found[g].1.push((toks, generic));
                }
                _ => {
                    by_shape.insert(key, found.len());
                    found.push((vec![r], vec![(toks, generic)]));
                }
            }
        }
        for (rs, forms) in found {
            // Members that already share a shape keep their plain literals;
            // the width-generic form only where the literals differ.
            let first = params::shape_key(&forms[0].0);
            let plain = forms[1..]
                .iter()
                .all(|(t, _)| params::shape_key(t) == first);
            let toks: Vec<Vec<params::Tok>> = forms
                .into_iter()
                .map(|(t, g)| if plain { t } else { g })
                .collect();
            let merged = params::merge(&toks);
            let listed = rs.iter().find_map(|&r| {
                let key = path_key(&nodes[r]);
                functions.iter().find(|f| f.path == key)
            });
            let name = if rs[0] == 0 {
                top_module.clone()
            } else {
                let own = built[rs[0]].as_ref().and_then(|b| b.function.as_deref());
                match own.or(listed.map(|f| f.function)) {
                    Some(f) => taken.claim(&format!("{top_name}_{f}")),
                    None => taken.claim(&format!("{top_name}_{}", path_key(&nodes[rs[0]]))),
                }
            };
            for (m, &r) in rs.iter().enumerate() {
                inst_of.insert(r, (name.clone(), params::overrides(&merged.params, m)));
            }
            groups.push(Group {
                name,
                doc: listed.map(|f| f.doc),
                members: rs,
                merged,
            });
        }
    }

    let mut head = format!("// Generated by {GENERATOR}. Do not edit; regenerate instead.\n");
    for l in header.lines() {
        head.push_str("// ");
        head.push_str(l.trim_end());
        head.push('\n');
    }
    let mut modules = vec![];
    for g in &groups {
        let n: usize = g
            .members
            .iter()
            .map(|r| count.get(r).copied().unwrap_or(0))
            .sum();
        let first = nodes[g.members[0]].path_str();
        let mut text = head.clone();
        let name = &g.name;
        if n > 1 {
            text.push_str(&format!(
                "// Module {name}: {n} instances, the first is {first}\n"
            ));
        } else {
            text.push_str(&format!("// Module {name}: instance {first}\n"));
        }
        if let Some(doc) = g.doc {
            for l in wrap_comment(doc, 88) {
                text.push_str(&format!("// {l}\n"));
            }
        }
        if !g.merged.params.is_empty() {
            let list: Vec<String> = g
                .merged
                .params
                .iter()
                .map(|p| {
                    let mut v: Vec<u64> = p.values.clone();
                    v.sort_unstable();
                    v.dedup();
                    let v: Vec<String> = v.iter().map(u64::to_string).collect();
                    format!("{} in {{{}}}", p.name, v.join(", "))
                })
                .collect();
            text.push_str(&format!(
                "// Parameters used in this core: {}\n",
                list.join("; ")
            ));
        }
        text.push_str("module ");
        text.push_str(name);
        text.push_str(&params::declarations(&g.merged.params));
        text.push_str(&g.merged.body);
        modules.push(Module {
            name: name.clone(),
            text,
            instances: n,
        });
    }
    let ports = built[0]
        .as_ref()
        .map(|b| {
            b.ports
                .iter()
                .map(|p| Port {
                    name: p.vname.clone(),
                    dir: p.dir,
                    width: p.width,
                    signed: p.signed,
                })
                .collect()
        })
        .unwrap_or_default();
    Ok(Design {
        top: top_module,
        modules,
        ports,
    })
}

/// A body cut at its child placeholders: the texts between them and the
/// representative each one names (`usize::MAX` if unreadable).
fn split_placeholders(body: &str) -> (Vec<&str>, Vec<usize>) {
    let (mut texts, mut reps) = (vec![], vec![]);
    let mut rest = body;
    while let Some(a) = rest.find(PORT_PLACEHOLDER_START) {
        texts.push(&rest[..a]);
        let after = &rest[a + PORT_PLACEHOLDER_START.len_utf8()..];
        let b = after.find(PORT_PLACEHOLDER_END).unwrap_or(after.len());
        reps.push(after[..b].parse().unwrap_or(usize::MAX));
        rest = &after[(b + PORT_PLACEHOLDER_END.len_utf8()).min(after.len())..];
    }
    texts.push(rest);
    (texts, reps)
}

/// A body with each child placeholder replaced by the child's module name
/// and parameter values.
fn resolve(body: &str, inst_of: &BTreeMap<usize, (String, String)>) -> Result<String, String> {
    let (texts, reps) = split_placeholders(body);
    let mut text = String::from(texts[0]);
    for (idx, after) in reps.iter().zip(&texts[1..]) {
        let (name, values) = inst_of
            .get(idx)
            .ok_or_else(|| "internal: unresolved child module".to_string())?;
        text.push_str(name);
        text.push_str(values);
        text.push_str(after);
    }
    Ok(text)
}

/// The field path without indices: `cvf_coef_ratio` for `top.cvf.coef[3].ratio`.
fn path_key(node: &collect::RawNode) -> String {
    let mut parts: Vec<String> = vec![];
    for comp in &node.path[1..] {
        for piece in comp.split('$') {
            if !piece.is_empty() && !piece.chars().all(|c| c.is_ascii_digit()) {
                parts.push(piece.to_string());
            }
        }
    }
    parts.join("_")
}

/// Words of `text` in lines of at most `width` characters.
fn wrap_comment(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![];
    let mut line = String::new();
    for w in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + w.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(w);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}
