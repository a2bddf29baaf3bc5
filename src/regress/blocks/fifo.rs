//! Regression of the stream FIFO (`rtl::fifo::StreamFifo`): the beats that
//! leave must be exactly the beats that entered (data and `sof`), in order,
//! none lost or duplicated. In Verilator at depth 2 and 640 (and at the
//! depths `pacer_depth` gives), two ways:
//! - *stream* mode (the harness's source and sink): random beats, full rate,
//!   random input gaps and output backpressure, patterns that keep it full
//!   or empty;
//! - *cycle* mode (every port driven and seen cycle by cycle, so valid and
//!   ready follow any pattern, and `in_ready` is observed): bursts, output
//!   stalls long enough to fill it, input gaps long enough to empty it. The
//!   accepted beats (`in_valid && in_ready`) must come out; an offered output
//!   beat must stay until taken; `in_ready` may be low only while `depth`
//!   beats are inside.
//!
//! Plus the throughput (one beat per cycle after the 3-cycle latency, also
//! when full), the DWT-burst pattern that `pacer_depth` is sized for, random
//! initial register and RAM values, and rust-hdl's own model of the kernel
//! (which also checks that `in_ready` does not follow `out_ready`
//! combinationally).

use anyhow::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rust_hdl::prelude::*;

use crate::hdl::{emit, Design};
use crate::regress::check::{ensure, same_stream, settle, stalls};
use crate::regress::Ctx;
use crate::rtl::fifo::pacer_depth;
use crate::rtl::StreamFifo;
use crate::sim::{build, Channel, Reset, RunOptions, SimRun, Simulator, StreamSpec};

cases! {
    depth2_stream => "fifo: depth 2, random beats, streaming, stalls, full and empty",
    depth640_stream => "fifo: depth 640, random beats, streaming, stalls, full and empty",
    depth2_patterns => "fifo: depth 2, cycle-by-cycle bursts and long stalls",
    depth640_patterns => "fifo: depth 640, long output stalls that fill it, long gaps that empty it",
    throughput => "fifo: one beat per cycle at full rate (also when full), latency 3",
    pacer => "fifo: pacer_depth(W) absorbs DWT bursts at a half-rate downstream (W 37, 160, 1280)",
    random_init => "fifo: random initial values, one-cycle reset (depth 2 and 640, 3 seeds)",
    rust_hdl_model => "fifo: rust-hdl model of the kernel, depth 5; in_ready independent of out_ready",
}

const LATENCY: u64 = StreamFifo::LATENCY as u64;
const PIX_MASK: u64 = (1 << 48) - 1;

pub fn emit_fifo(depth: usize) -> Result<Design> {
    let mut f = StreamFifo::new(depth)?;
    Ok(emit(
        &mut f,
        "fifo",
        &format!("stream FIFO, depth {depth}"),
    )?)
}

fn reset() -> Option<Reset> {
    Some(Reset {
        port: "reset_n".into(),
        active_high: false,
    })
}

/// The FIFO's stream interface: `{data, sof}` both ways, no `eol`.
pub fn fifo_spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: reset(),
        input: Channel::handshake("in_valid", "in_ready", &["in_data", "in_sof"]),
        output: Channel::handshake("out_valid", "out_ready", &["out_data", "out_sof"]),
    }
}

/// Every port, cycle by cycle: the test chooses `in_valid` and `out_ready`
/// in each cycle and sees `in_ready` and the output.
pub fn fifo_cycle_spec() -> StreamSpec {
    StreamSpec {
        clock: "clock".into(),
        reset: reset(),
        input: Channel::cycle(&["in_valid", "in_data", "in_sof", "out_ready"]),
        output: Channel::cycle(&["in_ready", "out_valid", "out_data", "out_sof"]),
    }
}

/// Both kinds of build use `--x-initial unique`, so the random-init case
/// shares them.
fn stream_sim(ctx: &Ctx, depth: usize) -> Result<Simulator> {
    Ok(build(
        &emit_fifo(depth)?,
        &fifo_spec(),
        &ctx.build_opts_x(),
    )?)
}

fn cycle_sim(ctx: &Ctx, depth: usize) -> Result<Simulator> {
    Ok(build(
        &emit_fifo(depth)?,
        &fifo_cycle_spec(),
        &ctx.build_opts_x(),
    )?)
}

fn random_pixel(i: usize, rng: &mut StdRng) -> u64 {
    match i % 11 {
        0 => 0,
        1 => PIX_MASK,
        _ => rng.gen::<u64>() & PIX_MASK,
    }
}

/// `n` beats `[data, sof]`: random pixels with all-zero and all-one ones
/// mixed in, `sof` on about one in eight.
fn random_beats(n: usize, rng: &mut StdRng) -> Vec<Vec<u64>> {
    (0..n)
        .map(|i| vec![random_pixel(i, rng), u64::from(rng.gen_bool(0.125))])
        .collect()
}

fn describe_beat(i: usize, v: &[u64]) -> String {
    format!("beat #{i}: data {:#014x} sof {}", v[0], v[1])
}

/// Run options for zeroed (`None`) or random (`Some(x_seed)`) initial
/// values. A random-init run holds the reset for one cycle only, the
/// shortest: a longer reset would flush some control registers (a valid bit
/// behind a reset one) even without their own reset.
fn init_opts(x_seed: Option<u32>) -> RunOptions {
    let d = RunOptions::default();
    RunOptions {
        x_seed,
        reset_cycles: if x_seed.is_some() { 1 } else { d.reset_cycles },
        ..d
    }
}

// ------------------------------------------------------- stream mode -----

fn stream_check(
    sim: &Simulator,
    beats: &[Vec<u64>],
    opts: &RunOptions,
    what: &str,
) -> Result<SimRun> {
    let run = sim.run(beats, beats.len(), opts)?;
    same_stream(what, &run.outputs, beats, describe_beat)?;
    Ok(run)
}

/// The harness's patterns, from full rate to a FIFO that stays full
/// (backpressure 0.9, no input gaps) or empty (input idle 0.9).
fn stream_patterns(seed: u64, x_seed: Option<u32>) -> Vec<(String, RunOptions)> {
    let o = |idle: f64, backpressure: f64, seed: u64| RunOptions {
        seed,
        idle,
        backpressure,
        ..init_opts(x_seed)
    };
    let s = stalls(seed);
    vec![
        ("streaming".into(), o(0.0, 0.0, seed)),
        ("stalls".into(), o(s.idle, s.backpressure, seed)),
        (
            "stalls (2nd pattern)".into(),
            o(s.idle, s.backpressure, seed + 1),
        ),
        ("mostly full (backpressure 0.9)".into(), o(0.0, 0.9, seed)),
        ("half-rate output".into(), o(0.0, 0.5, seed)),
        ("mostly empty (input idle 0.9)".into(), o(0.9, 0.0, seed)),
        ("balanced 0.5 / 0.5".into(), o(0.5, 0.5, seed)),
    ]
}

fn stream_regression(ctx: &Ctx, depth: usize, seed: u64, x_seed: Option<u32>) -> Result<()> {
    let sim = stream_sim(ctx, depth)?;
    let mut rng = StdRng::seed_from_u64(seed);
    let beats = random_beats((4 * depth).max(1000), &mut rng);
    for (what, o) in stream_patterns(seed, x_seed) {
        let what = match x_seed {
            Some(x) => format!("FIFO depth {depth}, {what}, x-initial seed {x}"),
            None => format!("FIFO depth {depth}, {what}"),
        };
        stream_check(&sim, &beats, &o, &what)?;
    }
    Ok(())
}

pub fn depth2_stream(ctx: &Ctx) -> Result<()> {
    stream_regression(ctx, 2, 1, None)
}

pub fn depth640_stream(ctx: &Ctx) -> Result<()> {
    stream_regression(ctx, 640, 2, None)
}

// -------------------------------------------------------- cycle mode -----

/// What the test drives in one cycle.
#[derive(Clone, Copy, Debug)]
struct Drive {
    valid: bool,
    data: u64,
    sof: bool,
    ready: bool,
}

/// What the FIFO shows in one cycle (before its clock edge).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Seen {
    in_ready: bool,
    out_valid: bool,
    data: u64,
    sof: bool,
}

fn drive(valid: bool, ready: bool, i: usize, rng: &mut StdRng) -> Drive {
    Drive {
        valid,
        data: random_pixel(i, rng),
        sof: rng.gen_bool(0.125),
        ready,
    }
}

/// Cycles with no input and the output ready, enough to empty the FIFO.
fn drain(depth: usize, v: &mut Vec<Drive>, rng: &mut StdRng) {
    for _ in 0..depth + 16 {
        let i = v.len();
        v.push(drive(false, true, i, rng));
    }
}

fn run_cycles(sim: &Simulator, drives: &[Drive], x_seed: Option<u32>) -> Result<Vec<Seen>> {
    let samples: Vec<Vec<u64>> = drives
        .iter()
        .map(|d| {
            vec![
                u64::from(d.valid),
                d.data,
                u64::from(d.sof),
                u64::from(d.ready),
            ]
        })
        .collect();
    let o = RunOptions {
        drain_cycles: 0,
        ..init_opts(x_seed)
    };
    let run = sim.run(&samples, 0, &o)?;
    ensure(run.outputs.len() == drives.len(), || {
        format!(
            "cycle-mode run: {} cycles recorded for {} driven",
            run.outputs.len(),
            drives.len()
        )
    })?;
    Ok(run
        .outputs
        .iter()
        .map(|v| Seen {
            in_ready: v[0] == 1,
            out_valid: v[1] == 1,
            data: v[2],
            sof: v[3] == 1,
        })
        .collect())
}

/// Counts of a checked cycle-by-cycle run.
#[derive(Clone, Copy, Debug, Default)]
struct TraceStats {
    accepted: usize,
    /// Cycles in which a beat was offered and `in_ready` was low.
    input_stalls: usize,
    /// Most beats inside at once (accepted, not yet taken).
    max_inside: usize,
}

/// Checks one cycle-by-cycle run: the taken beats are the accepted beats;
/// an offered output beat stays, unchanged, until taken; `in_ready` is low
/// only while at least `depth` beats are inside; never more than
/// `depth + 2` beats are inside.
fn check_trace(what: &str, depth: usize, drives: &[Drive], seen: &[Seen]) -> Result<TraceStats> {
    let mut accepted = vec![];
    let mut taken = vec![];
    let mut st = TraceStats::default();
    for (c, (d, s)) in drives.iter().zip(seen).enumerate() {
        let inside = accepted.len() as i64 - taken.len() as i64;
        ensure(inside >= 0, || {
            format!("{what}: cycle {c}: more beats taken than accepted")
        })?;
        let inside = inside as usize;
        st.max_inside = st.max_inside.max(inside);
        ensure(inside <= depth + 2, || {
            format!(
                "{what}: cycle {c}: {inside} beats inside, capacity {}",
                depth + 2
            )
        })?;
        if c > 0 {
            let (pd, ps) = (&drives[c - 1], &seen[c - 1]);
            if ps.out_valid && !pd.ready {
                ensure(s.out_valid && s.data == ps.data && s.sof == ps.sof, || {
                    format!(
                        "{what}: cycle {c}: the beat offered in cycle {} (data {:#014x} sof {}) \
                             was not taken but changed to valid {} data {:#014x} sof {}",
                        c - 1,
                        ps.data,
                        ps.sof,
                        s.out_valid,
                        s.data,
                        s.sof
                    )
                })?;
            }
        }
        if d.valid && !s.in_ready {
            st.input_stalls += 1;
            ensure(inside >= depth, || {
                format!(
                    "{what}: cycle {c}: in_ready low with {inside} beats inside (depth {depth})"
                )
            })?;
        }
        if d.valid && s.in_ready {
            accepted.push(vec![d.data, u64::from(d.sof)]);
        }
        if s.out_valid && d.ready {
            taken.push(vec![s.data, u64::from(s.sof)]);
        }
    }
    st.accepted = accepted.len();
    same_stream(what, &taken, &accepted, describe_beat)?;
    Ok(st)
}

/// How the output's ready behaves in a segment.
#[derive(Clone, Copy)]
enum ReadyKind {
    Chance(f64),
    /// High every second cycle (the half-rate downstream).
    EveryOther,
}

/// Random segments of valid/ready behaviour, scaled to the depth: full
/// rate, output stalls that fill the FIFO, input gaps that empty it, random
/// and lopsided rates, a half-rate downstream, short random bits; then a
/// drain.
fn bursty(depth: usize, segments: usize, rng: &mut StdRng) -> Vec<Drive> {
    let long = 2 * depth + 8;
    let mut v = vec![];
    for _ in 0..segments {
        let (pv, ready, len) = match rng.gen_range(0..8) {
            0 => (1.0, ReadyKind::Chance(1.0), rng.gen_range(1..=long)),
            1 => (1.0, ReadyKind::Chance(0.0), rng.gen_range(depth..=long)),
            2 => (0.0, ReadyKind::Chance(1.0), rng.gen_range(depth..=long)),
            3 => (0.5, ReadyKind::Chance(0.5), rng.gen_range(1..=long)),
            4 => (0.9, ReadyKind::Chance(0.3), rng.gen_range(1..=long)),
            5 => (0.3, ReadyKind::Chance(0.9), rng.gen_range(1..=long)),
            6 => (1.0, ReadyKind::EveryOther, rng.gen_range(1..=long)),
            _ => (
                rng.gen::<f64>(),
                ReadyKind::Chance(rng.gen::<f64>()),
                rng.gen_range(1..=8),
            ),
        };
        for k in 0..len {
            let r = match ready {
                ReadyKind::Chance(p) => rng.gen_bool(p),
                ReadyKind::EveryOther => k % 2 == 0,
            };
            let valid = rng.gen_bool(pv);
            let i = v.len();
            v.push(drive(valid, r, i, rng));
        }
    }
    drain(depth, &mut v, rng);
    v
}

/// Runs `bursty` patterns; checks that the FIFO was both full and stalled
/// its input (the full path ran) at some point.
fn pattern_regression(ctx: &Ctx, depth: usize, seed: u64, x_seed: Option<u32>) -> Result<()> {
    let sim = cycle_sim(ctx, depth)?;
    let segments = (30_000 / (depth + 4)).clamp(40, 2000);
    for k in 0..2 {
        let mut rng = StdRng::seed_from_u64(seed * 100 + k);
        let drives = bursty(depth, segments, &mut rng);
        let what = format!(
            "FIFO depth {depth}, cycle-by-cycle pattern {k}{}",
            x_seed.map_or(String::new(), |x| format!(", x-initial seed {x}"))
        );
        let st = check_trace(&what, depth, &drives, &run_cycles(&sim, &drives, x_seed)?)?;
        ensure(st.input_stalls > 0 && st.max_inside >= depth, || {
            format!(
                "{what}: never filled (most inside {}): the test is too weak",
                st.max_inside
            )
        })?;
    }
    Ok(())
}

pub fn depth2_patterns(ctx: &Ctx) -> Result<()> {
    pattern_regression(ctx, 2, 3, None)
}

pub fn depth640_patterns(ctx: &Ctx) -> Result<()> {
    pattern_regression(ctx, 640, 4, None)
}

// -------------------------------------------------------- throughput -----

pub fn throughput(ctx: &Ctx) -> Result<()> {
    let n = 3000;
    for depth in [2, 640] {
        let mut rng = StdRng::seed_from_u64(20 + depth as u64);
        // Stream mode: the harness offers a beat every cycle and is always
        // ready; the first beat leaves after the latency and then one per
        // cycle (the run ends `drain_cycles` after the last).
        let sim = stream_sim(ctx, depth)?;
        let beats = random_beats(n, &mut rng);
        let o = RunOptions::default();
        let what = format!("FIFO depth {depth}, full rate");
        let run = stream_check(&sim, &beats, &o, &what)?;
        ensure(run.first_output_cycle == Some(LATENCY), || {
            format!(
                "{what}: first beat out in cycle {:?}, latency {LATENCY}",
                run.first_output_cycle
            )
        })?;
        let want = LATENCY + n as u64 + u64::from(o.drain_cycles);
        ensure(run.cycles == want, || {
            format!(
                "{what}: {} cycles for {n} beats, one per cycle takes {want}",
                run.cycles
            )
        })?;

        // Cycle by cycle: in_valid and out_ready always high. in_ready never
        // drops, and out_valid is high in every cycle from the latency on.
        // Then an output stall that fills it, and the release: a beat
        // leaves in every cycle after, and in_ready is low only in the
        // release cycle (the registered full flag).
        let sim = cycle_sim(ctx, depth)?;
        let mut drives: Vec<Drive> = (0..n).map(|i| drive(true, true, i, &mut rng)).collect();
        let stall = drives.len();
        for i in 0..2 * depth + 8 {
            drives.push(drive(true, false, i, &mut rng));
        }
        let release = drives.len();
        for i in 0..n {
            drives.push(drive(true, true, i, &mut rng));
        }
        drain(depth, &mut drives, &mut rng);
        let what = format!("FIFO depth {depth}, full rate cycle by cycle");
        let seen = run_cycles(&sim, &drives, None)?;
        check_trace(&what, depth, &drives, &seen)?;
        if let Some(c) = (0..stall).find(|&c| !seen[c].in_ready) {
            anyhow::bail!("{what}: in_ready low in cycle {c} with out_ready always high");
        }
        if let Some(c) = (StreamFifo::LATENCY..stall).find(|&c| !seen[c].out_valid) {
            anyhow::bail!("{what}: no beat out in cycle {c} at full rate");
        }
        ensure(!seen[release - 1].in_ready, || {
            format!(
                "{what}: not full after an output stall of {} cycles",
                release - stall
            )
        })?;
        if let Some(c) = (release..release + n).find(|&c| !seen[c].out_valid) {
            anyhow::bail!(
                "{what}: no beat out in cycle {} after releasing a full FIFO",
                c - release
            );
        }
        let low = (release..release + n)
            .filter(|&c| !seen[c].in_ready)
            .count();
        ensure(low <= 1, || {
            format!("{what}: in_ready low in {low} cycles after releasing a full FIFO")
        })?;
    }
    Ok(())
}

// ------------------------------------------------------------- pacer -----

/// The DWT's output for `rows` half-resolution rows of `w`: a burst of `w`
/// beats (one per cycle, `sof` on the first of every 3 rows) and `w` idle
/// cycles, into a downstream that is ready every second cycle (`phase`
/// picks which).
fn pacer_pattern(w: usize, rows: usize, phase: usize, rng: &mut StdRng) -> Vec<Drive> {
    let mut v = vec![];
    for row in 0..rows {
        for x in 0..2 * w {
            let c = v.len();
            let mut d = drive(x < w, (c + phase).is_multiple_of(2), c, rng);
            d.sof = x == 0 && row % 3 == 0;
            v.push(d);
        }
    }
    v
}

pub fn pacer(ctx: &Ctx) -> Result<()> {
    for w in [37, 160, 1280] {
        let depth = pacer_depth(w);
        let sim = cycle_sim(ctx, depth)?;
        for phase in [0, 1] {
            let mut rng = StdRng::seed_from_u64(30 + w as u64 + phase as u64);
            let mut drives = pacer_pattern(w, 8, phase, &mut rng);
            drain(depth, &mut drives, &mut rng);
            let what = format!("FIFO pacer_depth({w}) = {depth}, downstream phase {phase}");
            let st = check_trace(&what, depth, &drives, &run_cycles(&sim, &drives, None)?)?;
            ensure(st.input_stalls == 0, || {
                format!(
                    "{what}: the DWT would stall: in_ready low in {} cycles (most inside {})",
                    st.input_stalls, st.max_inside
                )
            })?;
            ensure(st.accepted == 8 * w, || {
                format!("{what}: {} beats accepted of {}", st.accepted, 8 * w)
            })?;
        }
    }
    // The control: a depth-2 FIFO cannot absorb a 37-beat burst, and the
    // check sees it.
    let sim = cycle_sim(ctx, 2)?;
    let mut rng = StdRng::seed_from_u64(39);
    let mut drives = pacer_pattern(37, 4, 0, &mut rng);
    drain(2, &mut drives, &mut rng);
    let st = check_trace(
        "FIFO depth 2, pacer pattern W=37",
        2,
        &drives,
        &run_cycles(&sim, &drives, None)?,
    )?;
    ensure(st.input_stalls > 0, || {
        "FIFO depth 2, pacer pattern W=37: no input stall seen: the pacer check is too weak".into()
    })
}

// ------------------------------------------------------- random init -----

pub fn random_init(ctx: &Ctx) -> Result<()> {
    // Registers and the RAM start random (--x-initial unique); a one-cycle
    // reset must bring pointers, count, full and both valid bits to a known
    // value, and nothing may leave that was not put in.
    for (depth, seed) in [(2, 40), (640, 41)] {
        for x_seed in [1, 2, 3] {
            stream_regression(ctx, depth, seed + 10 * x_seed as u64, Some(x_seed))?;
            pattern_regression(ctx, depth, seed + 10 * x_seed as u64, Some(x_seed))?;
        }
    }
    Ok(())
}

// ----------------------------------------------------- rust-hdl model -----

pub fn rust_hdl_model(_: &Ctx) -> Result<()> {
    // rust-hdl's own simulation of the kernel at a depth that is not a power
    // of two (the pointers wrap at 4): kernel semantics and the Verilog
    // agree on the same checks. In every cycle out_ready is also flipped,
    // and in_ready must not change with it.
    let depth = 5;
    let mut rng = StdRng::seed_from_u64(50);
    let drives = bursty(depth, 400, &mut rng);
    let mut m = StreamFifo::new(depth)?;
    m.connect_all();
    for _ in 0..2 {
        m.clock.next = false.into();
        m.reset_n.next = false;
        m.in_valid.next = false;
        m.out_ready.next = false;
        settle(&mut m)?;
        m.clock.next = true.into();
        settle(&mut m)?;
    }
    let mut seen = vec![];
    for (c, d) in drives.iter().enumerate() {
        m.clock.next = false.into();
        m.reset_n.next = true;
        m.in_valid.next = d.valid;
        m.in_data.next = d.data.into();
        m.in_sof.next = d.sof;
        m.out_ready.next = !d.ready;
        settle(&mut m)?;
        let flipped = m.in_ready.val();
        m.out_ready.next = d.ready;
        settle(&mut m)?;
        ensure(m.in_ready.val() == flipped, || {
            format!("rust-hdl FIFO, cycle {c}: in_ready follows out_ready combinationally")
        })?;
        seen.push(Seen {
            in_ready: m.in_ready.val(),
            out_valid: m.out_valid.val(),
            data: m.out_data.val().to_u64(),
            sof: m.out_sof.val(),
        });
        m.clock.next = true.into();
        settle(&mut m)?;
    }
    let st = check_trace("rust-hdl FIFO depth 5", depth, &drives, &seen)?;
    ensure(st.input_stalls > 0, || {
        "rust-hdl FIFO depth 5: never full: the test is too weak".into()
    })
}
