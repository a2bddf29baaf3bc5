//! Regression of the core's input frame synchroniser (`rtl::FrameSync`)
//! against `model::framing::frame_beats`: clean frames back to back, frames
//! cut short by an early `tuser`, frames too long, beats before the first
//! `tuser`, misplaced `tlast`s, 1-pixel frames; with and without random input
//! gaps and output backpressure, and with random initial register values.

mod common;

use common::*;
use dwt_stereo::hdl::{emit, Design};
use dwt_stereo::model::framing::{frame_beats, Beat};
use dwt_stereo::rtl::FrameSync;
use dwt_stereo::sim::{build, BuildOptions, Channel, Reset, RunOptions, Simulator, StreamSpec};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: Some(Reset {
            port: "reset_n".into(),
            active_high: false,
        }),
        input: Channel::handshake("s_tvalid", "s_tready", &["s_tdata", "s_tuser", "s_tlast"]),
        output: Channel::handshake(
            "out_valid",
            "out_ready",
            &["out_data", "out_sof", "tlast_errors"],
        ),
    }
}

fn emit_sync(w: usize, h: usize) -> Design {
    let mut b = FrameSync::new(w, h).unwrap();
    emit(&mut b, "frame_sync", &format!("frame sync, W={w} H={h}")).unwrap()
}

fn simulator(w: usize, h: usize, opts: &BuildOptions) -> Simulator {
    build(&emit_sync(w, h), &spec(), opts).unwrap()
}

/// A stream mixing clean, short and long frames and junk, with exact tlast
/// except where `bad_tlast` flips it.
fn stream(w: usize, h: usize, rng: &mut StdRng) -> Vec<Beat> {
    let n = w * h;
    let mut v = vec![];
    let push_frame = |v: &mut Vec<Beat>, len: usize, rng: &mut StdRng, bad_tlast: bool| {
        for k in 0..len {
            let mut eol = k % w == w - 1;
            if bad_tlast && rng.gen_bool(0.2) {
                eol = !eol;
            }
            v.push(Beat {
                data: rng.gen::<u64>() & ((1 << 48) - 1),
                sof: k == 0,
                eol,
            });
        }
    };
    // junk before the first tuser
    for _ in 0..3 {
        v.push(Beat {
            data: 7,
            sof: false,
            eol: false,
        });
    }
    push_frame(&mut v, n, rng, false);
    push_frame(&mut v, n, rng, false);
    push_frame(&mut v, n / 2 + 1, rng, false); // cut short
    push_frame(&mut v, n + 5, rng, true); // too long, bad tlasts
    push_frame(&mut v, 1, rng, false); // cut right after its first beat
    push_frame(&mut v, n, rng, true);
    v
}

fn check(sim: &Simulator, w: usize, h: usize, beats: &[Beat], opts: &RunOptions, what: &str) {
    let f = frame_beats(beats, w, h);
    let want: Vec<Vec<u64>> = f
        .frames
        .iter()
        .flat_map(|fr| {
            fr.iter()
                .enumerate()
                .map(|(k, &d)| vec![d, u64::from(k == 0)])
        })
        .collect();
    let input: Vec<Vec<u64>> = beats
        .iter()
        .map(|b| vec![b.data, u64::from(b.sof), u64::from(b.eol)])
        .collect();
    let run = sim.run(&input, want.len(), opts).unwrap();
    let got: Vec<Vec<u64>> = run.outputs.iter().map(|o| o[..2].to_vec()).collect();
    assert_same_stream(
        &format!("frame sync {w}x{h} {what}"),
        &got,
        &want,
        |i, v| {
            format!(
                "frame {}, pixel {}: data {:#x} sof {}",
                i / (w * h),
                i % (w * h),
                v[0],
                v[1]
            )
        },
    );
    let last = run.outputs.last().expect("some output");
    assert_eq!(last[2], f.tlast_errors, "{what}: tlast error count");
    if w * h >= 8 {
        assert!(f.tlast_errors > 0, "the stream has misplaced tlasts");
    }
}

fn regression(w: usize, h: usize, seed: u64) {
    let sim = simulator(w, h, &build_opts());
    let mut rng = StdRng::seed_from_u64(seed);
    let beats = stream(w, h, &mut rng);
    check(&sim, w, h, &beats, &RunOptions::default(), "streaming");
    check(
        &sim,
        w,
        h,
        &beats,
        &RunOptions {
            seed,
            idle: 0.3,
            backpressure: 0.4,
            ..RunOptions::default()
        },
        "with stalls",
    );
}

#[test]
fn frame_sync_typical_sizes() {
    regression(7, 5, 1);
    regression(16, 3, 2);
}

#[test]
fn frame_sync_one_column_and_one_pixel_frames() {
    regression(1, 4, 3);
    regression(1, 1, 4);
}

#[test]
fn frame_sync_random_initial_state_and_lint() {
    let opts = BuildOptions {
        x_unique: true,
        ..build_opts()
    };
    let sim = simulator(9, 4, &opts);
    let mut rng = StdRng::seed_from_u64(5);
    let beats = stream(9, 4, &mut rng);
    check(
        &sim,
        9,
        4,
        &beats,
        &RunOptions {
            x_seed: Some(3),
            seed: 3,
            idle: 0.2,
            backpressure: 0.2,
            ..RunOptions::default()
        },
        "random init",
    );
    assert_lint_clean(&emit_sync(1280, 720));
}
