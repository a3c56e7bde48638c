#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The paper's Fig. 6 sweep (experiments/configs/paper-fig6.yaml) written in Python: two
spheres in 75^3, normals true and tw:r=2, an orthographic and a perspective camera, criteria
halfspace / strict / tangent, 26-rays, metrics against the exact mesh reference. Every row is
compared with results/paper-fig6/cells.csv, column by column (every column but the timings and
the image path), formatted as the harness formats them (%.6g, counts as integers).

    ./vox python libvox/examples/python/fig6_sweep.py [--row N] [--results DIR]

Exit status 0 when every compared row is identical."""

import argparse
import csv
import pathlib
import sys

import numpy as np

import libvox

HERE = pathlib.Path(__file__).resolve()
RESULTS = HERE.parents[3] / "results" / "paper-fig6"


def num(v):
    """A cell as the harness prints it (experiments/harness/table.cpp: num)."""
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if v is None or np.isinf(v):
        return "inf" if v is None or v > 0 else "-inf"
    return "nan" if np.isnan(v) else "%.6g" % v


def flat(d, prefix=""):
    """Nested metrics {"coverage": {"median": ...}} -> {"coverage_median": ...} (CSV columns)."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + k + "_"))
        else:
            out[prefix + k] = v
    return out


def camera_kwargs(label):
    """A cells.csv camera column ("ortho:0,0,-1", "persp:E;look_at=L;up=U") as keywords."""
    kind, _, rest = label.partition(":")
    parts = rest.split(";")
    if kind == "ortho":
        return {"ortho": parts[0]}
    keys = dict(p.split("=", 1) for p in parts[1:])
    return {"persp": ",".join([parts[0], keys["look_at"], keys["up"]])}


def cell(scene, normals_cache, row):
    """The columns one row of the sweep computes (experiments/harness/cell.cpp)."""
    spec = row["normals"]
    if spec not in normals_cache:
        normals_cache[spec] = libvox.normals(scene, spec, return_fallbacks=True)
    normals, fallbacks = normals_cache[spec]
    truth = normals_cache.setdefault("true", libvox.normals(scene, "true", return_fallbacks=True))[0]
    cam = camera_kwargs(row["camera"])
    kw = dict(criterion=row["criterion"], rays=row["rays"], normals=normals, **cam)
    vis = libvox.visible(scene, **kw)
    m = libvox.compare(scene, reference=row["reference"], tau_image=float(row["tau_image_px"]),
                       tau_depth=float(row["tau_depth_voxels"]), **kw)
    counts = np.bincount(vis["state"], minlength=4)
    front = len(vis["state"]) - counts[libvox.BACK_FACING]
    steps = int(vis["steps"].sum())
    err = libvox.angular_error(normals, truth)
    out = {
        "dims": "x".join(map(str, scene.dims)),
        "h": num(scene.voxel_size),
        "objects": num(len(scene.objects)),
        "surface_points": num(len(scene.points)),
        "inside_points": num(scene.inside_count),
        "front_facing": num(front),
        "visible": num(counts[libvox.VISIBLE]),
        "occluded_inside": num(counts[libvox.OCCLUDED_INSIDE]),
        "occluded_surface": num(counts[libvox.OCCLUDED_SURFACE]),
        "back_facing": num(counts[libvox.BACK_FACING]),
        "steps": num(steps),
        "steps_per_ray": num(steps / front if front else 0.0),
        "normal_err_mean": num(err["mean"]),
        "normal_err_p95": num(err["p95"]),
        "normal_fallbacks": num(fallbacks),
    }
    for k, v in flat(m["metrics"]).items():
        if not k.startswith("objects_"):
            out[k] = num(v)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--row", type=int, help="only this cell (0-based, the 'cell' column)")
    ap.add_argument("--results", type=pathlib.Path, default=RESULTS, help="the sweep's folder")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.results / "cells.csv", newline="")))
    if a.row is not None:
        rows = [r for r in rows if int(r["cell"]) == a.row]
        if not rows:
            sys.exit(f"fig6_sweep: no cell {a.row} in {a.results / 'cells.csv'}")
    skip = {"cell", "cell_key", "image"}
    scenes, normals_cache, bad = {}, {}, 0
    for row in rows:
        key = (row["scene"], int(row["resolution"]), int(row["border"]))
        if key not in scenes:  # one scene per (scene, resolution, border), as the harness
            scenes[key] = libvox.voxelize(row["scene"], res=key[1], border=key[2],
                                          components=row["components"], method=row["method"])
            normals_cache = {}
        got = cell(scenes[key], normals_cache, row)
        compared = [c for c in row if c in got and c not in skip and not c.startswith("time_")]
        diff = [(c, row[c], got[c]) for c in compared if row[c] != got[c]]
        missing = [c for c in row if c not in got and c not in skip and not c.startswith("time_")
                   and c not in ("scene", "resolution", "method", "components", "border", "normals",
                                 "camera", "criterion", "rays", "reference", "tau_image_px",
                                 "tau_depth_voxels")]
        status = "identical" if not diff else f"{len(diff)} columns differ"
        print(f"cell {row['cell']} ({row['normals']}, {row['camera']}, {row['criterion']}): "
              f"{len(compared)} columns {status}; visible {got['visible']}, tp {got['tp']}, "
              f"fp {got['fp']}, fn {got['fn']}, intrusions {got['intrusions']}")
        for c, want, have in diff:
            print(f"  {c}: cells.csv {want}, Python {have}")
        if missing:
            print(f"  not computed here: {', '.join(missing)}")
        bad += bool(diff) or bool(missing)
    print("every row identical" if not bad else f"{bad} rows differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
