//! Lanes: replicated signals as packed buses.
//!
//! A block's `Vec` of signals (or a `Vec` of sub-blocks' ports) arrives from
//! rust-hdl as one atom per element (`in_cost$5`, `col$3$en`). Elements that
//! form a complete grid of one type become one packed bus (`in_cost`,
//! `col_en`), element `k` at bits `[k * W +: W]`, row-major over the
//! indices, so a file's declarations and port maps do not grow with dmax.
//! A kernel's constant vectors are such buses too (one packed localparam),
//! except one whose elements follow their index (0, 1, 2, ...), which a
//! rolled loop writes from its index ([`super::roll`]).

use std::collections::BTreeMap;

/// A name split at its numeric segments: `col$3$en` is `col$#$en`, `[3]`.
pub(crate) fn pattern(raw: &str) -> Option<(String, Vec<usize>)> {
    let mut pat = String::new();
    let mut idx = vec![];
    for (k, piece) in raw.split('$').enumerate() {
        if k > 0 {
            pat.push('$');
        }
        if k > 0 && !piece.is_empty() && piece.bytes().all(|b| b.is_ascii_digit()) {
            idx.push(piece.parse().ok()?);
            pat.push('#');
        } else {
            pat.push_str(piece);
        }
    }
    (!idx.is_empty()).then_some((pat, idx))
}

/// The bus name of a pattern: `col$#$en` -> `col$en`.
pub(crate) fn bus_raw(pat: &str) -> String {
    pat.split('$')
        .filter(|p| *p != "#")
        .collect::<Vec<_>>()
        .join("$")
}

/// A group of elements that makes one bus.
#[derive(Clone, Debug)]
pub(crate) struct Grid {
    pub pattern: String,
    /// The element ids, row-major (the last index fastest).
    pub members: Vec<usize>,
}

/// Groups `(id, raw name, class, single)` into complete grids of at least
/// two elements (one where `single`); `class` must hold everything the
/// elements have to share (kind, width, signedness). Ids in no grid are
/// left out.
pub(crate) fn grids(cands: &[(usize, String, String, bool)]) -> Vec<Grid> {
    // (pattern, class) -> (indices, id) of each element
    type Elements = Vec<(Vec<usize>, usize)>;
    let mut by: BTreeMap<(String, String), Elements> = BTreeMap::new();
    let mut order: Vec<(String, String)> = vec![];
    let mut single_ok: BTreeMap<(String, String), bool> = BTreeMap::new();
    for (id, raw, class, single) in cands {
        let Some((pat, idx)) = pattern(raw) else {
            continue;
        };
        let key = (pat, class.clone());
        if !by.contains_key(&key) {
            order.push(key.clone());
        }
        *single_ok.entry(key.clone()).or_insert(true) &= *single;
        by.entry(key).or_default().push((idx, *id));
    }
    let mut out = vec![];
    for key in order {
        let mut v = by.remove(&key).unwrap_or_default();
        if v.len() < 2 && !single_ok.get(&key).copied().unwrap_or(false) {
            continue;
        }
        v.sort();
        let rank = v[0].0.len();
        if v.iter().any(|(i, _)| i.len() != rank) {
            continue;
        }
        let dims: Vec<usize> = (0..rank)
            .map(|r| v.iter().map(|(i, _)| i[r]).max().unwrap_or(0) + 1)
            .collect();
        let total: usize = dims.iter().product();
        // Complete: sorted and distinct, so the count settles it.
        let distinct = v.windows(2).all(|w| w[0].0 != w[1].0);
        if total != v.len() || !distinct {
            continue;
        }
        out.push(Grid {
            pattern: key.0,
            members: v.into_iter().map(|(_, id)| id).collect(),
        });
    }
    out
}

/// Whether the values follow their index `k` in `(k, value)` pairs: every
/// value `k + c` gives `(true, c)`, else every value `c - k` gives
/// `(false, c)`.
pub(crate) fn follows_index(pairs: &[(i128, i128)]) -> Option<(bool, i128)> {
    let (k0, v0) = *pairs.first()?;
    if pairs.iter().all(|&(k, v)| v - k == v0 - k0) {
        Some((true, v0 - k0))
    } else if pairs.iter().all(|&(k, v)| v + k == v0 + k0) {
        Some((false, v0 + k0))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_and_grids() {
        assert_eq!(pattern("col$3$en"), Some(("col$#$en".into(), vec![3])));
        assert_eq!(pattern("en"), None);
        assert_eq!(bus_raw("col2$#$rows$#"), "col2$rows");
        let c = |id: usize, raw: &str| (id, raw.to_string(), "w8".to_string(), false);
        let g = grids(&[
            c(0, "a$1"),
            c(1, "a$0"),
            c(2, "b$0"),
            c(3, "m$0$1"),
            c(4, "m$0$0"),
        ]);
        assert_eq!(g.len(), 2, "`b` alone is no bus");
        assert_eq!(g[0].members, vec![1, 0]);
        assert_eq!(
            (g[1].pattern.as_str(), &g[1].members[..]),
            ("m$#$#", &[4, 3][..])
        );
        // a hole: no bus
        assert!(grids(&[c(0, "a$0"), c(1, "a$2")]).is_empty());
        // one element makes a bus only where asked
        assert_eq!(grids(&[(0, "p$0".into(), "w8".into(), true)]).len(), 1);
    }
}
