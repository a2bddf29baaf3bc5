//! Regression of the cost-volume unit (CVC) against the golden model
//! (`model::cost::cost_slice`, i.e. `CostParams::cost` per d with cost_max
//! where x < d), output by output, in Verilator: dmax 4, 16, 20 and 64, rows
//! narrower than, equal to and wider than dmax, two sets of cost constants,
//! random (full 9-bit gradient range), extreme and real (synthetic pair)
//! inputs, back-to-back frames, stalls, random initial values, lint, and one
//! emitted CCU module for all dmax units.

mod common;

use common::*;
use dwt_stereo::config::CoreConfig;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::cost::{cost_slice, CostParams, ViewSamples};
use dwt_stereo::model::dwt::dwt_vertical;
use dwt_stereo::model::frame::{Frame, Rgb};
use dwt_stereo::model::grey::{gradient_x, grey_frame};
use dwt_stereo::rtl::cvc::CvcParamError;
use dwt_stereo::rtl::pixel::pack;
use dwt_stereo::rtl::{cost_vector_bits, Cvc, GreyGradSample};
use dwt_stereo::sim::{build, yosys_synth_xc7, Channel, Reset, RunOptions, Simulator, StreamSpec};
use dwt_stereo::synthetic;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("in_valid", "in_ready", &["in_data", "in_sof"]),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_guide", "out_sof", "out_eol"],
        ),
    }
}

fn paper() -> CostParams {
    CostParams::from_config(&CoreConfig::paper())
}

/// Other constants: both shifts non-zero, larger thresholds (max 200).
fn other_params() -> CostParams {
    let mut c = CoreConfig::paper();
    c.tc = 20;
    c.tg = 10;
    c.alpha_color_shift = 1;
    c.alpha_grad_shift = 2;
    CostParams::from_config(&c)
}

fn emit_cvc(w: usize, dmax: usize, p: &CostParams) -> Design {
    let header = format!("CVC, W={w} dmax={dmax} params {p:?}");
    macro_rules! go {
        ($($d:literal),*) => {
            match dmax {
                $($d => emit(
                    &mut Cvc::<{ cost_vector_bits($d) }>::new(w, dmax, p).unwrap(),
                    "cvc",
                    &header,
                )
                .unwrap(),)*
                _ => panic!("no test instance for dmax {dmax}"),
            }
        };
    }
    go!(4, 8, 16, 20, 64)
}

/// One build per parameter point, with `x_unique` so that the same binary
/// also runs the random-initial-value checks (without `x_seed` registers
/// start at zero, as in a plain build).
fn simulator(w: usize, dmax: usize, p: &CostParams) -> Simulator {
    let mut o = build_opts();
    o.x_unique = true;
    build(&emit_cvc(w, dmax, p), &spec(), &o).unwrap()
}

/// What the CVC sees per pixel (the grey + gradient block's output).
#[derive(Clone)]
struct Input {
    left: Frame<Rgb>,
    right: Frame<Rgb>,
    grey_l: Frame<u8>,
    grey_r: Frame<u8>,
    grad_l: Frame<i16>,
    grad_r: Frame<i16>,
}

impl Input {
    fn w(&self) -> usize {
        self.left.w
    }
    fn h(&self) -> usize {
        self.left.h
    }
}

fn from_views(left: Frame<Rgb>, right: Frame<Rgb>) -> Input {
    let (gl, gr) = (grey_frame(&left), grey_frame(&right));
    Input {
        grad_l: gradient_x(&gl),
        grad_r: gradient_x(&gr),
        grey_l: gl,
        grey_r: gr,
        left,
        right,
    }
}

/// Independent random values in every field, gradients over the whole
/// 9-bit range (-256..=255), so every CCU path is exercised.
fn random_input(w: usize, h: usize, rng: &mut StdRng) -> Input {
    let mut rgb = || Frame::from_fn(w, h, |_, _| [rng.gen(), rng.gen(), rng.gen()]);
    let (left, right) = (rgb(), rgb());
    let mut g8 = || Frame::from_fn(w, h, |_, _| rng.gen::<u8>());
    let (grey_l, grey_r) = (g8(), g8());
    let mut g9 = || Frame::from_fn(w, h, |_, _| rng.gen_range(-256i16..=255));
    let (grad_l, grad_r) = (g9(), g9());
    Input {
        left,
        right,
        grey_l,
        grey_r,
        grad_l,
        grad_r,
    }
}

/// Small differences around the thresholds (costs below and at the caps).
fn near_input(w: usize, h: usize, rng: &mut StdRng) -> Input {
    let left = Frame::from_fn(w, h, |_, _| [rng.gen_range(100..110); 3]);
    let right = Frame::from_fn(w, h, |_, _| {
        [
            rng.gen_range(95..115),
            rng.gen_range(95..115),
            rng.gen_range(95..115),
        ]
    });
    from_views(left, right)
}

/// Flat, saturated and opposite pictures; largest gradient differences.
fn extreme_inputs(w: usize, h: usize) -> Vec<Input> {
    let flat = |v: u8| Frame::new(w, h, [v; 3]);
    let cols = Frame::from_fn(w, h, |x, _| if x % 2 == 0 { [255; 3] } else { [0; 3] });
    let inv = cols.map(|p| [255 - p[0], 255 - p[1], 255 - p[2]]);
    let mut sat = from_views(flat(255), flat(0));
    sat.grad_l = Frame::new(w, h, 255);
    sat.grad_r = Frame::new(w, h, -256);
    vec![
        from_views(flat(0), flat(0)),
        from_views(flat(255), flat(255)),
        from_views(flat(0), flat(255)),
        sat,
        from_views(cols, inv),
    ]
}

/// The half-resolution synthetic pair, cropped to `w x h`.
fn real_input(w: usize, h: usize, seed: u64) -> Input {
    let s = synthetic::generate(w.max(32), (2 * h).max(32), seed).unwrap();
    let crop = |f: &Frame<Rgb>| {
        let d = dwt_vertical(f);
        Frame::from_fn(w, h, |x, y| d.get(x, y))
    };
    from_views(crop(&s.left), crop(&s.right))
}

fn stimulus(frames: &[Input]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for i in 0..f.left.data.len() {
            let w = GreyGradSample::pack(
                pack(f.left.data[i], f.right.data[i]),
                [f.grey_l.data[i], f.grey_r.data[i]],
                [f.grad_l.data[i], f.grad_r.data[i]],
            );
            v.push(vec![w[0], w[1], u64::from(i == 0)]);
        }
    }
    v
}

/// Expected beats: the golden cost slices packed d = 0 lowest, the left
/// grey, sof and eol.
fn expected(frames: &[Input], dmax: usize, p: &CostParams) -> Vec<Vec<u64>> {
    let words = cost_vector_bits(dmax).div_ceil(64);
    let mut v = vec![];
    for f in frames {
        let l = ViewSamples {
            rgb: &f.left,
            grad: &f.grad_l,
        };
        let r = ViewSamples {
            rgb: &f.right,
            grad: &f.grad_r,
        };
        let slices: Vec<Frame<u8>> = (0..dmax).map(|d| cost_slice(p, &l, &r, d, false)).collect();
        for y in 0..f.h() {
            for x in 0..f.w() {
                let mut s = vec![0u64; words];
                for (d, sl) in slices.iter().enumerate() {
                    s[d / 8] |= (sl.get(x, y) as u64) << (8 * (d % 8));
                }
                s.push(f.grey_l.get(x, y) as u64);
                s.push(u64::from(x == 0 && y == 0));
                s.push(u64::from(x + 1 == f.w()));
                v.push(s);
            }
        }
    }
    v
}

fn costs_of(v: &[u64], dmax: usize) -> Vec<u8> {
    (0..dmax)
        .map(|d| (v[d / 8] >> (8 * (d % 8))) as u8)
        .collect()
}

fn check(
    sim: &Simulator,
    dmax: usize,
    p: &CostParams,
    frames: &[Input],
    opts: &RunOptions,
    what: &str,
) {
    let (w, h) = (frames[0].w(), frames[0].h());
    let want = expected(frames, dmax, p);
    let run = sim.run(&stimulus(frames), want.len(), opts).unwrap();
    let words = cost_vector_bits(dmax).div_ceil(64);
    // On a mismatch, name the first disparity whose cost differs.
    let first_bad = run
        .outputs
        .iter()
        .zip(&want)
        .find(|(g, m)| g != m)
        .and_then(|(g, m)| {
            let (cg, cm) = (costs_of(g, dmax), costs_of(m, dmax));
            (0..dmax).find(|&d| cg[d] != cm[d])
        });
    assert_same_stream(
        &format!("CVC W={w} dmax={dmax} {what} (first differing d: {first_bad:?})"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / (w * h), (i % (w * h)) / w, i % w);
            format!(
                "frame {fr}, row {y}, x {x}: costs {:?} guide {} sof {} eol {}",
                costs_of(v, dmax),
                v[words],
                v[words + 1],
                v[words + 2]
            )
        },
    );
    if opts.idle == 0.0 && opts.backpressure == 0.0 {
        let n_in = (w * h * frames.len()) as u64;
        assert!(
            run.cycles <= n_in + 4 + opts.drain_cycles as u64,
            "throughput: {} cycles for {n_in} input pixels",
            run.cycles
        );
    }
}

fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}

/// Random, near-threshold, extreme and real frames back to back, with and
/// without stalls.
fn regression(w: usize, h: usize, dmax: usize, p: &CostParams, seed: u64) {
    let sim = simulator(w, dmax, p);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_inputs(w, h);
    frames.push(random_input(w, h, &mut rng));
    frames.push(near_input(w, h, &mut rng));
    frames.push(real_input(w, h, seed));
    frames.push(random_input(w, h, &mut rng));
    check(&sim, dmax, p, &frames, &RunOptions::default(), "streaming");
    check(&sim, dmax, p, &frames, &stalls(seed), "with stalls");
}

#[test]
fn cvc_dmax4_rows_of_3_and_4() {
    for (w, s) in [(3, 1), (4, 2)] {
        regression(w, 3, 4, &paper(), s);
    }
}

#[test]
fn cvc_dmax16_rows_of_16_and_50() {
    regression(16, 3, 16, &paper(), 4);
    regression(50, 3, 16, &paper(), 5);
}

#[test]
fn cvc_dmax20_not_a_power_of_two_both_cost_constants() {
    regression(20, 3, 20, &paper(), 7);
    regression(45, 2, 20, &other_params(), 8);
}

#[test]
fn cvc_dmax64_rows_of_64_and_1280() {
    regression(64, 3, 64, &paper(), 9);
    let (w, h) = (1280, 2);
    let sim = simulator(w, 64, &paper());
    let mut rng = StdRng::seed_from_u64(10);
    let frames = vec![real_input(w, h, 10), random_input(w, h, &mut rng)];
    check(&sim, 64, &paper(), &frames, &stalls(10), "with stalls");
}

#[test]
fn cvc_random_initial_values_are_reset() {
    // Registers start random: the reset must clear the control state, and
    // the shift register's stale entries must never be matched.
    let (w, h, dmax) = (50, 3, 16);
    let sim = simulator(w, dmax, &paper());
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_input(w, h, &mut rng), real_input(w, h, 11)];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(
            &sim,
            dmax,
            &paper(),
            &frames,
            &o,
            &format!("x-initial seed {x_seed}"),
        );
    }
}

#[test]
fn cvc_resynchronises_on_frame_start() {
    // A frame cut mid-row, then a full frame: the cut one's outputs are
    // those of its pixels, and the next frame's first row matches nothing
    // of the cut row.
    let (w, h, dmax) = (50, 3, 16);
    let sim = simulator(w, dmax, &paper());
    let mut rng = StdRng::seed_from_u64(12);
    let part = random_input(w, h, &mut rng);
    let full = random_input(w, h, &mut rng);
    let cut = w + w / 2;
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(cut);
    let mut want = expected(&[part], dmax, &paper())[..cut].to_vec();
    want.extend(expected(std::slice::from_ref(&full), dmax, &paper()));
    input.extend(stimulus(&[full]));
    let run = sim.run(&input, want.len(), &stalls(12)).unwrap();
    assert_same_stream("CVC resync", &run.outputs, &want, |i, v| {
        format!("output #{i}: {:x?}", v)
    });
}

#[test]
fn cvc_emits_one_ccu_module_and_is_lint_clean() {
    let d = emit_cvc(1280, 64, &paper());
    assert_eq!(d, emit_cvc(1280, 64, &paper()));
    assert_lint_clean(&d);
    let ccus: Vec<_> = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("module cvc_ccu ") || m.name.contains("ccu"))
        .filter(|m| m.name == "cvc_ccu")
        .collect();
    assert_eq!(
        ccus.len(),
        1,
        "modules: {:?}",
        d.modules().iter().map(|m| &m.name).collect::<Vec<_>>()
    );
    assert_eq!(ccus[0].instances, 64);
    // No other module is a CCU under another name.
    let bodies_with_abs: usize = d
        .modules()
        .iter()
        .filter(|m| m.text.contains("t_col"))
        .count();
    assert_eq!(bodies_with_abs, 1);
    assert_eq!(d.port("out_data").map(|p| p.width), Some(512));
    assert_eq!(d.port("in_data").map(|p| p.width), Some(82));
    for (w, dmax) in [(4, 4), (45, 20)] {
        assert_lint_clean(&emit_cvc(w, dmax, &other_params()));
    }
}

#[test]
fn cvc_rejects_bad_parameters() {
    let p = paper();
    assert_eq!(
        Cvc::<{ cost_vector_bits(16) }>::new(100, 8, &p).err(),
        Some(CvcParamError::VectorWidth { v: 128, dmax: 8 })
    );
    assert!(matches!(
        Cvc::<{ cost_vector_bits(1) }>::new(100, 1, &p),
        Err(CvcParamError::Dmax { .. })
    ));
    assert!(matches!(
        Cvc::<{ cost_vector_bits(4) }>::new(0, 4, &p),
        Err(CvcParamError::Width { .. })
    ));
    let mut big = p;
    big.grad_shift = 7; // (4 << 7) > 255
    assert!(matches!(
        Cvc::<{ cost_vector_bits(4) }>::new(10, 4, &big),
        Err(CvcParamError::CostRange { .. })
    ));
    big.grad_shift = 40; // no overflow panic either
    assert!(Cvc::<{ cost_vector_bits(4) }>::new(10, 4, &big).is_err());
}

fn synthesis_check(w: usize, dmax: usize) {
    let r = yosys_synth_xc7(&emit_cvc(w, dmax, &paper())).unwrap();
    println!(
        "CVC W={w} dmax={dmax} yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
    // every CCU keeps its two register stages (42 bits): nothing was
    // optimised away by accident
    assert!(r.ffs() >= 42 * dmax as u64, "{:?}", r.cells);
}

#[test]
fn cvc_dmax8_synthesises_without_latches_or_dsps() {
    synthesis_check(1280, 8);
}

/// The dmax = 64 cell counts for the report (about a minute of yosys):
/// `cargo test --release --test cvc -- --ignored --nocapture`.
#[test]
#[ignore = "about a minute of yosys; run with --ignored for the dmax=64 numbers"]
fn cvc_dmax64_synthesis_report() {
    synthesis_check(1280, 64);
}
