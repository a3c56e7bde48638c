# SPDX-License-Identifier: GPL-3.0-or-later
"""The CLI and the module on the same scenes: identical points, normals, states, blockers,
steps, exact flags, metrics, topology reports and images. The CLI's outputs are read back with
the independent readers of conftest.py (ASCII PLY, json, PNG through matplotlib)."""

import numpy as np
import pytest

import libvox
from conftest import SOURCE_DIR, plain, read_json, read_ply_ascii, run_cli

MESHES = SOURCE_DIR / "meshes"

# (CLI scene arguments, voxelize() keywords)
SCENES = {
    "two-spheres": (["paper:two-spheres", "--res", "40"], dict(res=40)),
    "two-cuboids": (["paper:two-cuboids", "--res", "30"], dict(res=30)),
    "icosphere": ([MESHES / "icosphere_s3.off", "--res", "32"], dict(res=32)),
    "ellipsoid": ([MESHES / "ellipsoid.ply", "--res", "28"], dict(res=28)),
    "box26-dense": ([MESHES / "box_rotated.off", "--res", "24", "--border", "26", "--storage", "dense"],
                    dict(res=24, border=26, storage="dense")),
}

# (CLI view arguments, visible() keywords)
VIEWS = [
    (["--ortho", "0,0,-1"], dict(ortho="0,0,-1")),
    (["--ortho", "0.3,-0.5,-0.8", "--criterion", "strict", "--rays", "6"],
     dict(ortho=(0.3, -0.5, -0.8), criterion="strict", rays="6")),
    (["--persp", "0.5,0.5,3", "--criterion", "tangent", "--rays", "mixed", "--normals", "tw:r=2"],
     dict(persp="0.5,0.5,3", criterion="tangent", rays="mixed", normals="tw:r=2")),
    (["--ortho", "1,1,1", "--criterion", "skip:2", "--rays", "6s", "--normals", "zh"],
     dict(ortho=[1, 1, 1], criterion="skip:2", rays="6s", normals="zh")),
    (["--persp", "2,-1,1.5,0.4,0.5,0.5,0,0,1,30", "--rays", "mixed-6s", "--normals", "pca:r=3"],
     dict(persp="2,-1,1.5,0.4,0.5,0.5,0,0,1,30", rays="mixed-6s", normals="pca:r=3")),
]


def cli_check(tmp_path, *args):
    """`vox check ARGS --json FILE`: the topology report as JSON."""
    out = tmp_path / "check.json"
    run_cli("check", *args, "--json", out, "-q")
    return read_json(out)


@pytest.fixture(scope="module")
def scenes():
    cache = {}

    def get(name):
        if name not in cache:
            cli, kw = SCENES[name]
            cache[name] = libvox.voxelize(str(cli[0]), **kw)
        return cache[name]

    return get


def assert_points_equal(mod, ply, exact=True):
    np.testing.assert_array_equal(mod["points"], ply["points"])
    np.testing.assert_array_equal(mod["world"], ply["world"])
    np.testing.assert_array_equal(mod["normals"].astype(np.float32), ply["normals"])
    np.testing.assert_array_equal(mod["object"], ply["object"])
    np.testing.assert_array_equal(mod["state"], ply["state"])
    np.testing.assert_array_equal(mod["blocker"], ply["blocker"])
    np.testing.assert_array_equal(mod["steps"], ply["steps"])
    if exact:
        np.testing.assert_array_equal(mod["exact"], ply["exact"])
    for k, v in mod["comments"].items():
        assert ply["comments"][k] == v, k


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("view", range(len(VIEWS)))
def test_visible_same_as_cli(scene, view, scenes, tmp_path):
    cli_scene, _ = SCENES[scene]
    cli_view, kw = VIEWS[view]
    out = tmp_path / "v.ply"
    run_cli("visible", *cli_scene, *cli_view, "--reference", "mesh", "--ascii", "-q", "-o", out)
    ply = read_ply_ascii(out)
    mod = libvox.visible(scenes(scene), reference="mesh", **kw)
    assert len(mod["state"]) > 0 and (mod["state"] == libvox.VISIBLE).any()
    assert_points_equal(mod, ply)


def test_visible_of_a_volume_same_as_cli(tmp_path):
    vol = tmp_path / "cyl.vol"
    run_cli("voxelize", MESHES / "cylinder.obj", "--res", "24", "-q", "-o", vol)
    out = tmp_path / "v.ply"
    run_cli("visible", vol, "--ortho", "0.2,0.1,-1", "--reference", "cubes", "--ascii", "-q", "-o", out)
    scene = libvox.voxelize(vol)
    assert scene.storage == "dense" and not scene.has_geometry
    mod = libvox.visible(scene, ortho="0.2,0.1,-1", reference="cubes")
    assert mod["comments"]["normals"] == "tw:r=2,win=cube,w=one"  # auto without geometry
    assert_points_equal(mod, read_ply_ascii(out))


def test_mesh_arrays_same_as_mesh_file(tmp_path):
    path = MESHES / "icosphere_s3.off"
    V, F = libvox.load_mesh(path)
    assert V.shape[1] == 3 and F.shape[1] == 3 and F.max() < len(V)
    from_arrays = libvox.voxelize((V, F), res=32)
    out = tmp_path / "v.ply"
    run_cli("visible", path, "--res", "32", "--ortho", "0,-1,-0.5", "--ascii", "-q", "-o", out)
    mod = libvox.visible(from_arrays, ortho="0,-1,-0.5")
    ply = read_ply_ascii(out)
    del mod["comments"]["scene"]  # the arrays have no file name
    assert_points_equal(mod, ply, exact=False)


NORMALS = ["auto", "true", "true:phong", "zh", "tw", "tw:r=3,win=ball,w=gauss", "tw:r=1,w=inv", "tw:w=hat",
           "pca", "pca:r=3", "cd", "cd:r=3"]


@pytest.mark.parametrize("scene", ["two-cuboids", "icosphere"])
@pytest.mark.parametrize("spec", NORMALS)
def test_normals_same_as_cli(spec, scene, scenes, tmp_path):
    cli_scene, _ = SCENES[scene]
    out = tmp_path / "v.ply"
    run_cli("visible", *cli_scene, "--ortho", "0,0,-1", "--normals", spec, "--ascii", "-q", "-o", out)
    ply = read_ply_ascii(out)
    n = libvox.normals(scenes(scene), spec)
    assert n.shape == (len(ply["points"]), 3) and n.dtype == np.float64
    np.testing.assert_array_equal(n.astype(np.float32), ply["normals"])
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-12)
    assert ply["comments"]["normals"] == (libvox.normal_spec(spec) if spec != "auto" else "true")


COMPARE = [
    ("two-spheres", ["--ortho", "0,0,-1"], dict(ortho="0,0,-1")),
    ("two-spheres", ["--persp", "0.5,0.5,3", "--criterion", "strict", "--normals", "tw"],
     dict(persp="0.5,0.5,3", criterion="strict", normals="tw")),
    ("two-cuboids", ["--ortho", "0.4,-0.3,-1", "--reference", "cubes", "--tau-image", "0.5",
                     "--pixels-per-voxel", "2"],
     dict(ortho="0.4,-0.3,-1", reference="cubes", tau_image=0.5, pixels_per_voxel=2.0)),
    ("icosphere", ["--ortho", "1,0,0", "--rays", "6", "--tau-depth", "1", "--tau-cross", "0.5",
                   "--min-inside", "0.5", "--sheet-band", "1.2"],
     dict(ortho="1,0,0", rays="6", tau_depth=1.0, tau_cross=0.5, min_inside=0.5, sheet_band=1.2)),
]


@pytest.mark.parametrize("case", range(len(COMPARE)))
def test_compare_same_as_cli(case, scenes, tmp_path):
    scene, cli_view, kw = COMPARE[case]
    out = tmp_path / "m.json"
    run_cli("compare", *SCENES[scene][0], *cli_view, "--json", out, "-q")
    cli = read_json(out)
    mod = libvox.compare(scenes(scene), **kw)
    assert plain(mod) == cli
    assert mod["metrics"]["visible"] > 0


@pytest.mark.parametrize("scene", sorted(SCENES))
def test_check_same_as_cli(scene, scenes, tmp_path):
    assert plain(libvox.check(scenes(scene), examples=3)) == cli_check(
        tmp_path, *SCENES[scene][0], "--examples", "3")


RENDER = [
    (["--image", "points"], dict(image="points")),
    (["--image", "exact", "--size", "200"], dict(image="exact", size=200)),
    (["--image", "panel", "--pixels-per-voxel", "2", "--crop", "5,5,20,20,3"],
     dict(image="panel", pixels_per_voxel=2.0, crop=[5, 5, 20, 20, 3])),
    (["--image", "overlay", "--splat", "2", "--size", "300"],
     dict(image="overlay", splat=2, size=300)),
]


@pytest.mark.parametrize("case", range(len(RENDER)))
def test_render_same_as_cli(case, scenes, tmp_path):
    mpimg = pytest.importorskip("matplotlib.image")
    out = tmp_path / "r.png"
    cli, kw = RENDER[case]
    run_cli("render", *SCENES["two-spheres"][0], "--ortho", "0.2,0.3,-1", *cli, "-q", "-o", out)
    png = mpimg.imread(out)
    png = np.round(png[..., :3] * 255).astype(np.uint8) if png.dtype != np.uint8 else png[..., :3]
    img = libvox.render(scenes("two-spheres"), ortho="0.2,0.3,-1", **kw)
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    np.testing.assert_array_equal(img, png)


def test_volume_formats_same_as_cli(scenes, tmp_path):
    """Volumes written by the module read by the CLI (and back): the same scene everywhere."""
    scene = scenes("two-cuboids")
    ref = cli_check(tmp_path, *SCENES["two-cuboids"][0])
    for ext in [".vol", ".binvox", ".nrrd", ".vti", ".raw"]:
        path = tmp_path / ("s" + ext)
        scene.write(path)
        got = cli_check(tmp_path, path)
        assert got["dims"] == ref["dims"] or ext == ".binvox"  # binvox pads to a cube
        assert [o["voxels"] for o in got["objects"]] == [o["voxels"] for o in ref["objects"]], ext
        vol = libvox.read_volume(path)
        assert vol["format"] == ext[1:]
        ids = vol["ids"]
        if ext != ".binvox":
            np.testing.assert_array_equal(ids, scene.ids)
        assert sorted(np.unique(ids)) == [0, 1, 2]
        # the module reads what the CLI wrote
        cli_out = tmp_path / ("c" + ext)
        run_cli("convert", *SCENES["two-cuboids"][0][:1], cli_out, "--res", "30", "-q")
        np.testing.assert_array_equal(libvox.read_volume(cli_out)["ids"], ids)
