#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Plots of an experiment, made from its cells.csv only (DESIGN.md, Experiments).

    python3 experiments/plot.py results/<name>/cells.csv

Writes PNGs next to cells.csv, each only when the columns it needs vary:
  visibility.png    precision, recall and intrusions per criterion and ray connectivity
  normal_error.png  mean angular error against `true` per estimator (one panel per scene)
  cost.png          time per stage (time_* columns) and ray steps against resolution
`vox run` calls this script when python3 and matplotlib are available.
"""
import csv
import math
import os
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

META = {"Software": None}  # no version stamp: same data, same bytes


def number(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def distinct(rows, col):
    return list(OrderedDict.fromkeys(r[col] for r in rows if col in r))


def camera_names(rows):
    return {c: (c if len(c) <= 24 else c[:21] + "...") for c in distinct(rows, "camera")}


def plot_visibility(rows, out):
    if not rows or "precision" not in rows[0] or all(r["precision"] == "" for r in rows):
        return None
    groups = OrderedDict()
    for r in rows:
        groups.setdefault((r["criterion"], r["rays"]), []).append(r)
    series = distinct(rows, "camera")
    names = camera_names(rows)
    metrics = [("precision", "precision"), ("recall", "recall"), ("intrusions", "intrusions"),
               ("gaps", "gaps")]
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.2 * len(metrics), 3.6))
    width = 0.8 / max(1, len(series))
    labels = [f"{c}\n{r}-rays" for c, r in groups]
    for ax, (col, title) in zip(axes, metrics):
        for k, cam in enumerate(series):
            ys = []
            for g in groups.values():
                vals = [number(r[col]) for r in g if r["camera"] == cam]
                vals = [v for v in vals if not math.isnan(v)]
                ys.append(sum(vals) / len(vals) if vals else math.nan)
            xs = [i + (k - (len(series) - 1) / 2) * width for i in range(len(groups))]
            ax.bar(xs, ys, width, label=names[cam])
        ax.set_xticks(range(len(groups)))
        ax.set_xticklabels(labels, fontsize=7)
        ax.set_title(title)
        if col in ("precision", "recall"):
            lo = min([number(r[col]) for r in rows if r[col] != ""] + [1.0])
            ax.set_ylim(max(0.0, lo - 0.05), 1.0)
    axes[0].legend(fontsize=7)
    fig.suptitle("visibility against the exact reference (mean over other parameters)")
    fig.tight_layout()
    path = os.path.join(out, "visibility.png")
    fig.savefig(path, dpi=100, metadata=META)
    plt.close(fig)
    return path


def plot_normals(rows, out):
    if not rows or "normal_err_mean" not in rows[0] or "camera" in rows[0]:
        return None
    scenes = distinct(rows, "scene")
    est = distinct(rows, "normals")
    res_col = "resolution" if "resolution" in rows[0] else "voxel_size"
    n = len(scenes)
    cols = min(n, 4)
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4 * cols, 3.4 * ((n + cols - 1) // cols)),
                             squeeze=False)
    for i, sc in enumerate(scenes):
        ax = axes[i // cols][i % cols]
        for e in est:
            pts = sorted((number(r[res_col]), number(r["normal_err_mean"]))
                         for r in rows if r["scene"] == sc and r["normals"] == e)
            if e == "true" or not pts:
                continue
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=e)
        ax.set_title(sc)
        ax.set_xlabel(res_col)
        ax.set_ylabel("mean angular error (deg)")
        ax.grid(alpha=0.3)
    for j in range(n, len(axes.flat)):
        axes.flat[j].axis("off")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("normal estimators: angular error against `true`")
    fig.tight_layout()
    path = os.path.join(out, "normal_error.png")
    fig.savefig(path, dpi=100, metadata=META)
    plt.close(fig)
    return path


def plot_cost(rows, out):
    if not rows or "resolution" not in rows[0] or len(distinct(rows, "resolution")) < 2:
        return None
    times = [c for c in rows[0] if c.startswith("time_") and c != "time_cell"]
    by_res = defaultdict(list)
    for r in rows:
        by_res[number(r["resolution"])].append(r)
    res = sorted(by_res)
    has_steps = "steps" in rows[0] and "rays" in rows[0]
    fig, axes = plt.subplots(1, 2 if has_steps else 1, figsize=(10 if has_steps else 5.5, 3.8),
                             squeeze=False)
    ax = axes[0][0]
    for t in times:
        ys = []
        for x in res:
            vals = [number(r[t]) for r in by_res[x] if r[t] != ""]
            ys.append(max(sum(vals) / len(vals), 1e-5) if vals else math.nan)
        if all(math.isnan(y) for y in ys):
            continue
        ax.plot(res, ys, marker="o", label=t[5:])
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("resolution")
    ax.set_ylabel("seconds (mean per cell)")
    ax.set_title("time per stage")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    if has_steps:
        ax = axes[0][1]
        for rays in distinct(rows, "rays"):
            ys = []
            for x in res:
                vals = [number(r["steps"]) for r in by_res[x] if r["rays"] == rays]
                ys.append(sum(vals) / len(vals) if vals else math.nan)
            ax.plot(res, ys, marker="o", label=f"{rays}-rays")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("resolution")
        ax.set_ylabel("ray voxel steps (mean per cell)")
        ax.set_title("ray steps")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    path = os.path.join(out, "cost.png")
    fig.savefig(path, dpi=100, metadata=META)
    plt.close(fig)
    return path


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    out = os.path.dirname(os.path.abspath(argv[1]))
    for fn in (plot_visibility, plot_normals, plot_cost):
        path = fn(rows, out)
        if path:
            print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
