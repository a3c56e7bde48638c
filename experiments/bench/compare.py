#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Compare two Google Benchmark JSON runs of vox_bench and flag regressions.

    compare.py BASELINE.json CANDIDATE.json [--threshold 0.10] [--metric real_time|cpu_time]

For every benchmark present in both runs, the time of the run is its median over
repetitions (the `median` aggregate when the run has one, else the median of the plain
iterations), converted to nanoseconds. ratio = candidate / baseline; a ratio above
1 + threshold is a regression, below 1 / (1 + threshold) an improvement. Prints one table
(markdown) and exits 1 when there is at least one regression, 0 otherwise, 2 on bad input.
Benchmarks only in one of the runs are listed, never counted as regressions.

The machine is noisy (2 shared cores): compare runs made on the same machine, with
repetitions (`./vox bench` uses 3), and treat single flags near the threshold with care.
"""

import argparse
import json
import statistics
import sys

UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def die(message):
    print(f"compare.py: {message}", file=sys.stderr)
    sys.exit(2)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as e:
        die(f"{path}: cannot read: {e.strerror}")
    except json.JSONDecodeError as e:
        die(f"{path}: not JSON: {e}")
    if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
        die(f"{path}: not a Google Benchmark JSON file (no 'benchmarks')")
    return data


def medians(data, path, metric):
    """name -> median time in ns."""
    plain, aggregate = {}, {}
    for b in data["benchmarks"]:
        if not isinstance(b, dict) or "name" not in b:
            die(f"{path}: malformed benchmark entry")
        if b.get("error_occurred"):
            continue
        if metric not in b:
            die(f"{path}: benchmark {b['name']} has no {metric}")
        unit = b.get("time_unit", "ns")
        if unit not in UNIT_NS:
            die(f"{path}: benchmark {b['name']}: unknown time unit {unit}")
        t = float(b[metric]) * UNIT_NS[unit]
        base = b.get("run_name", b["name"])
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                aggregate[base] = t
        else:
            plain.setdefault(base, []).append(t)
    out = {name: statistics.median(ts) for name, ts in plain.items()}
    out.update(aggregate)  # the library's own median wins when present
    return out


def fmt_ns(t):
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("us", 1e3)):
        if t >= scale:
            return f"{t / scale:.3g} {unit}"
    return f"{t:.3g} ns"


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline")
    ap.add_argument("candidate")
    ap.add_argument("--threshold", type=float, default=0.10,
                    help="relative slow-down that counts as a regression (default 0.10)")
    ap.add_argument("--metric", choices=("real_time", "cpu_time"), default="real_time")
    args = ap.parse_args(argv)
    if not args.threshold > 0:
        die("--threshold must be > 0")
    a = medians(load(args.baseline), args.baseline, args.metric)
    b = medians(load(args.candidate), args.candidate, args.metric)

    regressions = improvements = 0
    print(f"| benchmark | {args.baseline} | {args.candidate} | ratio | verdict |")
    print("|---|---:|---:|---:|---|")
    for name in sorted(set(a) | set(b)):
        if name not in a or name not in b:
            where = "baseline" if name in a else "candidate"
            print(f"| {name} | {fmt_ns(a[name]) if name in a else '—'} | "
                  f"{fmt_ns(b[name]) if name in b else '—'} | | only in {where} |")
            continue
        ratio = b[name] / a[name] if a[name] > 0 else float("inf")
        verdict = ""
        if ratio > 1 + args.threshold:
            verdict = "REGRESSION"
            regressions += 1
        elif ratio < 1 / (1 + args.threshold):
            verdict = "faster"
            improvements += 1
        print(f"| {name} | {fmt_ns(a[name])} | {fmt_ns(b[name])} | {ratio:.2f} | {verdict} |")
    print(f"\n{regressions} regression(s) over {args.threshold:.0%}, {improvements} improvement(s),"
          f" {len(set(a) & set(b))} benchmark(s) compared ({args.metric}).")
    return 1 if regressions else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
