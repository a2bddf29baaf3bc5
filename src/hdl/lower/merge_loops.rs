//! Merging of consecutive independent kernel loops.
//!
//! Rewrites: consecutive `for` loops of one header (with plain statements
//! between them) become one loop, the statements between moved before it,
//! when no body writes what another reads or writes. Behaviour: independent
//! statements commute, so running them interleaved changes no value. Still
//! a text pass: the loops exist only once rolled.

use super::*;

/// Consecutive kernel loops with the same header become one loop when
/// their bodies are independent (no body reads or writes what another
/// writes), as in `for (k = 1; k < 6; k = k + 1)` shifting six pipeline
/// flags: one loop over all of them, as it would be written by hand.
pub(super) fn merge_loops(v: Vec<(usize, String)>) -> Vec<(usize, String)> {
    // The index of the `end` closing the loop that starts at `i`.
    let end_of = |v: &[(usize, String)], i: usize| {
        (i + 1..v.len()).find(|&j| v[j].0 == v[i].0 && v[j].1 == "end")
    };
    // Names a body writes (a statement's target) and reads (all the rest).
    let uses = |body: &[(usize, String)], index: &str| {
        let (mut w, mut r) = (BTreeSet::new(), BTreeSet::new());
        for (_, l) in body {
            let target = l
                .split_once(" = ")
                .map(|(t, _)| t.split('[').next().unwrap_or(t));
            for id in identifiers(l) {
                if Some(id) == target {
                    w.insert(id.to_string());
                } else if id != index {
                    r.insert(id.to_string());
                }
            }
        }
        (w, r)
    };
    let mut out = vec![];
    let mut i = 0;
    while i < v.len() {
        let (lvl, head) = &v[i];
        let index = head
            .strip_prefix("for (")
            .and_then(|h| h.split(" = ").next())
            .filter(|_| head.ends_with(") begin"));
        let (Some(index), Some(end)) = (index, end_of(&v, i)) else {
            out.push(v[i].clone());
            i += 1;
            continue;
        };
        let mut body: Vec<(usize, String)> = v[i + 1..end].to_vec();
        let (mut w, mut r) = uses(&body, index);
        // Plain statements between two such loops go before the merged
        // loop when the loops above them do not touch what they do.
        let clash = |w: &BTreeSet<String>,
                     r: &BTreeSet<String>,
                     w2: &BTreeSet<String>,
                     r2: &BTreeSet<String>| {
            w.iter().any(|x| w2.contains(x) || r2.contains(x)) || w2.iter().any(|x| r.contains(x))
        };
        let mut between: Vec<(usize, String)> = vec![];
        let mut next = end + 1;
        loop {
            let mut j = next;
            while j < v.len() && v[j].0 == *lvl && v[j].1.ends_with(';') {
                j += 1;
            }
            if j >= v.len() || v[j] != (*lvl, head.clone()) {
                break;
            }
            let Some(e2) = end_of(&v, j) else { break };
            let (mid, b2) = (&v[next..j], &v[j + 1..e2]);
            let (wm, rm) = uses(mid, "");
            let (w2, r2) = uses(b2, index);
            if clash(&w, &r, &w2, &r2) || clash(&w, &r, &wm, &rm) {
                break;
            }
            between.extend_from_slice(mid);
            body.extend_from_slice(b2);
            w.extend(w2);
            r.extend(r2);
            next = e2 + 1;
        }
        out.extend(between);
        out.push(v[i].clone());
        out.extend(merge_loops(body));
        out.push(v[end].clone());
        i = next;
    }
    out
}
