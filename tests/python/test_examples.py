# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python examples (libvox/examples/python) run as a user runs them and succeed."""

import os
import pathlib
import subprocess
import sys

import pytest

from conftest import SHARED_MESHES, SOURCE_DIR

EXAMPLES = SOURCE_DIR / "libvox" / "examples" / "python"


def run_example(name, *args, cwd=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], env=env, cwd=cwd,
                       capture_output=True, text=True)
    assert r.returncode == 0, f"{name} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r.stdout


@pytest.mark.skipif(not (SHARED_MESHES / "bunny.obj").exists(), reason="../shared/meshes absent")
def test_quickstart_writes_the_figure(tmp_path):
    pytest.importorskip("matplotlib")
    out = tmp_path / "quickstart.png"
    text = run_example("quickstart.py", SHARED_MESHES / "bunny.obj", "--res", "64", "-o", out)
    assert "visible" in text and "agrees with the exact reference" in text
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10000


def test_fig6_sweep_reproduces_the_committed_rows():
    text = run_example("fig6_sweep.py")
    assert "every row identical" in text
    assert text.count("columns identical") == 12


def test_witnesses_recheck():
    text = run_example("witness_recheck.py")
    lines = [l for l in text.splitlines() if "->" in l]
    assert lines and all(l.endswith("re-checked") for l in lines)


def test_quickstart_notebook_runs_headless(tmp_path):
    """The notebook form of the quick start, executed by Debian's jupyter-nbconvert (the
    driver installs it; skipped when it or the IPython kernel is not installed)."""
    import shutil
    nbconvert = shutil.which("jupyter-nbconvert")
    if not nbconvert:
        pytest.skip("jupyter-nbconvert not installed (Debian jupyter-nbconvert, python3-ipykernel)")
    pytest.importorskip("ipykernel")
    nb = tmp_path / "quickstart.ipynb"
    shutil.copy(EXAMPLES / "quickstart.ipynb", nb)  # the executed copy goes to tmp_path
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the inline backend
    env["VOX_SHARED_MESHES"] = str(SHARED_MESHES)
    # the kernel runs in tmp_path: a relative PYTHONPATH (PYTHONPATH=build/python, as
    # docs/python.md runs these tests) must not lose the module there
    env["PYTHONPATH"] = os.pathsep.join(str(pathlib.Path(p).resolve())
                                        for p in env.get("PYTHONPATH", "").split(os.pathsep) if p)
    r = subprocess.run([nbconvert, "--to", "notebook", "--execute", "--output", "executed.ipynb",
                        str(nb)], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import json
    cells = json.loads((tmp_path / "executed.ipynb").read_text())["cells"]
    outputs = [o for c in cells if c["cell_type"] == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 2  # the figures, inline


def test_docs_python_md_snippets_run():
    """Every ```python block of docs/python.md runs as written, from the checkout's root (where
    its ../shared/meshes path points), and the short session's claims hold."""
    import re
    text = (SOURCE_DIR / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) >= 2
    if "../shared/meshes" in blocks[0] and not (SHARED_MESHES / "bunny.obj").exists():
        blocks = blocks[1:]
    cwd = os.getcwd()
    os.chdir(SOURCE_DIR)
    try:
        for code in blocks:
            ns = {}
            exec(compile(code, "docs/python.md", "exec"), ns)
    finally:
        os.chdir(cwd)
    import libvox
    import numpy as np
    vis, scene = ns["vis"], ns["scene"]
    b = scene.labels[tuple(vis["blocker"][vis["state"] == libvox.OCCLUDED_SURFACE].T)]
    assert b.size > 0 and (b == libvox.SURFACE).all()
    assert ns["img"].ndim == 3 and ns["img"].dtype == np.uint8
