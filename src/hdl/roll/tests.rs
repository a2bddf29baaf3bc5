//! Tests of loop rolling: loops written as marked lines (one assignment a
//! line) and turned into IR, or IR directly.

use super::*;

/// The marker line opening a lowered loop (tests write loops this way).
const MARK: char = '\u{3}';

pub(super) fn loop_begin(index: &str, from: usize, to: usize) -> String {
    format!("{MARK}loop {index} {from} {to}")
}

pub(super) fn iteration(k: usize) -> String {
    format!("{MARK}iter {k}")
}

pub(super) fn loop_end() -> String {
    format!("{MARK}end")
}

/// Marked lines (tests write loops between markers, one assignment a line,
/// all at one level) as IR, through [`roll_all`] and [`finish`], printed.
pub(super) fn reroll(
    lines: Vec<Line>,
    var: &mut dyn FnMut(&str) -> String,
    bus_width: &dyn Fn(&str) -> Option<usize>,
    konst: &dyn Fn(&str) -> Option<(u64, usize)>,
) -> Vec<Line> {
    let mut ctx = Roll {
        var,
        bus_width,
        konst,
    };
    let level = lines.first().map_or(0, |l| l.0);
    let mut k = roll_all(marked(lines), &mut ctx);
    finish(&mut k);
    print::lines(&k, level)
}

/// Marked lines as statements: loops as [`Stmt::Unrolled`].
fn marked(lines: Vec<Line>) -> Vec<Stmt> {
    let mut out = vec![];
    let mut it = lines.into_iter();
    while let Some((_, l)) = it.next() {
        if let Some(head) = l.strip_prefix(MARK).and_then(|s| s.strip_prefix("loop ")) {
            let h: Vec<&str> = head.split(' ').collect();
            let mut iters: Vec<(usize, Vec<Line>)> = vec![];
            let mut depth = 0;
            for l in it.by_ref() {
                let rest = l.1.strip_prefix(MARK).unwrap_or("");
                if depth == 0 && rest == "end" {
                    break;
                }
                if let (0, Some(k)) = (depth, rest.strip_prefix("iter ")) {
                    iters.push((k.parse().unwrap_or(0), vec![]));
                    continue;
                }
                depth += usize::from(rest.starts_with("loop "));
                depth -= usize::from(rest == "end");
                if let Some(last) = iters.last_mut() {
                    last.1.push(l);
                }
            }
            out.push(Stmt::Unrolled {
                index: h[0].to_string(),
                from: h[1].parse().unwrap_or(0),
                to: h[2].parse().unwrap_or(0),
                iters: iters.into_iter().map(|(k, b)| (k, marked(b))).collect(),
            });
        } else if let Some((t, v)) = l.strip_suffix(';').and_then(|l| l.split_once(" = ")) {
            out.push(crate::hdl::ir::tests::set(0, t, v));
        }
    }
    out
}

mod rolling {
    use super::*;

    /// Rerolled with names as they are and no constants.
    pub(super) fn reroll_plain(v: Vec<Line>) -> Vec<Line> {
        reroll(
            v,
            &mut |i: &str| i.to_string(),
            &|_: &str| None,
            &|_: &str| None,
        )
    }

    fn run(lines: &[(usize, &str)]) -> Vec<String> {
        let v: Vec<Line> = lines.iter().map(|(l, s)| (*l, s.to_string())).collect();
        reroll_plain(v)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect()
    }

    #[test]
    fn affine_bus_indices_roll_and_anything_else_unrolls() {
        let rolled = run(&[
            (2, &loop_begin("l", 0, 3)),
            (2, &iteration(0)),
            (2, "x[0 +: 8] = a[8 +: 8] & e[2];"),
            (2, &iteration(1)),
            (2, "x[8 +: 8] = a[16 +: 8] & e[1];"),
            (2, &iteration(2)),
            (2, "x[16 +: 8] = a[24 +: 8] & e[0];"),
            (2, &loop_end()),
        ]);
        assert_eq!(
            rolled,
            [
                "2:for (l = 0; l < 3; l = l + 1) begin",
                "3:x[l * 8 +: 8] = a[l * 8 + 8 +: 8] & e[2 - l];",
                "2:end"
            ]
        );
        // A literal or a name that changes, or a [hi:lo] range: unrolled.
        for (a, b) in [
            ("x[0] = 8'd0;", "x[1] = 8'd1;"),
            ("x_0 = y;", "x_1 = y;"),
            ("x[7:0] = y;", "x[15:8] = y;"),
        ] {
            let out = run(&[
                (2, &loop_begin("l", 0, 2)),
                (2, &iteration(0)),
                (2, a),
                (2, &iteration(1)),
                (2, b),
                (2, &loop_end()),
            ]);
            assert_eq!(out, [format!("2:{a}"), format!("2:{b}")]);
        }
    }

    #[test]
    fn an_index_of_a_group_of_lanes_rolls_as_a_quotient() {
        let mut v = vec![(2, loop_begin("l", 0, 8))];
        for l in 0..8 {
            v.push((2, iteration(l)));
            v.push((2, format!("en[{l}] = g_en[{}];", l / 4 + 1)));
        }
        v.push((2, loop_end()));
        let v: Vec<(usize, &str)> = v.iter().map(|(l, s)| (*l, s.as_str())).collect();
        assert_eq!(
            run(&v),
            [
                "2:for (l = 0; l < 8; l = l + 1) begin",
                "3:en[l] = g_en[l / 4 + 1];",
                "2:end"
            ]
        );
        // Neither affine nor a quotient: unrolled.
        let out = run(&[
            (2, &loop_begin("l", 0, 3)),
            (2, &iteration(0)),
            (2, "x[0] = y[0];"),
            (2, &iteration(1)),
            (2, "x[1] = y[0];"),
            (2, &iteration(2)),
            (2, "x[2] = y[2];"),
            (2, &loop_end()),
        ]);
        assert_eq!(out.len(), 3, "{out:?}");
    }

    #[test]
    fn nested_loops_roll_inside_out() {
        let mut v = vec![(2, loop_begin("l", 0, 2))];
        for l in 0..2 {
            v.push((2, iteration(l)));
            v.push((2, loop_begin("k", 0, 2)));
            for k in 0..2 {
                v.push((2, iteration(k)));
                v.push((2, format!("r[{} +: 4] = w[{}];", (l * 2 + k) * 4, l)));
            }
            v.push((2, loop_end()));
        }
        v.push((2, loop_end()));
        let out: Vec<String> = reroll_plain(v)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect();
        assert_eq!(
            out,
            [
                "2:for (l = 0; l < 2; l = l + 1) begin",
                "3:for (k = 0; k < 2; k = k + 1) begin",
                "4:r[k * 4 + l * 8 +: 4] = w[l];",
                "3:end",
                "2:end"
            ]
        );
    }
}

mod index_tests {
    use super::*;

    /// One line an iteration of a loop `k` over `from..from + lines.len()`,
    /// rolled with the constants `s_*` (0, 1, 2, ...: their suffix), `d_*`
    /// (9, 8, ...), `o_*` (1, 2, ...), `p_*` (1, 2, 4, 8) and `w_*` (their
    /// suffix, 2 bits), all 6 bits wide but `w_*`.
    fn roll_consts(from: usize, lines: &[String]) -> Vec<String> {
        let mut v = vec![(2, loop_begin("k", from, from + lines.len()))];
        for (n, l) in lines.iter().enumerate() {
            v.push((2, iteration(from + n)));
            v.push((2, l.clone()));
        }
        v.push((2, loop_end()));
        let konst = |name: &str| -> Option<(u64, usize)> {
            let (stem, k) = name.split_once('_')?;
            let k: u64 = k.parse().ok()?;
            match stem {
                "s" => Some((k, 6)),
                "d" => Some((9 - k, 6)),
                "o" => Some((k + 1, 6)),
                "p" => Some((1 << k, 6)),
                "w" => Some((k, 2)),
                _ => None,
            }
        };
        reroll(v, &mut |i: &str| i.to_string(), &|_: &str| None, &konst)
            .into_iter()
            .map(|(l, s)| format!("{l}:{s}"))
            .collect()
    }

    #[test]
    fn constants_that_follow_the_index_are_written_from_it() {
        let lines = |f: &dyn Fn(usize) -> String| (0..4).map(f).collect::<Vec<_>>();
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("e[{k}] = a == s_{k};"))),
            [
                "2:for (k = 0; k < 4; k = k + 1) begin",
                "3:e[k] = a == k[5:0];",
                "2:end"
            ]
        );
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("x[{k}] = a >> d_{k};")))[1],
            "3:x[k] = a >> (6'd9 - k[5:0]);"
        );
        assert_eq!(
            roll_consts(0, &lines(&|k| format!("x[{k}] = a + o_{k};")))[1],
            "3:x[k] = a + (k[5:0] + 6'd1);"
        );
        // The index's own constants from 1, and the index less one.
        let from_one: Vec<String> = (1..4)
            .map(|k| format!("x[{k}] = s_{k} + o_{};", k - 1))
            .collect();
        assert_eq!(roll_consts(1, &from_one)[1], "3:x[k] = k[5:0] + k[5:0];");
        let less: Vec<String> = (1..4).map(|k| format!("x[{k}] = s_{};", k - 1)).collect();
        assert_eq!(roll_consts(1, &less)[1], "3:x[k] = (k[5:0] - 6'd1);");
        // Not the index: values that do not follow it, a select of the
        // constant, or an index the constant's width does not hold.
        for (from, l) in [
            (0, lines(&|k| format!("x[{k}] = a & p_{k};"))),
            (0, lines(&|k| format!("x[{k}] = s_{k}[0];"))),
            (
                2,
                (2..6).map(|k| format!("x[{k}] = w_{};", k - 2)).collect(),
            ),
        ] {
            let out = roll_consts(from, &l);
            assert_eq!(out.len(), l.len(), "{out:?}");
        }
    }

    #[test]
    fn statements_writing_one_name_stay_in_one_loop() {
        // `c_x` is written by the second and third statements: one loop,
        // in their order (the third's value last), though only the first
        // and third share a name otherwise.
        let mut v = vec![(2, loop_begin("k", 0, 2))];
        for k in 0..2 {
            v.push((2, iteration(k)));
            v.push((2, format!("t[{k}] = a[{k}];")));
            v.push((2, format!("c_x[{k}] = e[{k}];")));
            v.push((2, format!("c_x[{k}] = t[{k}];")));
        }
        v.push((2, loop_end()));
        let out: Vec<String> = super::rolling::reroll_plain(v)
            .into_iter()
            .map(|(_, s)| s)
            .collect();
        assert_eq!(
            out,
            [
                "for (k = 0; k < 2; k = k + 1) begin",
                "t[k] = a[k];",
                "c_x[k] = e[k];",
                "c_x[k] = t[k];",
                "end"
            ]
        );
    }
}

mod copy_tests {
    use super::*;

    #[test]
    fn a_loop_copying_every_lane_is_one_assignment() {
        assert_eq!(
            whole_bus("va_d[k] = va_q[k];", "k", 0, 6, &|_| Some(6)),
            Some("va_d = va_q;".into())
        );
        assert_eq!(
            whole_bus(
                "x_d[k * 16 + \u{4}0 +: 16] = x_q[k * 16 + \u{4}0 +: 16];",
                "k",
                0,
                6,
                &|_| Some(96)
            ),
            Some("x_d = x_q;".into())
        );
        // not every lane, or another lane
        assert_eq!(whole_bus("a[k] = b[k];", "k", 1, 6, &|_| Some(6)), None);
        assert_eq!(whole_bus("a[k] = b[k];", "k", 0, 5, &|_| Some(6)), None);
        assert_eq!(whole_bus("a[k] = b[k + 1];", "k", 0, 6, &|_| Some(6)), None);
        // one value to every lane
        assert_eq!(
            whole_bus("a[k * 25 +: 25] = $signed(x);", "k", 0, 4, &|_| Some(100)),
            Some("a = {4{($signed(x))}};".into())
        );
        assert_eq!(
            whole_bus("a[k] = b == c;", "k", 0, 4, &|_| Some(4)),
            Some("a = {4{(b == c)}};".into())
        );
        assert_eq!(
            whole_bus("a[k] = en;", "k", 0, 4, &|_| Some(4)),
            Some("a = {4{en}};".into())
        );
        assert_eq!(whole_bus("a[k] = b[k] & c;", "k", 0, 4, &|_| Some(4)), None);
    }
}

mod ir_in_ir_out {
    use super::*;
    use crate::hdl::ir::tests::{set, unrolled};

    fn roll_plain(k: Vec<Stmt>, widths: &dyn Fn(&str) -> Option<usize>) -> Vec<Stmt> {
        let mut var = |i: &str| i.to_string();
        let mut ctx = Roll {
            var: &mut var,
            bus_width: widths,
            konst: &|_: &str| None,
        };
        let mut k = roll_all(k, &mut ctx);
        finish(&mut k);
        k
    }

    fn guarded(k: usize, guard: bool) -> Vec<Stmt> {
        let store = set(1, &format!("x[{k}]"), &format!("y[{}]", k + 1));
        if !guard {
            return vec![store];
        }
        vec![Stmt::If {
            cond: Expr::bit(format!("e[{k}]")),
            then: vec![store],
            otherwise: Else::None,
        }]
    }

    #[test]
    fn iterations_of_one_structure_roll_into_a_for() {
        let k = vec![unrolled((0..3).map(|k| guarded(k, true)).collect())];
        assert_eq!(
            roll_plain(k, &|_| None),
            vec![Stmt::For {
                var: "k".into(),
                from: 0,
                to: 3,
                body: vec![Stmt::If {
                    cond: Expr::bit("e[k]"),
                    then: vec![set(1, "x[k]", "y[k + 1]")],
                    otherwise: Else::None,
                }],
            }]
        );
    }

    #[test]
    fn iterations_of_different_structures_stay_unrolled() {
        let iters: Vec<Vec<Stmt>> = (0..3).map(|k| guarded(k, k != 1)).collect();
        let flat: Vec<Stmt> = iters.iter().flatten().cloned().collect();
        assert_eq!(roll_plain(vec![unrolled(iters)], &|_| None), flat);
    }

    #[test]
    fn a_copy_of_every_lane_is_one_whole_assignment() {
        let iters = (0..4)
            .map(|k| vec![set(2, &format!("a[{k}]"), &format!("b[{k}]"))])
            .collect();
        let k = roll_plain(vec![unrolled(iters)], &|_| Some(4));
        assert_eq!(k.len(), 1);
        let (t, v) = k[0].as_assign().expect("an assignment");
        assert_eq!((t.text.as_str(), t.whole, t.sym), ("a", true, 2));
        assert_eq!((v.text.as_str(), v.width), ("b", 4));
    }
}
