# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared pieces of the Python module's tests: the `vox` program (path in $VOX_CLI, set by
CTest), an independent ASCII PLY reader (numpy only, not the module's read_points) and the
source folders."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("VOX_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
SHARED_MESHES = pathlib.Path(os.environ.get("VOX_SHARED_MESHES", SOURCE_DIR.parent / "shared" / "meshes"))


def vox_cli():
    path = os.environ.get("VOX_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("VOX_CLI (the built vox program) is not set")
    return path


def run_cli(*args, check=True):
    """Run `vox ARGS...`; returns the CompletedProcess (stdout and stderr as text)."""
    r = subprocess.run([vox_cli(), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"vox {' '.join(map(str, args))} failed ({r.returncode}): {r.stderr}")
    return r


def cli_error(*args):
    """The one-line message of a failing `vox` run (after 'vox: error: ')."""
    r = run_cli(*args, check=False)
    assert r.returncode != 0, f"vox {args} should fail"
    line = r.stderr.strip().splitlines()[0]
    assert line.startswith("vox: error: "), line
    return line[len("vox: error: "):]


def read_ply_ascii(path):
    """Parse an ASCII points PLY (docs/formats.md) into the arrays visible() returns."""
    lines = pathlib.Path(path).read_text().splitlines()
    assert lines[0] == "ply" and lines[1] == "format ascii 1.0"
    props, comments, count, n = [], {}, 0, 2
    while lines[n] != "end_header":
        words = lines[n].split()
        if words[:2] == ["comment", "vox"] and len(words) >= 3:
            comments[words[2]] = " ".join(words[3:])
        elif words[:2] == ["element", "vertex"]:
            count = int(words[2])
        elif words[0] == "property":
            props.append(words[2])
        n += 1
    body = lines[n + 1:n + 1 + count]
    cols = {p: [] for p in props}
    for line in body:
        for p, w in zip(props, line.split()):
            cols[p].append(w)
    col = lambda p, t: np.array(cols[p], dtype=t)
    out = {
        "world": np.stack([col(a, np.float64) for a in "xyz"], axis=1),
        "points": np.stack([col(a, np.int32) for a in "ijk"], axis=1),
        "normals": np.stack([col(a, np.float32) for a in ("nx", "ny", "nz")], axis=1),
        "object": col("object", np.int64),
        "state": col("state", np.uint8),
        "blocker": np.stack([col(a, np.int32) for a in ("bi", "bj", "bk")], axis=1),
        "steps": col("steps", np.int32),
        "comments": comments,
    }
    if "exact" in cols:
        out["exact"] = col("exact", np.uint8)
    return out


def read_json(path):
    return json.loads(pathlib.Path(path).read_text())


def plain(obj):
    """Tuples to lists, as JSON has them (for comparing a module dict with a CLI document)."""
    return json.loads(json.dumps(obj))
