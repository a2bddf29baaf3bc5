//! The source tree keeps its layers: no file of `src/` imports, through any
//! chain, a file that imports it back (`crate::` and `super::` paths outside
//! comments and unit tests).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file (`src/rtl/gif.rs` -> `rtl::gif`,
/// `src/vendor/mod.rs` -> `vendor`); None for the crate roots.
fn module_of(src: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut segs: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if segs.last().is_some_and(|s| s == "mod") {
        segs.pop();
    }
    (segs != ["lib"] && segs != ["main"]).then_some(segs)
}

/// The code a file compiles outside its unit tests, without comments, and
/// with one level of `{a, b::c}` groups after `crate::`/`super::` spelled
/// out as separate paths.
fn code_of(text: &str) -> String {
    let body = text.split("#[cfg(test)]\nmod tests").next().unwrap();
    let code: String = body
        .lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let mut out = String::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("::{") {
        let head = &rest[..at];
        let root = ["crate", "super"].into_iter().find(|r| head.ends_with(r));
        let Some(close) = rest[at..].find('}') else {
            break;
        };
        out.push_str(head);
        match root {
            Some(r) => {
                let inner = &rest[at + 3..at + close];
                for item in inner.split(',') {
                    out.push_str(&format!(" {r}::{} ", item.trim()));
                }
            }
            None => out.push_str(&rest[at..at + close]),
        }
        rest = &rest[at + close + 1..];
    }
    out.push_str(rest);
    out
}

/// The module paths after each `crate::` and `super::`, from the crate
/// root (the lower-case segments; resolving takes the longest module).
fn references(module: &[String], code: &str) -> Vec<Vec<String>> {
    // In `a/b.rs` and `a/b/mod.rs` alike (module a::b), super is a.
    let parent = module[..module.len() - 1].to_vec();
    let mut refs = Vec::new();
    for (root, base) in [("crate::", Vec::new()), ("super::", parent)] {
        for (at, _) in code.match_indices(root) {
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let mut path = base.clone();
            for seg in code[at + root.len()..].split("::") {
                let id: String = seg
                    .chars()
                    .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_')
                    .collect();
                if id.is_empty() {
                    break;
                }
                let whole = id.len() == seg.len();
                path.push(id);
                if !whole {
                    break;
                }
            }
            refs.push(path);
        }
    }
    refs
}

#[test]
fn no_file_in_src_imports_itself_back() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .filter_map(|f| module_of(&src, f).map(|m| (m, f.clone())))
        .collect();
    assert!(modules.len() > 50, "found {} modules", modules.len());
    let resolve = |path: &[String]| -> Option<Vec<String>> {
        (1..=path.len())
            .rev()
            .map(|k| path[..k].to_vec())
            .find(|m| modules.contains_key(m))
    };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, f) in &modules {
        let text = std::fs::read_to_string(f).unwrap();
        let targets = edges.entry(m.clone()).or_default();
        for r in references(m, &code_of(&text)) {
            if let Some(t) = resolve(&r) {
                // A module may name its own children and itself.
                if t != *m && !t.starts_with(m) && !m.starts_with(&t) {
                    targets.insert(t);
                }
            }
        }
    }
    // Depth-first search for a back edge; report the cycle it closes.
    fn visit(
        v: &Vec<String>,
        edges: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(v.clone(), 1);
        stack.push(v.clone());
        for w in edges.get(v).into_iter().flatten() {
            match state.get(w) {
                Some(1) => {
                    let at = stack.iter().position(|x| x == w).unwrap();
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(w, edges, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(v.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in edges.keys() {
        if !state.contains_key(v) {
            if let Some(c) = visit(v, &edges, &mut state, &mut Vec::new()) {
                let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
                panic!("import circle in src/: {}", names.join(" -> "));
            }
        }
    }
}
