//! Builds and runs the Verilator harness (`sim/harness.cpp`) for one design.
//!
//! The harness is generic; this module specialises it per DUT by generating
//! `dut_ports.h` (which ports are the clock, reset, handshakes and sample
//! fields). Builds are cached under `cache_dir/<top>-<hash>`, the hash
//! covering the Verilog, the harness, the generated header, the Verilator
//! flags and the Verilator version, so a rebuild happens only when one of
//! them changed.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use sha2::{Digest, Sha256};

use crate::hdl::{Design, Port, PortDir};

use super::error::SimError;
use super::tools::{find_tool, run};

const HARNESS: &str = include_str!("../../sim/harness.cpp");

/// One builder at a time per process: the machine is small and parallel
/// tests would otherwise start several C++ compiles at once.
static BUILD_LOCK: Mutex<()> = Mutex::new(());

/// Reset port and its active level.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reset {
    pub port: String,
    pub active_high: bool,
}

/// One direction of the DUT's stream: optional handshake ports and the data
/// fields that make up a sample. A field of `w` bits travels as
/// `ceil(w / 64)` consecutive values of the sample, least significant word
/// first (so a field of at most 64 bits is one value, as before).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Channel {
    pub valid: Option<String>,
    pub ready: Option<String>,
    pub fields: Vec<String>,
}

impl Channel {
    /// A valid/ready channel with the given data fields.
    pub fn handshake(valid: &str, ready: &str, fields: &[&str]) -> Channel {
        Channel {
            valid: Some(valid.into()),
            ready: Some(ready.into()),
            fields: fields.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// Plain per-cycle ports (no handshake).
    pub fn cycle(fields: &[&str]) -> Channel {
        Channel {
            valid: None,
            ready: None,
            fields: fields.iter().map(|s| s.to_string()).collect(),
        }
    }
}

/// How the harness connects to the DUT's top-level ports.
///
/// With `input.valid` set the harness runs in *stream* mode (samples are
/// offered with valid/ready; outputs are taken on valid/ready), otherwise in
/// *cycle* mode (sample k is applied in cycle k and outputs are recorded
/// every cycle). Stream mode needs `output.valid`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StreamSpec {
    pub clock: String,
    pub reset: Option<Reset>,
    pub input: Channel,
    pub output: Channel,
}

/// Build-time options (each one changes the binary, so it is in the hash).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BuildOptions {
    /// Where built simulators are kept.
    pub cache_dir: PathBuf,
    /// Build with `--trace-fst` (then `RunOptions::trace` may be set).
    pub trace: bool,
    /// Build with `--x-assign unique --x-initial unique`, so that
    /// `RunOptions::x_seed` can give registers and memories random initial
    /// values.
    pub x_unique: bool,
}

impl BuildOptions {
    pub fn new(cache_dir: impl Into<PathBuf>) -> Self {
        BuildOptions {
            cache_dir: cache_dir.into(),
            trace: false,
            x_unique: false,
        }
    }
}

/// Run-time options.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Seed of the harness's idle/backpressure pattern.
    pub seed: u64,
    /// Probability that the input stays idle in a cycle where it could offer
    /// the next sample (stream mode).
    pub idle: f64,
    /// Probability that output ready is low in a cycle (stream mode, needs an
    /// output ready port).
    pub backpressure: f64,
    /// Random initial register/memory values with this seed (needs a build
    /// with `x_unique`).
    pub x_seed: Option<u32>,
    /// Write an FST waveform here (needs a build with `trace`).
    pub trace: Option<PathBuf>,
    /// Give up after this many cycles (after reset).
    pub max_cycles: u64,
    pub reset_cycles: u32,
    /// Stream mode: cycles run after the last expected output, failing on any
    /// extra output. Cycle mode: cycles run after the last input.
    pub drain_cycles: u32,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            seed: 1,
            idle: 0.0,
            backpressure: 0.0,
            x_seed: None,
            trace: None,
            max_cycles: 100_000_000,
            reset_cycles: 4,
            drain_cycles: 16,
        }
    }
}

/// What a run produced.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimRun {
    /// One entry per output sample: the output fields in `StreamSpec` order
    /// (a field wider than 64 bits as several words, least significant first).
    pub outputs: Vec<Vec<u64>>,
    /// Clock cycles after reset until the run ended.
    pub cycles: u64,
    /// Cycle in which the first output was taken (stream mode).
    pub first_output_cycle: Option<u64>,
}

/// A built simulator for one design and stream spec.
#[derive(Clone, Debug)]
pub struct Simulator {
    exe: PathBuf,
    dir: PathBuf,
    /// Width of each 64-bit word of an input sample.
    in_widths: Vec<usize>,
    /// 64-bit words per output sample.
    out_fields: usize,
    stream: bool,
    has_out_ready: bool,
    options: BuildOptions,
    /// Whether this call compiled it (false: taken from the cache).
    pub freshly_built: bool,
}

pub(super) fn port<'a>(design: &'a Design, name: &str, dir: PortDir) -> Result<&'a Port, SimError> {
    let p = design.port(name).ok_or_else(|| {
        SimError::Ports(format!(
            "`{}` has no port `{name}` (ports: {})",
            design.top(),
            design
                .ports()
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    if p.dir != dir {
        return Err(SimError::Ports(format!(
            "port `{name}` is {:?}, the harness needs {:?}",
            p.dir, dir
        )));
    }
    Ok(p)
}

fn mask(w: usize) -> String {
    if w >= 64 {
        "0xffffffffffffffffULL".into()
    } else {
        format!("0x{:x}ULL", (1u64 << w) - 1)
    }
}

/// The DUT-specific header for `sim/harness.cpp`.
fn ports_header(design: &Design, spec: &StreamSpec, trace: bool) -> Result<String, SimError> {
    let top = design.top();
    let mut h = String::new();
    let _ = writeln!(h, "// Generated by dwt-stereo for `{top}`.");
    let _ = writeln!(
        h,
        "#pragma once\n#include <cstdint>\n#include \"V{top}.h\"\ntypedef V{top} Dut;"
    );
    if trace {
        let _ = writeln!(h, "#define DUT_TRACE 1");
    }
    let clk = port(design, &spec.clock, PortDir::In)?;
    if clk.width != 1 {
        return Err(SimError::Ports(format!(
            "clock `{}` is not 1 bit",
            clk.name
        )));
    }
    let _ = writeln!(
        h,
        "static inline void dut_clock(Dut* d, int v) {{ d->{} = v; }}",
        clk.name
    );
    match &spec.reset {
        Some(r) => {
            let p = port(design, &r.port, PortDir::In)?;
            let _ = writeln!(
                h,
                "#define DUT_HAS_RESET 1\n#define DUT_RESET_ACTIVE {}",
                u8::from(r.active_high)
            );
            let _ = writeln!(
                h,
                "static inline void dut_reset(Dut* d, int v) {{ d->{} = v; }}",
                p.name
            );
        }
        None => {
            let _ = writeln!(h, "#define DUT_HAS_RESET 0");
        }
    }
    let bit = |name: &str, dir: PortDir| -> Result<String, SimError> {
        let p = port(design, name, dir)?;
        if p.width != 1 {
            return Err(SimError::Ports(format!("handshake `{name}` is not 1 bit")));
        }
        Ok(p.name.clone())
    };
    if let Some(v) = &spec.input.valid {
        let v = bit(v, PortDir::In)?;
        let _ = writeln!(h, "#define DUT_IN_VALID 1\nstatic inline void dut_in_valid(Dut* d, int v) {{ d->{v} = v; }}");
        let Some(ov) = &spec.output.valid else {
            return Err(SimError::Ports(
                "stream mode (input valid) needs an output valid".into(),
            ));
        };
        let ov = bit(ov, PortDir::Out)?;
        let _ = writeln!(
            h,
            "static inline int dut_out_valid(Dut* d) {{ return d->{ov}; }}"
        );
        if let Some(r) = &spec.input.ready {
            let r = bit(r, PortDir::Out)?;
            let _ = writeln!(h, "#define DUT_IN_READY 1\nstatic inline int dut_in_ready(Dut* d) {{ return d->{r}; }}");
        }
        if let Some(r) = &spec.output.ready {
            let r = bit(r, PortDir::In)?;
            let _ = writeln!(h, "#define DUT_OUT_READY 1\nstatic inline void dut_out_ready(Dut* d, int v) {{ d->{r} = v; }}");
        }
    } else if spec.input.ready.is_some()
        || spec.output.valid.is_some()
        || spec.output.ready.is_some()
    {
        return Err(SimError::Ports(
            "handshake ports without an input valid: give input.valid for stream mode, or none for cycle mode".into(),
        ));
    }
    // The harness sees a sample as N 64-bit words (its "fields"); a port
    // wider than 64 bits is a Verilator VlWide (32-bit words) and takes
    // ceil(width / 64) of them.
    let in_words: usize = in_word_widths(design, spec)?.len();
    let out_words: usize = out_word_count(design, spec)?;
    if in_words.max(out_words) > MAX_WORDS {
        return Err(SimError::Ports(format!(
            "a sample of {} 64-bit words is more than the harness reads per line ({MAX_WORDS})",
            in_words.max(out_words)
        )));
    }
    let _ = writeln!(h, "static const int N_IN_FIELDS = {in_words};");
    let _ = writeln!(h, "static const int N_OUT_FIELDS = {out_words};");
    let _ = writeln!(
        h,
        "static inline void dut_set_inputs(Dut* d, const uint64_t* f) {{"
    );
    let mut k = 0;
    for f in &spec.input.fields {
        let p = port(design, f, PortDir::In)?;
        if p.width <= 64 {
            let _ = writeln!(h, "    d->{} = f[{k}] & {};", p.name, mask(p.width));
            k += 1;
            continue;
        }
        for j in 0..p.width.div_ceil(32) {
            let w = (p.width - 32 * j).min(32);
            let _ = writeln!(
                h,
                "    d->{}[{j}] = (uint32_t)((f[{}] >> {}) & {});",
                p.name,
                k + j / 2,
                32 * (j % 2),
                mask(w)
            );
        }
        k += p.width.div_ceil(64);
    }
    let _ = writeln!(
        h,
        "}}\nstatic inline void dut_get_outputs(Dut* d, uint64_t* f) {{"
    );
    let mut k = 0;
    for f in &spec.output.fields {
        let p = port(design, f, PortDir::Out)?;
        if p.width <= 64 {
            let _ = writeln!(
                h,
                "    f[{k}] = (uint64_t)d->{} & {};",
                p.name,
                mask(p.width)
            );
            k += 1;
            continue;
        }
        let n32 = p.width.div_ceil(32);
        for i in 0..p.width.div_ceil(64) {
            let lo = 2 * i;
            let (wl, wh) = (
                (p.width - 32 * lo).min(32),
                p.width.saturating_sub(32 * (lo + 1)).min(32),
            );
            if lo + 1 < n32 {
                let _ = writeln!(
                    h,
                    "    f[{}] = ((uint64_t)d->{}[{lo}] & {}) | (((uint64_t)d->{}[{}] & {}) << 32);",
                    k + i,
                    p.name,
                    mask(wl),
                    p.name,
                    lo + 1,
                    mask(wh)
                );
            } else {
                let _ = writeln!(
                    h,
                    "    f[{}] = (uint64_t)d->{}[{lo}] & {};",
                    k + i,
                    p.name,
                    mask(wl)
                );
            }
        }
        k += p.width.div_ceil(64);
    }
    let _ = writeln!(h, "}}");
    Ok(h)
}

/// Most 64-bit words in one sample: the harness reads lines of up to 4095
/// characters (17 per word).
const MAX_WORDS: usize = 200;

/// The widths of the 64-bit words that make up an input sample.
pub(super) fn in_word_widths(design: &Design, spec: &StreamSpec) -> Result<Vec<usize>, SimError> {
    let mut v = vec![];
    for f in &spec.input.fields {
        let w = port(design, f, PortDir::In)?.width;
        for j in 0..w.div_ceil(64).max(1) {
            v.push((w - 64 * j).min(64));
        }
    }
    Ok(v)
}

/// How many 64-bit words make up an output sample.
pub(super) fn out_word_count(design: &Design, spec: &StreamSpec) -> Result<usize, SimError> {
    let mut n = 0;
    for f in &spec.output.fields {
        n += port(design, f, PortDir::Out)?.width.div_ceil(64).max(1);
    }
    Ok(n)
}

/// The cache directory for built simulators, when the caller has no better
/// place: `$DWT_STEREO_SIM_CACHE`, else `$CARGO_TARGET_DIR/verilator-cache`,
/// else `target/verilator-cache` under the current directory.
pub fn default_cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("DWT_STEREO_SIM_CACHE") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        return PathBuf::from(d).join("verilator-cache");
    }
    PathBuf::from("target").join("verilator-cache")
}

fn verilator_flags(design: &Design, opts: &BuildOptions) -> Vec<String> {
    let mut f: Vec<String> = ["--cc", "--exe", "--build", "-O3", "-j", "2", "--top-module"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    f.push(design.top().to_string());
    // Split the generated C++ into many small functions and files: gcc is
    // superlinear on the huge eval functions of a dmax-wide design, and the
    // files then compile in parallel.
    f.extend(
        [
            "-Mdir",
            "obj",
            "-o",
            "sim",
            "-CFLAGS",
            "-O1",
            // verilated.mk compiles the per-cycle code with OPT_FAST after
            // CFLAGS, and defaults it to -Os: -O2 simulates a core ~20 %
            // faster for the same build time (measured on core-16).
            "-MAKEFLAGS",
            "OPT_FAST=-O2",
            "--output-split",
            "10000",
            "--output-split-cfuncs",
            "500",
            // The emitted lane loops (`for (l = 0; l < 32; ...)`) must be
            // unrolled to simulate at full speed; Verilator's defaults (64
            // iterations, 30,000 statements) leave the big ones rolled, 25 %
            // slower at core-64.
            "--unroll-count",
            "1024",
            "--unroll-stmts",
            "1000000",
        ]
        .map(String::from),
    );
    if opts.trace {
        f.push("--trace-fst".into());
    }
    if opts.x_unique {
        f.extend(["--x-assign", "unique", "--x-initial", "unique"].map(String::from));
    }
    if let Ok(extra) = std::env::var("DWT_STEREO_VERILATOR_EXTRA") {
        f.extend(extra.split_whitespace().map(String::from));
    }
    f
}

/// Builds (or takes from the cache) the simulator for `design` with `spec`.
pub fn build(
    design: &Design,
    spec: &StreamSpec,
    opts: &BuildOptions,
) -> Result<Simulator, SimError> {
    let verilator = find_tool("verilator", "verilator")?;
    let header = ports_header(design, spec, opts.trace)?;
    let flags = verilator_flags(design, opts);
    let (vout, version) = run("verilator", {
        let mut c = Command::new(&verilator);
        c.arg("--version");
        c
    })?;
    if !vout.status.success() {
        return Err(SimError::ToolFailed {
            tool: "verilator",
            status: vout.status.to_string(),
            log: version,
        });
    }
    let mut hasher = Sha256::new();
    let models: String = super::primitive_models(&design.concatenated())
        .iter()
        .map(|(_, text)| *text)
        .collect();
    // (The models only where there are any: a design without keeps its hash.)
    if !models.is_empty() {
        hasher.update(models.as_bytes());
    }
    for part in [
        design.concatenated().as_str(),
        HARNESS,
        header.as_str(),
        &flags.join(" "),
        version.as_str(),
    ] {
        hasher.update((part.len() as u64).to_le_bytes());
        hasher.update(part.as_bytes());
    }
    let hash: String = hasher
        .finalize()
        .iter()
        .take(10)
        .map(|b| format!("{b:02x}"))
        .collect();
    let dir = opts.cache_dir.join(format!("{}-{hash}", design.top()));
    let exe = dir.join("obj").join("sim");

    let mut sim = Simulator {
        exe: exe.clone(),
        dir: dir.clone(),
        in_widths: in_word_widths(design, spec)?,
        out_fields: out_word_count(design, spec)?,
        stream: spec.input.valid.is_some(),
        has_out_ready: spec.output.ready.is_some(),
        options: opts.clone(),
        freshly_built: false,
    };
    let _guard = BUILD_LOCK.lock().unwrap_or_else(|p| p.into_inner());
    if exe.is_file() {
        touch(&dir);
        return Ok(sim);
    }
    fs::create_dir_all(&opts.cache_dir).map_err(|e| SimError::io(&opts.cache_dir, e))?;
    let tmp = tempfile::Builder::new()
        .prefix(".build-")
        .tempdir_in(&opts.cache_dir)
        .map_err(|e| SimError::io(&opts.cache_dir, e))?;
    let rtl = tmp.path().join("rtl");
    design.write_to(&rtl)?;
    let write = |p: PathBuf, s: &str| fs::write(&p, s).map_err(|e| SimError::io(&p, e));
    write(tmp.path().join("harness.cpp"), HARNESS)?;
    write(tmp.path().join("dut_ports.h"), &header)?;
    let mut cmd = Command::new(&verilator);
    cmd.current_dir(tmp.path()).args(&flags);
    // Files by relative path; the include path lets the harness find dut_ports.h.
    cmd.arg("-CFLAGS")
        .arg(format!("-I{}", tmp.path().display()));
    for m in design.modules() {
        cmd.arg(Path::new("rtl").join(Design::file_name(&m.name)));
    }
    for model in super::write_models(&design.concatenated(), &rtl)? {
        cmd.arg(Path::new("rtl").join(model));
    }
    cmd.arg("harness.cpp");
    let (out, log) = run("verilator", cmd)?;
    if !out.status.success() {
        return Err(SimError::ToolFailed {
            tool: "verilator",
            status: out.status.to_string(),
            log,
        });
    }
    let built = tmp.keep();
    if fs::rename(&built, &dir).is_err() {
        // Someone else finished the same build first: use theirs.
        let _ = fs::remove_dir_all(&built);
        if !exe.is_file() {
            return Err(SimError::Output {
                path: dir,
                message: "could not move the built simulator into the cache".into(),
            });
        }
    }
    sim.freshly_built = true;
    touch(&dir);
    evict(&opts.cache_dir, CACHE_ENTRIES);
    Ok(sim)
}

/// Built simulators kept per cache directory (least recently used go first).
/// The block and core regressions alone build about 90 designs; a smaller cap
/// evicts every entry before its next use, and each run rebuilds everything.
const CACHE_ENTRIES: usize = 256;
const LAST_USED: &str = "last-used";

fn touch(dir: &Path) {
    let _ = fs::write(dir.join(LAST_USED), b"");
}

/// Removes the least recently used builds beyond `keep`.
fn evict(cache: &Path, keep: usize) {
    let Ok(rd) = fs::read_dir(cache) else {
        return;
    };
    let mut entries: Vec<(std::time::SystemTime, PathBuf)> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.join(LAST_USED).is_file())
        .filter_map(|p| {
            let t = fs::metadata(p.join(LAST_USED))
                .and_then(|m| m.modified())
                .ok()?;
            Some((t, p))
        })
        .collect();
    if entries.len() <= keep {
        return;
    }
    entries.sort();
    for (_, p) in &entries[..entries.len() - keep] {
        let _ = fs::remove_dir_all(p);
    }
}

impl Simulator {
    /// The cache directory of this build (its `rtl/` holds the Verilog).
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Runs the simulator on `inputs` (one `Vec` of field values per sample,
    /// in `StreamSpec::input.fields` order; a field wider than 64 bits is
    /// `ceil(width / 64)` consecutive values, least significant first). In stream mode `expect` is the
    /// number of output samples the run must produce.
    pub fn run(
        &self,
        inputs: &[Vec<u64>],
        expect: usize,
        opts: &RunOptions,
    ) -> Result<SimRun, SimError> {
        if opts.x_seed.is_some() && !self.options.x_unique {
            return Err(SimError::Ports(
                "x_seed needs a build with BuildOptions::x_unique".into(),
            ));
        }
        if opts.trace.is_some() && !self.options.trace {
            return Err(SimError::Ports(
                "trace needs a build with BuildOptions::trace".into(),
            ));
        }
        if opts.backpressure > 0.0 && !self.has_out_ready {
            return Err(SimError::Ports(
                "backpressure needs an output ready port".into(),
            ));
        }
        let tmp = tempfile::tempdir().map_err(|e| SimError::io(std::env::temp_dir(), e))?;
        let inp = tmp.path().join("in.txt");
        let outp = tmp.path().join("out.txt");
        let statp = tmp.path().join("stats.txt");
        let text = input_text(inputs, &self.in_widths)?;
        fs::write(&inp, text).map_err(|e| SimError::io(&inp, e))?;
        let mut cmd = Command::new(&self.exe);
        cmd.arg("--in")
            .arg(&inp)
            .arg("--out")
            .arg(&outp)
            .arg("--stats")
            .arg(&statp);
        cmd.args(["--seed", &opts.seed.to_string()]);
        cmd.args([
            "--idle",
            &opts.idle.to_string(),
            "--bp",
            &opts.backpressure.to_string(),
        ]);
        cmd.args(["--max-cycles", &opts.max_cycles.to_string()]);
        cmd.args(["--reset-cycles", &opts.reset_cycles.to_string()]);
        cmd.args(["--drain", &opts.drain_cycles.to_string()]);
        if self.stream {
            cmd.args(["--expect", &expect.to_string()]);
        }
        if let Some(t) = &opts.trace {
            cmd.arg("--trace").arg(t);
        }
        match opts.x_seed {
            Some(s) => {
                cmd.arg("+verilator+rand+reset+2");
                // Verilator treats seed 0 as "pick one": keep runs reproducible.
                cmd.arg(format!("+verilator+seed+{}", s.max(1)));
            }
            None => {
                cmd.arg("+verilator+rand+reset+0");
            }
        }
        let (out, log) = run("simulator", cmd)?;
        if !out.status.success() {
            return Err(SimError::Run {
                status: out.status.to_string(),
                log,
            });
        }
        let otext = fs::read_to_string(&outp).map_err(|e| SimError::io(&outp, e))?;
        let outputs = parse_outputs(&otext, self.out_fields, &outp)?;
        let stats = fs::read_to_string(&statp).map_err(|e| SimError::io(&statp, e))?;
        let get = |k: &str| {
            stats
                .lines()
                .find_map(|l| l.strip_prefix(k).and_then(|r| r.strip_prefix('=')))
                .and_then(|v| v.trim().parse::<i64>().ok())
        };
        let cycles = get("cycles").ok_or_else(|| SimError::Output {
            path: statp.clone(),
            message: "no cycles= line".into(),
        })?;
        Ok(SimRun {
            outputs,
            cycles: cycles.max(0) as u64,
            first_output_cycle: get("first_output_cycle")
                .and_then(|c| (c >= 0).then_some(c as u64)),
        })
    }
}

/// The input file of a run: a sample a line, its 64-bit words in hex (the
/// format `sim/harness.cpp` and the Icarus testbench read).
pub(super) fn input_text(inputs: &[Vec<u64>], in_widths: &[usize]) -> Result<String, SimError> {
    let mut text = String::with_capacity(inputs.len() * 16);
    for (i, s) in inputs.iter().enumerate() {
        if s.len() != in_widths.len() {
            return Err(SimError::Ports(format!(
                "input sample {i} has {} values, the stream has {} (64-bit words)",
                s.len(),
                in_widths.len()
            )));
        }
        for (k, (v, w)) in s.iter().zip(in_widths).enumerate() {
            if *w < 64 && (v >> w) != 0 {
                return Err(SimError::Ports(format!(
                    "input sample {i} field {k}: {v:#x} does not fit in {w} bits"
                )));
            }
            let _ = write!(text, "{}{v:x}", if k > 0 { " " } else { "" });
        }
        text.push('\n');
    }
    Ok(text)
}

/// The output file of a run: `words` hex values a line.
pub(super) fn parse_outputs(
    text: &str,
    words: usize,
    path: &Path,
) -> Result<Vec<Vec<u64>>, SimError> {
    let mut outputs = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let v: Result<Vec<u64>, _> = line
            .split_whitespace()
            .map(|t| u64::from_str_radix(t, 16))
            .collect();
        let v = v.map_err(|e| SimError::Output {
            path: path.to_path_buf(),
            message: format!("line {}: {e}", ln + 1),
        })?;
        if v.len() != words {
            return Err(SimError::Output {
                path: path.to_path_buf(),
                message: format!(
                    "line {}: {} values, expected {words} (64-bit words)",
                    ln + 1,
                    v.len(),
                ),
            });
        }
        outputs.push(v);
    }
    Ok(outputs)
}
