#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Quick start: voxelize a mesh, decide which surface points are visible, plot them.

    ./vox python libvox/examples/python/quickstart.py [MESH] [-o FIGURE.png]

MESH defaults to the shared bunny (../shared/meshes/bunny.obj beside the checkout). The figure
shows every surface point projected on the image plane of an orthographic camera looking down
-z, coloured by its state (visible, occluded by a surface point, occluded by an inside point,
back-facing), next to the exact reference's verdict."""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import libvox

SHARED = pathlib.Path(__file__).resolve().parents[4] / "shared" / "meshes"
COLOURS = {libvox.VISIBLE: "tab:green", libvox.OCCLUDED_SURFACE: "tab:orange",
           libvox.OCCLUDED_INSIDE: "tab:red", libvox.BACK_FACING: "lightgrey"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh", nargs="?", default=str(SHARED / "bunny.obj"))
    ap.add_argument("-o", "--output", default="quickstart.png", help="figure (.png)")
    ap.add_argument("--res", type=int, default=96, help="voxels along the longest axis")
    a = ap.parse_args()

    # The three lines of the README: scene, visible points, their states.
    scene = libvox.voxelize(a.mesh, res=a.res)
    vis = libvox.visible(scene, ortho=(0, 0, -1), reference="mesh")
    print(scene)
    for s, name in enumerate(libvox.STATES):
        print(f"  {name:17s} {np.count_nonzero(vis['state'] == s):7d}")
    agree = np.count_nonzero((vis["state"] == libvox.VISIBLE) == (vis["exact"] == 1))
    print(f"  agrees with the exact reference on {agree} of {len(vis['state'])} points")

    # Looking down -z: x to the right, y up; nearer points (larger z) drawn last.
    xyz = vis["world"]
    order = np.argsort(xyz[:, 2])
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharex=True, sharey=True)
    for s in (libvox.BACK_FACING, libvox.OCCLUDED_INSIDE, libvox.OCCLUDED_SURFACE, libvox.VISIBLE):
        sel = order[vis["state"][order] == s]
        axes[0].scatter(xyz[sel, 0], xyz[sel, 1], s=2, c=COLOURS[s], label=libvox.STATES[s])
    axes[0].set_title("discrete decision (halfspace, 26-rays)")
    axes[0].legend(markerscale=4, loc="lower right", fontsize=8)
    visible = vis["state"] == libvox.VISIBLE
    exact = vis["exact"] == 1
    for sel, colour, label in [(visible & exact, "tab:green", "both visible"),
                               (visible & ~exact, "tab:red", "false positive"),
                               (~visible & exact, "tab:blue", "false negative")]:
        axes[1].scatter(xyz[sel, 0], xyz[sel, 1], s=2, c=colour, label=label)
    axes[1].set_title("against the exact mesh reference")
    axes[1].legend(markerscale=4, loc="lower right", fontsize=8)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x")
    axes[0].set_ylabel("y")
    fig.suptitle(f"{pathlib.Path(a.mesh).name}, {'x'.join(map(str, scene.dims))} voxels, "
                 f"ortho (0, 0, -1)")
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
