//! Regression of the IDWT up-sampler block against the golden model
//! (`model::upsample::upsample_rows`, average mode, both maps at once),
//! output by output, in Verilator: several frame sizes (two widths, even and
//! odd full heights, 1-pixel edges), random, extreme and realistic maps (the
//! model's own half-resolution WTA maps of synthetic pairs), back-to-back
//! frames, with and without random input gaps and output backpressure,
//! random register/memory initial values, a frame cut short by a new frame
//! start, lint and block-RAM mapping.

mod common;

use common::*;
use dwt_stereo::config::{CoreConfig, UpsampleMode};
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::frame::Frame;
use dwt_stereo::model::run_model;
use dwt_stereo::model::upsample::upsample_rows;
use dwt_stereo::rtl::disparity::{pack_pair, unpack_pair};
use dwt_stereo::rtl::UpsampleAverage;
use dwt_stereo::sim::{
    build, yosys_synth_xc7, BuildOptions, Channel, Reset, RunOptions, SimRun, Simulator, StreamSpec,
};
use dwt_stereo::synthetic;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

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
            &["out_data", "out_sof", "out_eol"],
        ),
    }
}

fn emit_up(w: usize, h: usize) -> Design {
    let mut u = UpsampleAverage::new(w, h).expect("valid size");
    emit(
        &mut u,
        "upsample",
        &format!("IDWT up-sampler (average), W={w} H={h}"),
    )
    .expect("emits")
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Simulator {
    build(&emit_up(w, h), &spec(), opts).expect("verilator build")
}

/// Half-resolution left and right maps of one frame.
#[derive(Clone)]
struct Half {
    l: Frame<u8>,
    r: Frame<u8>,
}

fn random_half(w: usize, h2: usize, rng: &mut StdRng) -> Half {
    let mut f = || Frame::from_fn(w, h2, |_, _| rng.gen());
    Half { l: f(), r: f() }
}

/// All-zero against all-max (sum 510), rows alternating 255/254 and 0/1 (odd
/// sums, floor), a single non-zero pixel on the last row.
fn extreme_halves(w: usize, h2: usize) -> Vec<Half> {
    let flat = |v: u8| Frame::new(w, h2, v);
    let rows = |a: u8, b: u8| Frame::from_fn(w, h2, |_, k| if k % 2 == 0 { a } else { b });
    let mut last = Frame::new(w, h2, 0u8);
    last.set(w - 1, h2 - 1, 255);
    vec![
        Half {
            l: flat(0),
            r: flat(255),
        },
        Half {
            l: flat(255),
            r: flat(0),
        },
        Half {
            l: rows(255, 254),
            r: rows(0, 1),
        },
        Half {
            l: last.clone(),
            r: Frame::from_fn(w, h2, |x, k| ((x + 3 * k) % 7) as u8 * 40),
        },
    ]
}

/// The model's own WTA maps of synthetic pairs (full size `w x h`).
fn realistic_halves(w: usize, h: usize) -> Vec<Half> {
    [1u64, 2]
        .iter()
        .map(|&seed| {
            let p = synthetic::generate(w, h, seed).expect("synthetic pair");
            let mut cfg = CoreConfig::paper();
            cfg.dmax = p.dmax;
            let out = run_model(&cfg, &p.left, &p.right).expect("model runs");
            // the model's own up-sampled maps are what we compare against
            assert_eq!(out.full_left, up(&out.half_left, h));
            assert_eq!(out.full_right, up(&out.half_right, h));
            Half {
                l: out.half_left,
                r: out.half_right,
            }
        })
        .collect()
}

fn up(half: &Frame<u8>, h: usize) -> Frame<u8> {
    // greys are not used in average mode
    let g = Frame::new(half.w, half.h, 0u8);
    let gf = Frame::new(half.w, h, 0u8);
    upsample_rows(half, h, UpsampleMode::Average, &g, &gf)
}

fn stimulus(frames: &[Half]) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        for (i, (l, r)) in f.l.data.iter().zip(&f.r.data).enumerate() {
            v.push(vec![pack_pair(*l, *r), u64::from(i == 0)]);
        }
    }
    v
}

fn expected(frames: &[Half], h: usize) -> Vec<Vec<u64>> {
    let mut v = vec![];
    for f in frames {
        let (l, r) = (up(&f.l, h), up(&f.r, h));
        for y in 0..h {
            for x in 0..l.w {
                v.push(vec![
                    pack_pair(l.get(x, y), r.get(x, y)),
                    u64::from(x == 0 && y == 0),
                    u64::from(x + 1 == l.w),
                ]);
            }
        }
    }
    v
}

fn check(
    sim: &Simulator,
    w: usize,
    h: usize,
    frames: &[Half],
    opts: &RunOptions,
    what: &str,
) -> SimRun {
    let want = expected(frames, h);
    let run = sim
        .run(&stimulus(frames), want.len(), opts)
        .expect("simulation runs");
    let per_frame = w * h;
    assert_same_stream(
        &format!("up-sampler {w}x{h} {what}"),
        &run.outputs,
        &want,
        |i, v| {
            let (fr, y, x) = (i / per_frame, (i % per_frame) / w, i % w);
            let (l, r) = unpack_pair(v[0]);
            format!(
                "frame {fr}, full row {y} (half rows {}, {}), x {x}: left {l} right {r} sof {} eol {}",
                y / 2,
                if y % 2 == 1 { (y / 2 + 1).min(h.div_ceil(2) - 1) } else { y / 2 },
                v[1],
                v[2]
            )
        },
    );
    run
}

fn stalls(seed: u64) -> RunOptions {
    RunOptions {
        seed,
        idle: 0.3,
        backpressure: 0.3,
        ..RunOptions::default()
    }
}

fn full_regression(w: usize, h: usize, seed: u64, realistic: bool) {
    let h2 = h.div_ceil(2);
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(seed);
    let mut frames = extreme_halves(w, h2);
    frames.push(random_half(w, h2, &mut rng));
    frames.push(random_half(w, h2, &mut rng));
    if realistic {
        frames.extend(realistic_halves(w, h));
    }
    // Back-to-back input, output always ready: one output per cycle, plus a
    // gap of 3 cycles per frame (the next frame's first sample is taken
    // after the last read of the frame before, and is read one cycle later).
    let run = check(&sim, w, h, &frames, &RunOptions::default(), "streaming");
    let n_out = (frames.len() * w * h) as u64;
    let drain = RunOptions::default().drain_cycles as u64;
    assert!(
        run.cycles <= n_out + 3 * frames.len() as u64 + drain,
        "throughput: {} cycles for {n_out} outputs",
        run.cycles
    );
    check(&sim, w, h, &frames, &stalls(seed), "with stalls");
    check(
        &sim,
        w,
        h,
        &frames,
        &stalls(seed + 100),
        "with stalls (2nd pattern)",
    );
    // Input at the rate the DWT delivers it (about half the output rate):
    // the ring keeps the output side busy.
    let slow = RunOptions {
        seed: seed + 200,
        idle: 0.5,
        ..RunOptions::default()
    };
    check(&sim, w, h, &frames, &slow, "half-rate input");
    // Output mostly stalled: the writer runs ahead to the ring's limit and
    // must not overwrite a row the reader still needs.
    let fast_in = RunOptions {
        seed: seed + 300,
        backpressure: 0.7,
        ..RunOptions::default()
    };
    check(&sim, w, h, &frames, &fast_in, "slow output");
}

#[test]
fn upsample_37_wide_even_height() {
    full_regression(37, 10, 1, false);
}

#[test]
fn upsample_37_wide_odd_height() {
    full_regression(37, 9, 2, false);
}

#[test]
fn upsample_realistic_96_wide_even_and_odd_height() {
    full_regression(96, 40, 3, true);
    full_regression(96, 33, 4, true);
}

#[test]
fn upsample_single_pixel_edges() {
    // H = 1 and 2 (one half row), H = 3 (odd, two half rows), 1-pixel rows.
    for (w, h) in [(1, 1), (1, 2), (1, 5), (2, 1), (5, 2), (3, 3), (2, 7)] {
        full_regression(w, h, 10 + w as u64 * 7 + h as u64, false);
    }
}

#[test]
fn upsample_1280_wide() {
    let (w, h) = (1280, 5);
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(7);
    let frames = vec![random_half(w, 3, &mut rng), extreme_halves(w, 3).remove(2)];
    check(&sim, w, h, &frames, &stalls(7), "with stalls");
}

#[test]
fn upsample_resynchronises_on_frame_start() {
    // A frame cut in its first half row, then a full frame. While the writer
    // is on half row 0 the reader follows it one sample behind, so the cut
    // frame gives exactly the samples it delivered (full row 0, x < n), with
    // or without stalls; the next frame must come out exactly.
    let (w, h) = (37, 9);
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(8);
    let part = random_half(w, h.div_ceil(2), &mut rng);
    let full = random_half(w, h.div_ceil(2), &mut rng);
    let n = w / 2;
    let mut input = stimulus(std::slice::from_ref(&part));
    input.truncate(n);
    let mut want = expected(std::slice::from_ref(&part), h)[..n].to_vec();
    want.extend(expected(std::slice::from_ref(&full), h));
    input.extend(stimulus(&[full]));
    for seed in [8, 9] {
        let run = sim.run(&input, want.len(), &stalls(seed)).expect("runs");
        assert_same_stream("up-sampler resync", &run.outputs, &want, |i, v| {
            format!("output #{i}: {v:x?}")
        });
    }
}

#[test]
fn upsample_random_initial_values_are_reset() {
    let (w, h) = (37, 9);
    let mut opts = build_opts();
    opts.x_unique = true;
    let sim = simulator(w, h, &opts);
    let mut rng = StdRng::seed_from_u64(9);
    let frames = vec![random_half(w, 5, &mut rng), random_half(w, 5, &mut rng)];
    for x_seed in [1, 2, 3] {
        let o = RunOptions {
            x_seed: Some(x_seed),
            ..stalls(x_seed as u64)
        };
        check(&sim, w, h, &frames, &o, &format!("x-initial seed {x_seed}"));
    }
}

#[test]
fn upsample_rust_hdl_model_matches_golden() {
    let (w, h) = (4, 5);
    let mut rng = StdRng::seed_from_u64(11);
    let frames = vec![random_half(w, 3, &mut rng)];
    let input = stimulus(&frames);
    let want = expected(&frames, h);
    let mut m = UpsampleAverage::new(w, h).expect("valid size");
    m.connect_all();
    let mut got = vec![];
    let mut k = 0;
    for cycle in 0..(w * h + 20) {
        m.clock.next = false.into();
        m.reset_n.next = cycle >= 2;
        m.out_ready.next = true;
        let offer = cycle >= 2 && k < input.len();
        m.in_valid.next = offer;
        if offer {
            let (l, r) = unpack_pair(input[k][0]);
            m.in_data.next.l = (l as u64).into();
            m.in_data.next.r = (r as u64).into();
            m.in_sof.next = input[k][1] == 1;
        }
        settle(&mut m);
        if m.out_valid.val() {
            let d = m.out_data.val();
            got.push(vec![
                pack_pair(d.l.to_u64() as u8, d.r.to_u64() as u8),
                m.out_sof.val() as u64,
                m.out_eol.val() as u64,
            ]);
        }
        if offer && m.in_ready.val() {
            k += 1;
        }
        m.clock.next = true.into();
        settle(&mut m);
    }
    assert_same_stream("rust-hdl up-sampler", &got, &want, |i, v| {
        format!("output #{i}: {v:x?}")
    });
}

#[test]
fn upsample_emission_is_lint_clean_and_deterministic() {
    for (w, h) in [(1280, 720), (37, 9), (1, 1)] {
        let a = emit_up(w, h);
        assert_eq!(a, emit_up(w, h));
        assert_lint_clean(&a);
    }
    assert!(UpsampleAverage::new(0, 4).is_err());
    assert!(UpsampleAverage::new(4, 4097).is_err());
}

#[test]
fn upsample_1280_ring_is_block_ram() {
    let r = yosys_synth_xc7(&emit_up(1280, 720)).expect("yosys runs");
    println!(
        "up-sampler W=1280 H=720 yosys synth_xilinx cells: {:?}",
        r.cells
    );
    println!("LUTs {} FFs {}", r.luts(), r.ffs());
    // three 1280x16 row buffers: 20 Kbit each, more than one RAMB18E1
    let bram18 = r.count("RAMB18E1") + 2 * r.count("RAMB36E1");
    assert!(bram18 >= 6, "ring not in block RAM: {:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("RAM32")
            || k.starts_with("RAM64")
            || k.starts_with("RAM128")
            || k.starts_with("RAM256")),
        "LUTRAM used: {:?}",
        r.cells
    );
    assert_eq!(r.count("DSP48E1"), 0, "{:?}", r.cells);
    assert!(
        !r.cells.keys().any(|k| k.starts_with("LD")),
        "latch inferred: {:?}",
        r.cells
    );
    assert!(r.luts() < 600, "{} LUTs: {:?}", r.luts(), r.cells);
}
