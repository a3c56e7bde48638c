#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Re-check conjecture witnesses (results/conjecture/witnesses/<id>/, docs/conjecture.md): load
each witness's scene.vol, decide its view with 6- and 26-rays through the module, and check
that the witness point has the recorded states and blockers (state6/blocker6,
state26/blocker26: the two ray models disagree there) and that every point equals the
committed rays6.ply / rays26.ply.

    ./vox python libvox/examples/python/witness_recheck.py [WITNESS_DIR ...]

Exit status 0 when every witness re-checks."""

import json
import pathlib
import sys

import numpy as np

import libvox

WITNESSES = pathlib.Path(__file__).resolve().parents[3] / "results" / "conjecture" / "witnesses"


def recheck(folder):
    w = json.loads((folder / "witness.json").read_text())
    scene = libvox.voxelize(folder / w["scene"], border=w["border"])
    point = np.array(w["point"], dtype=np.int32)
    index = np.flatnonzero((scene.points == point).all(axis=1))
    problems = []
    if len(index) != 1:
        return [f"point {w['point']} is not a surface point"]
    n = index[0]
    states = {}
    for rays in ("6", "26"):
        vis = libvox.visible(scene, camera=w["camera"], criterion=w["criterion"], rays=rays,
                             normals=w["normals"])
        state = libvox.STATES[vis["state"][n]]
        states[rays] = state
        if state != w["state" + rays]:
            problems.append(f"{rays}-rays: state {state}, witness says {w['state' + rays]}")
        if vis["blocker"][n].tolist() != w["blocker" + rays]:
            problems.append(f"{rays}-rays: blocker {vis['blocker'][n].tolist()}, witness says "
                            f"{w['blocker' + rays]}")
        ply = folder / f"rays{rays}.ply"
        if ply.exists():
            saved = libvox.read_points(ply)
            for key in ("points", "state", "blocker", "steps", "object"):
                if not np.array_equal(saved[key], vis[key]):
                    problems.append(f"{ply.name}: {key} differs")
            if not np.array_equal(saved["normals"], vis["normals"].astype(np.float32)):
                problems.append(f"{ply.name}: normals differ")
    if states["6"] == states["26"]:
        problems.append("the ray models agree: not a witness")
    if len(scene.objects) != w["objects"] or sum(o["voxels"] for o in scene.objects) != w["voxels"]:
        problems.append("objects or voxel count differ from witness.json")
    print(f"{w['id']}: point {w['point']}, {w['kind']}: 6-rays {states['6']}, 26-rays "
          f"{states['26']} -> {'re-checked' if not problems else 'FAILED'}")
    for p in problems:
        print("  " + p)
    return problems


def main(argv):
    folders = [pathlib.Path(a) for a in argv] or sorted(p for p in WITNESSES.iterdir() if p.is_dir())
    if not folders:
        sys.exit(f"witness_recheck: no witness in {WITNESSES}")
    failed = sum(bool(recheck(f)) for f in folders)
    print(f"{len(folders) - failed} of {len(folders)} witnesses re-checked")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
