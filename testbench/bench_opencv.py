#!/usr/bin/env python3
"""OpenCV StereoSGBM vs the dwt-stereo golden model, same pair, same run.

Benchmark only (not part of `cargo test`); run through testbench/bench-opencv,
which makes the venv with opencv-python-headless and numpy and builds the
release binary.

OpenCV: StereoSGBM (numDisparities 64, blockSize 5, P1 8*3*25, P2 32*3*25)
in MODE_SGBM (5 paths), MODE_HH (8 paths) and MODE_SGBM_3WAY, at 1 thread
and at --threads threads; one warm-up call, then --repeats timed calls of
compute(left, right) each; median, min and max ms per frame.
Model: `dwt-stereo bench --preset P --left L --right R --frames N
--threads T --json` for the same thread counts (median_ms if the binary
reports it, else its mean ms_per_frame). A binary without --left/--right
runs on its synthetic pair of the preset's size, and the output says so.

The speed-up column is opencv_ms / model_ms at the same thread count:
above 1 the model is faster.
"""

import argparse
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import time

import cv2
import numpy as np

MODES = [
    ("SGBM", "MODE_SGBM", "5 paths (default)"),
    ("HH", "MODE_HH", "8 paths, full-size cost buffer"),
    ("SGBM_3WAY", "MODE_SGBM_3WAY", "3-way (left, up, right-up passes)"),
]


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def busy_builders():
    """Other cargo/rustc processes (they would steal cores from the timing)."""
    try:
        out = subprocess.run(
            ["pgrep", "-a", "-x", "cargo|rustc"],
            capture_output=True, text=True, check=False,
        ).stdout
    except OSError:
        return []
    return [l for l in out.splitlines() if l.strip()]


def summary(ms):
    return {
        "median_ms": statistics.median(ms),
        "min_ms": min(ms),
        "max_ms": max(ms),
        "runs_ms": ms,
    }


def time_opencv(left, right, mode_attr, threads, repeats, dmax):
    cv2.setNumThreads(threads)
    mode = getattr(cv2, "StereoSGBM_" + mode_attr)
    sgbm = cv2.StereoSGBM_create(
        minDisparity=0,
        numDisparities=dmax,
        blockSize=5,
        P1=8 * 3 * 25,
        P2=32 * 3 * 25,
        mode=mode,
    )
    disp = sgbm.compute(left, right)  # warm-up
    ms = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        disp = sgbm.compute(left, right)
        ms.append((time.perf_counter() - t0) * 1e3)
    s = summary(ms)
    valid = disp >= 0  # CV_16S, disparity * 16; invalid = (minDisparity-1)*16
    s["valid_fraction"] = float(np.count_nonzero(valid)) / disp.size
    return s


def parse_json(stdout):
    """The first JSON object in stdout (pretty-printed by `bench --json`)."""
    i = stdout.find("{")
    if i < 0:
        raise ValueError("no JSON object in the output of bench")
    obj, _ = json.JSONDecoder().raw_decode(stdout[i:])
    return obj


def run_model(args, threads):
    """Returns (report, row, ms, statistic, on_pair, command) for one thread count."""
    base = [args.dwt_stereo, "bench", "--preset", args.preset,
            "--frames", str(args.repeats), "--threads", str(threads), "--json"]
    with_pair = base[:2] + ["--left", args.left, "--right", args.right] + base[2:]
    tries = [(base, False)] if args._model_fallback else [(with_pair, True), (base, False)]
    for cmd, on_pair in tries:
        p = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if p.returncode == 0:
            rep = parse_json(p.stdout)
            rows = [r for r in rep.get("rows", []) if r.get("threads") == threads]
            row = rows[0] if rows else rep["rows"][0]
            ms = row.get("median_ms", row.get("ms_per_frame"))
            stat = "median_ms" if "median_ms" in row else "ms_per_frame (mean)"
            return rep, row, float(ms), stat, on_pair, cmd
        err = p.stderr.strip()
        if on_pair and "unexpected argument" in err and ("--left" in err or "--right" in err):
            # Older binary: no --left/--right; fall back to its synthetic pair.
            args._model_fallback = True
            continue
        raise RuntimeError(f"{' '.join(cmd)} exited {p.returncode}:\n{err}")
    raise RuntimeError("bench did not run")


def fmt_ms(v):
    return f"{v:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--left", required=True)
    ap.add_argument("--right", required=True)
    ap.add_argument("--dwt-stereo", default="target/release/dwt-stereo",
                    help="the dwt-stereo binary (default target/release/dwt-stereo)")
    ap.add_argument("--repeats", type=int, default=7, help="timed runs per case (default 7)")
    ap.add_argument("--threads", type=int, default=2,
                    help="the larger thread count; 1 is always timed too (default 2)")
    ap.add_argument("--preset", default="core64", help="model preset (default core64)")
    ap.add_argument("--dmax", type=int, default=64,
                    help="OpenCV numDisparities (default 64, the core-64's dmax)")
    ap.add_argument("--opencv-only", action="store_true",
                    help="time only OpenCV (model binary not available)")
    ap.add_argument("--json-out", help="also write every number to this JSON file")
    args = ap.parse_args()
    args._model_fallback = False
    if args.repeats < 1 or args.threads < 1:
        ap.error("--repeats and --threads must be >= 1")
    if not args.opencv_only and not os.access(args.dwt_stereo, os.X_OK):
        sys.exit(f"{args.dwt_stereo} is not an executable (build it, or pass --opencv-only)")

    left = cv2.imread(args.left, cv2.IMREAD_COLOR)
    right = cv2.imread(args.right, cv2.IMREAD_COLOR)
    if left is None or right is None:
        sys.exit(f"cannot read {args.left if left is None else args.right}")
    if left.shape != right.shape:
        sys.exit(f"left {left.shape} and right {right.shape} differ in size")
    h, w = left.shape[:2]
    counts = sorted({1, args.threads})

    now = datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0)
    builders = busy_builders()
    info = {
        "machine": {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
                    "loadavg_at_start": os.getloadavg()},
        "date_utc": now.isoformat(),
        "opencv": cv2.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "pair": {"left": os.path.abspath(args.left), "right": os.path.abspath(args.right),
                 "width": w, "height": h, "channels": left.shape[2]},
        "repeats": args.repeats,
        "thread_counts": counts,
        "other_builds_running_at_start": builders,
    }
    print(f"machine: {info['machine']['cpu']}, os.cpu_count() = {os.cpu_count()}, "
          f"load average at start {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"date: {info['date_utc']}")
    print(f"opencv: {cv2.__version__} (numpy {np.__version__}, python {platform.python_version()})")
    print(f"pair: {args.left} / {args.right} ({w}x{h}, {left.shape[2]} channels)")
    print(f"OpenCV StereoSGBM: minDisparity 0, numDisparities {args.dmax}, blockSize 5, "
          f"P1 {8 * 3 * 25}, P2 {32 * 3 * 25}; 1 warm-up + {args.repeats} timed runs each")
    if builders:
        print(f"WARNING: cargo/rustc running while timing ({len(builders)} process(es)); "
              "numbers are contended")
    sys.stdout.flush()

    # OpenCV
    ocv = {}
    for t in counts:
        for name, attr, _ in MODES:
            print(f"  timing OpenCV {name} at {t} thread(s) ...", file=sys.stderr, flush=True)
            ocv[(name, t)] = time_opencv(left, right, attr, t, args.repeats, args.dmax)

    # Model
    model = {}
    model_note = None
    if args.opencv_only:
        model_note = "model: not run (--opencv-only)"
    else:
        for t in counts:
            print(f"  timing model {args.preset} at {t} thread(s) ...", file=sys.stderr, flush=True)
            rep, row, ms, stat, on_pair, cmd = run_model(args, t)
            model[t] = {"ms": ms, "statistic": stat, "on_pair": on_pair,
                        "command": cmd, "report": rep, "row": row}
        if not all(m["on_pair"] for m in model.values()):
            rep = next(iter(model.values()))["report"]
            model_note = (f"NOTE: the binary rejects --left/--right: the model ran on its "
                          f"synthetic pair of the same size ({rep['width']}x{rep['height']}, "
                          f"dmax {rep['dmax']}), not on this pair")
        else:
            model_note = "model ran on the same pair"
        rep = next(iter(model.values()))["report"]
        if (rep.get("width"), rep.get("height")) != (w, h):
            model_note += (f"; WARNING: model frame {rep.get('width')}x{rep.get('height')} "
                           f"differs from the pair's {w}x{h}")
        stats = {m["statistic"] for m in model.values()}
        model_note += f"; model time = {', '.join(sorted(stats))} over {args.repeats} frames"

    if model_note:
        print(model_note)
    print()
    print("| what | threads | median ms/frame | model speed-up (x) |")
    print("|---|---|---|---|")
    table = []
    for name, _, desc in MODES:
        for t in counts:
            o = ocv[(name, t)]["median_ms"]
            m = model.get(t, {}).get("ms")
            sp = o / m if m else None
            table.append({"what": f"OpenCV {name}", "threads": t, "median_ms": o,
                          "model_speedup": sp})
            print(f"| OpenCV {name} | {t} | {fmt_ms(o)} | "
                  f"{'-' if sp is None else f'{sp:.2f}'} |")
    for t in counts:
        if t in model:
            m = model[t]
            tag = "" if m["on_pair"] else " (synthetic pair)"
            table.append({"what": f"model {args.preset}", "threads": t, "median_ms": m["ms"],
                          "model_speedup": 1.0, "on_pair": m["on_pair"]})
            print(f"| model {args.preset}{tag} | {t} | {fmt_ms(m['ms'])} | 1.00 |")

    print()
    print("spread (OpenCV, ms/frame over the timed runs):")
    print("| what | threads | min | median | max | MDE/s (median) | valid px |")
    print("|---|---|---|---|---|---|---|")
    for name, _, _ in MODES:
        for t in counts:
            o = ocv[(name, t)]
            mde = w * h * args.dmax / (o["median_ms"] / 1e3) / 1e6
            print(f"| OpenCV {name} | {t} | {fmt_ms(o['min_ms'])} | {fmt_ms(o['median_ms'])} "
                  f"| {fmt_ms(o['max_ms'])} | {mde:.0f} | {o['valid_fraction'] * 100:.1f}% |")
    for t in counts:
        if t in model:
            r = model[t]["row"]
            print(f"| model {args.preset} | {t} | - | {fmt_ms(model[t]['ms'])} | - "
                  f"| {r.get('mde_per_s', float('nan')):.0f} | - |")
    print()
    print("OpenCV computes the left disparity map only (CV_16S, 1/16 px); "
          "model numbers are its full golden pipeline for the preset.")
    builders_end = busy_builders()
    if builders_end and not builders:
        print(f"WARNING: cargo/rustc started during the run ({len(builders_end)} process(es)); "
              "numbers may be contended")

    if args.json_out:
        out = dict(info)
        out["opencv_runs"] = [
            {"mode": name, "threads": t, **ocv[(name, t)]} for name, _, _ in MODES for t in counts
        ]
        out["model_runs"] = [
            {"threads": t, "ms": m["ms"], "statistic": m["statistic"], "on_pair": m["on_pair"],
             "command": m["command"], "report": m["report"]}
            for t, m in model.items()
        ]
        out["model_note"] = model_note
        out["table"] = table
        out["other_builds_running_at_end"] = builders_end
        with open(args.json_out, "w") as f:
            json.dump(out, f, indent=2)
        print(f"wrote {args.json_out}")


if __name__ == "__main__":
    main()
