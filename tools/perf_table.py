#!/usr/bin/env python3
"""Print this machine's performance table (markdown) from criterion's own estimates.

Runs `cargo bench --bench B -- --quick` for each bench B (default: cnn and world), then reads
the estimates criterion wrote in this run (target/criterion/**/new/estimates.json, only the
files written after the run started, so older results never leak in) and prints one markdown
table: the machine (CPU model, the SIMD flags the settle's paths use, cores, load average
before and after), the commit, each benchmark's median with criterion's 95 % interval, and the
ratios that docs/performance.md quotes, all taken from the same run.

    python3 tools/perf_table.py                 # cnn and world benches, --quick
    python3 tools/perf_table.py --bench world   # only the world bench
    python3 tools/perf_table.py --no-run        # only read estimates (newer than --since)
    python3 tools/perf_table.py --full          # criterion's default sampling, not --quick

Needs only Python 3 and cargo; the benches are built with the release profile.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent

# Ratios quoted by docs/performance.md: (label, numerator id, denominator id).
RATIOS = [
    (
        "control tick / bare Rapier step + 15 rays",
        "spark-testing/control_tick_basic",
        "spark-testing/bare_rapier_step_15_rays",
    ),
    (
        "control tick, one Stop cast per action (`StopCast::WholeStep`) / bare step + 15 rays",
        "spark-testing/control_tick_basic_whole_step_cast",
        "spark-testing/bare_rapier_step_15_rays",
    ),
    (
        "controller alone / control tick",
        "spark-testing/controller_act_basic",
        "spark-testing/control_tick_basic",
    ),
]
for _input in ("table_7_1_gamma5", "robot_gamma20"):
    for _path in ("fast", "fast_avx2", "fast_avx512", "fast_portable"):
        RATIOS.append(
            (
                f"Euler dt 0.004 / {_path} ({_input})",
                f"settle/euler_dt0.004/{_input}",
                f"settle/{_path}/{_input}",
            )
        )


def cpu_info():
    model, flags = platform.processor() or "unknown", set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                key = key.strip()
                if key == "model name" and model in ("unknown", "", platform.processor()):
                    model = value.strip()
                elif key == "flags" and not flags:
                    flags = set(value.split())
    except OSError:
        pass
    return model, flags


def load_average():
    try:
        return "{:.2f} / {:.2f} / {:.2f}".format(*os.getloadavg())
    except OSError:
        return "unknown"


def git(*args):
    try:
        out = subprocess.run(
            ["git", *args], cwd=ROOT, capture_output=True, text=True, check=True
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def fmt_time(ns):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.4g} {unit}"
    return f"{ns:.4g} ns"


def read_estimates(since):
    """{full_id: (median ns, lower ns, upper ns, typical ns)} for the estimates written after
    `since`; "typical" is what criterion prints as the time (the slope, else the mean)."""
    found = {}
    base = ROOT / "target" / "criterion"
    for est in base.glob("**/new/estimates.json"):
        if est.stat().st_mtime < since:
            continue
        meta = est.parent / "benchmark.json"
        try:
            full_id = json.loads(meta.read_text())["full_id"]
            data = json.loads(est.read_text())
            median = data["median"]
            typical = (data.get("slope") or data["mean"])["point_estimate"]
        except (OSError, ValueError, KeyError) as e:
            print(f"perf_table: skipping {est}: {e}", file=sys.stderr)
            continue
        ci = median["confidence_interval"]
        found[full_id] = (
            median["point_estimate"],
            ci["lower_bound"],
            ci["upper_bound"],
            typical,
        )
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", action="append", help="bench target (repeatable)")
    ap.add_argument("--full", action="store_true", help="without --quick")
    ap.add_argument("--no-run", action="store_true", help="only read estimates")
    ap.add_argument(
        "--since",
        type=float,
        default=0.0,
        help="with --no-run: only estimates newer than this Unix time",
    )
    args = ap.parse_args()
    benches = args.bench or ["cnn", "world"]

    load_before = load_average()
    started = time.time()
    if not args.no_run:
        cmd = ["cargo", "bench"]
        for b in benches:
            cmd += ["--bench", b]
        cmd += ["--"] + ([] if args.full else ["--quick"])
        print("perf_table: running", " ".join(cmd), file=sys.stderr)
        rc = subprocess.run(cmd, cwd=ROOT, stdout=sys.stderr).returncode
        if rc != 0:
            print(f"perf_table: cargo bench failed (exit {rc})", file=sys.stderr)
            return 1
    else:
        started = args.since
    load_after = load_average()
    est = read_estimates(started)
    if not est:
        print("perf_table: no criterion estimates found", file=sys.stderr)
        return 1

    model, flags = cpu_info()
    simd = ", ".join(
        f"{f} {'yes' if f in flags else 'no'}" for f in ("avx2", "fma", "avx512f")
    )
    commit = git("rev-parse", "--short", "HEAD")
    if git("status", "--porcelain", "--untracked-files=no"):
        commit += " (with uncommitted changes)"
    rustc = subprocess.run(
        ["rustc", "--version"], capture_output=True, text=True
    ).stdout.strip()
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")

    print(f"Machine: **{model}** ({simd}; {os.cpu_count()} logical cores).  ")
    print(f"Load average (1 / 5 / 15 min): {load_before} before, {load_after} after.  ")
    how = "python3 tools/perf_table.py"
    if args.bench:
        how += "".join(" --bench " + b for b in benches)
    if args.full:
        how += " --full"
    sampling = "default sampling" if args.full else "`--quick`"
    print(
        f"Measured {when}, commit {commit}, {rustc}; `{how}` "
        f"(criterion {sampling}, one run)."
    )
    print()
    print("| benchmark | median | 95 % interval of the median | criterion's time (slope) |")
    print("|---|---|---|---|")
    for full_id in sorted(est):
        m, lo, hi, typ = est[full_id]
        print(
            f"| `{full_id}` | {fmt_time(m)} | {fmt_time(lo)} – {fmt_time(hi)} | {fmt_time(typ)} |"
        )
    rows = [
        (label, est[a][0] / est[b][0], est[a][3] / est[b][3])
        for label, a, b in RATIOS
        if a in est and b in est
    ]
    if rows:
        print()
        print("| ratio (same run) | of the medians | of criterion's times |")
        print("|---|---|---|")
        for label, r, rt in rows:
            print(f"| {label} | {r:.3g}× | {rt:.3g}× |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
