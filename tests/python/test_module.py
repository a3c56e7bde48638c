# SPDX-License-Identifier: GPL-3.0-or-later
"""The module's own contract: zero-copy read-only views, the grid layout, scenes from arrays,
volumes, errors as Python exceptions with the CLI's message, help texts."""

import numpy as np
import pytest

import libvox
from conftest import SHARED_MESHES, SOURCE_DIR, cli_error

MESHES = SOURCE_DIR / "meshes"


@pytest.fixture(scope="module")
def spheres():
    return libvox.voxelize("paper:two-spheres", res=30)


def test_grid_views_share_the_scene_memory(spheres):
    labels, ids, pts = spheres.labels, spheres.ids, spheres.points
    assert labels.shape == spheres.dims and ids.shape == spheres.dims
    assert labels.dtype == np.uint8 and ids.dtype == np.uint16 and pts.dtype == np.int32
    assert not labels.flags.writeable and not ids.flags.writeable and not pts.flags.writeable
    assert labels.flags.f_contiguous  # x fastest, as the library stores it
    # views, not copies: the same buffer on every access
    assert np.shares_memory(labels, spheres.labels) and np.shares_memory(pts, spheres.points)
    assert labels.base is not None and pts.base is not None
    with pytest.raises(ValueError):
        labels[0, 0, 0] = 1


def test_points_are_the_surface_voxels_in_linear_order(spheres):
    labels, pts = spheres.labels, spheres.points
    # oracle: the surface voxels of the label grid, sorted by linear index i + nx (j + ny k)
    ijk = np.argwhere(labels == libvox.SURFACE)
    nx, ny, _ = spheres.dims
    ijk = ijk[np.argsort(ijk[:, 0] + nx * (ijk[:, 1] + ny * ijk[:, 2]))]
    np.testing.assert_array_equal(pts, ijk)
    np.testing.assert_array_equal(spheres.point_objects, spheres.ids[tuple(pts.T)])
    assert spheres.inside_count == int((labels == libvox.INSIDE).sum())
    assert [o["voxels"] for o in spheres.objects] == [int((spheres.ids == o["id"]).sum())
                                                      for o in spheres.objects]
    world = np.asarray(spheres.origin) + spheres.voxel_size * pts
    np.testing.assert_array_equal(spheres.world_points, world)
    assert libvox.surface_points(spheres) is not None
    np.testing.assert_array_equal(libvox.surface_points(spheres), pts)


def test_visible_arrays_in_point_order(spheres):
    v = libvox.visible(spheres, ortho=(0, 0, -1))
    n = len(spheres.points)
    for key, shape in [("state", (n,)), ("steps", (n,)), ("blocker", (n, 3)), ("normals", (n, 3)),
                       ("object", (n,)), ("world", (n, 3)), ("points", (n, 3))]:
        assert v[key].shape == shape, key
    back = v["state"] == libvox.BACK_FACING
    assert (v["blocker"][back] == -1).all() and (v["steps"][back] == 0).all()
    occluded = (v["state"] == libvox.OCCLUDED_INSIDE) | (v["state"] == libvox.OCCLUDED_SURFACE)
    assert occluded.any() and (v["blocker"][occluded] >= 0).all()
    # a blocker is an object voxel, labelled inside for OCCLUDED_INSIDE
    b = v["blocker"][v["state"] == libvox.OCCLUDED_INSIDE]
    assert (spheres.labels[tuple(b.T)] == libvox.INSIDE).all()
    # normals given as an array reproduce the estimator's decision
    w = libvox.visible(spheres, ortho=(0, 0, -1), normals=libvox.normals(spheres, "true"))
    np.testing.assert_array_equal(w["state"], v["state"])
    np.testing.assert_array_equal(w["blocker"], v["blocker"])
    # the exact reference through the class equals visible(reference=...)
    ref = libvox.ExactReference(spheres, "mesh")
    e = libvox.visible(spheres, ortho=(0, 0, -1), reference="mesh")["exact"]
    np.testing.assert_array_equal(ref.visible(ortho=(0, 0, -1)), e)
    d = ref.depth(ortho=(0, 0, -1))
    assert d["depth"].shape == d["object"].shape and (d["object"] > 0).any()
    assert np.isinf(d["depth"][d["object"] == 0]).all()


def test_scene_from_ids_and_volumes(tmp_path, spheres):
    ids = np.zeros((8, 7, 6), dtype=np.uint16)
    ids[2:6, 2:5, 1:5] = 1
    s = libvox.from_ids(ids, origin=(1, 2, 3), voxel_size=0.5)
    assert s.dims == (8, 7, 6) and s.origin == (1.0, 2.0, 3.0) and s.voxel_size == 0.5
    np.testing.assert_array_equal(s.ids, ids)
    # border6 of a 4x3x4 box: every voxel but the 2x1x2 core
    assert len(s.points) == 4 * 3 * 4 - 2 * 1 * 2 and s.inside_count == 4
    for ext in [".vol", ".nrrd", ".vti", ".raw", ".binvox"]:
        path = tmp_path / ("b" + ext)
        libvox.write_volume(path, ids, origin=(1, 2, 3), voxel_size=0.5)
        back = libvox.read_volume(path)
        if ext == ".binvox":  # cubic grid
            np.testing.assert_array_equal(back["ids"][:8, :7, :6], ids)
        else:
            np.testing.assert_array_equal(back["ids"], ids)
    # classes round trip through .vti (labels='class' writes them too)
    path = tmp_path / "c.vti"
    spheres.write(path)
    back = libvox.read_volume(path)
    np.testing.assert_array_equal(back["classes"], spheres.labels)
    np.testing.assert_array_equal(back["ids"], spheres.ids)
    np.testing.assert_allclose(back["origin"], spheres.origin)


def test_errors_carry_the_cli_message(tmp_path):
    missing = str(tmp_path / "missing.off")
    with pytest.raises(OSError) as e:
        libvox.voxelize(missing)
    assert str(e.value) == cli_error("check", missing)
    bad = tmp_path / "bad.vol"
    bad.write_bytes(b"X: 4\nY: 4\nZ: 4\nVoxel-Size: 1\n.\n\x01\x02")
    with pytest.raises(OSError) as e:
        libvox.read_volume(bad)
    assert str(e.value) == cli_error("check", bad)
    with pytest.raises(ValueError) as e:
        libvox.voxelize("paper:two-spheres", res=20).__class__  # fine
        libvox.visible(libvox.voxelize("paper:two-spheres", res=20), ortho="0,0,-1", rays="7")
    assert str(e.value) == cli_error("visible", "paper:two-spheres", "--res", "20", "--ortho",
                                     "0,0,-1", "--rays", "7")
    with pytest.raises(ValueError) as e:
        libvox.visible(libvox.voxelize("paper:two-spheres", res=20), ortho="0,0", criterion="strict")
    assert str(e.value) == cli_error("visible", "paper:two-spheres", "--res", "20", "--ortho", "0,0")
    with pytest.raises(ValueError, match="a camera is required"):
        libvox.visible(libvox.voxelize("paper:two-spheres", res=20))
    with pytest.raises(ValueError):
        libvox.voxelize("paper:two-spheres", res=20, components="some")
    with pytest.raises(ValueError, match="mesh: F must be"):
        libvox.voxelize((np.zeros((3, 3)), np.zeros((1, 2), dtype=int)))
    with pytest.raises(ValueError, match="out of range"):
        libvox.voxelize((np.eye(3), np.array([[0, 1, 3]])))


@pytest.mark.skipif(not SHARED_MESHES.is_dir(), reason="../shared/meshes absent")
def test_mesh_policy_errors_as_the_cli(tmp_path):
    open_mesh = SHARED_MESHES / "bad_open_cube_no_bottom.obj"
    with pytest.raises(ValueError) as e:
        libvox.voxelize(open_mesh, res=16)
    assert str(e.value) == cli_error("check", open_mesh, "--res", "16")
    # the same mesh as arrays is refused by the same policy, and allowed on request
    V, F = libvox.load_mesh(open_mesh, allow_open=True)
    with pytest.raises(ValueError, match="open"):
        libvox.voxelize((V, F), res=16)
    s = libvox.voxelize((V, F), res=16, allow_open=True)
    assert any("open" in n for n in s.notes)


def test_reference_mesh_of_a_volume_is_refused_as_the_cli(tmp_path, spheres):
    vol = tmp_path / "s.vol"
    spheres.write(vol)
    scene = libvox.voxelize(vol)
    assert libvox.compare(scene, ortho="0,0,-1")["reference"] == "cubes"  # the default
    with pytest.raises(ValueError) as e:
        libvox.compare(scene, ortho="0,0,-1", reference="mesh")
    assert str(e.value) == cli_error("compare", vol, "--ortho", "0,0,-1", "--reference", "mesh")
    for spec in ("true", "true:phong"):  # the normals that need the source solids too
        with pytest.raises(ValueError) as e:
            libvox.visible(scene, ortho="0,0,-1", normals=spec)
        assert str(e.value) == cli_error("visible", vol, "--ortho", "0,0,-1", "--normals", spec)
        with pytest.raises(ValueError) as e:
            libvox.normals(scene, spec)
        assert str(e.value) == cli_error("visible", vol, "--ortho", "0,0,-1", "--normals", spec)


def test_help_reads_like_the_cli():
    doc = libvox.visible.__doc__
    for word in ["ortho=", "persp=", "criterion=", "halfspace", "rays=", "mixed", "normals=",
                 "auto", "tw[:r=R", "threads=", "reference=", "state", "blocker", "steps"]:
        assert word in doc, word
    for f in [libvox.voxelize, libvox.compare, libvox.render, libvox.check, libvox.normals,
              libvox.read_volume, libvox.write_volume, libvox.ExactReference]:
        assert f.__doc__ and len(f.__doc__) > 80, f
    assert "paper:two-spheres" in libvox.voxelize.__doc__
    assert libvox.__version__


def test_threads_give_the_same_answers(spheres):
    """threads= and calls from several Python threads at once (the GIL is released, each
    scene's calls are serialized by its lock) give the sequential answers."""
    import threading
    one = libvox.visible(spheres, ortho=(0.3, 0.2, -1), threads=1)
    other = libvox.voxelize("paper:two-cuboids", res=24)
    want = [libvox.visible(s, ortho=(0.3, 0.2, -1))["state"] for s in (spheres, other)] * 3
    got = [None] * len(want)

    def work(n):
        got[n] = libvox.visible((spheres, other)[n % 2], ortho=(0.3, 0.2, -1))["state"]

    threads = [threading.Thread(target=work, args=(n,)) for n in range(len(want))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    np.testing.assert_array_equal(one["state"], want[0])
    for w, g in zip(want, got):
        np.testing.assert_array_equal(w, g)


# Every option value the CLI checks (CLI11 validators, experiments/cli/common.cpp) is refused by
# the module with the CLI's message: (module call, the failing `vox` command).
SPHERES = ("paper:two-spheres", "--res", "20")
OPTION_CASES = [
    (dict(f="voxelize", scene="paper:two-sphere"), ("check", "paper:two-sphere")),
    (dict(f="voxelize", scene="paper:two-cuboids", voxel_size=1e-6),
     ("check", "paper:two-cuboids", "--voxel-size", "1e-06")),
    (dict(f="voxelize", res=-3), ("check", "paper:two-spheres", "--res", "-3")),
    (dict(f="voxelize", res=40000), ("check", "paper:two-spheres", "--res", "40000")),
    (dict(f="voxelize", voxel_size=-1), ("check", "paper:two-spheres", "--voxel-size", "-1")),
    (dict(f="voxelize", border=7), ("check", "paper:two-spheres", "--border", "7")),
    (dict(f="voxelize", storage="x"), ("check", "paper:two-spheres", "--storage", "x")),
    (dict(f="voxelize", components="x"), ("check", "paper:two-spheres", "--components", "x")),
    (dict(f="visible", ortho=(0, 0, -1, 0, 0, -1)),
     ("visible", *SPHERES, "--ortho", "0,0,-1,0,0,-1")),
    (dict(f="visible", ortho="0,0,-1", threads=-1),
     ("visible", *SPHERES, "--ortho", "0,0,-1", "--threads", "-1")),
    (dict(f="visible", ortho="0,0,-1", reference="foo"),
     ("visible", *SPHERES, "--ortho", "0,0,-1", "--reference", "foo")),
    (dict(f="compare", ortho="0,0,-1", tau_image=-1),
     ("compare", *SPHERES, "--ortho", "0,0,-1", "--tau-image", "-1")),
    (dict(f="compare", ortho="0,0,-1", sheet_band=-0.5),
     ("compare", *SPHERES, "--ortho", "0,0,-1", "--sheet-band", "-0.5")),
    (dict(f="compare", ortho="0,0,-1", pixels_per_voxel=100),
     ("compare", *SPHERES, "--ortho", "0,0,-1", "--pixels-per-voxel", "100")),
    (dict(f="render", ortho="0,0,-1", size=3), ("render", *SPHERES, "--ortho", "0,0,-1",
                                                 "--size", "3", "-o", "{tmp}/x.png")),
    (dict(f="render", ortho="0,0,-1", size=100, pixels_per_voxel=2),
     ("render", *SPHERES, "--ortho", "0,0,-1", "--size", "100", "--pixels-per-voxel", "2", "-o",
      "{tmp}/x.png")),
    (dict(f="render", ortho="0,0,-1", image="foo"), ("render", *SPHERES, "--ortho", "0,0,-1",
                                                      "--image", "foo", "-o", "{tmp}/x.png")),
    (dict(f="render", ortho="0,0,-1", splat=0), ("render", *SPHERES, "--ortho", "0,0,-1",
                                                  "--splat", "0", "-o", "{tmp}/x.png")),
    (dict(f="check", examples=-1), ("check", *SPHERES, "--examples", "-1")),
    (dict(f="write", path="{tmp}/x.foo"), ("convert", *SPHERES, "{tmp}/x.foo")),
    (dict(f="write", path="{tmp}/x"), ("convert", *SPHERES, "{tmp}/x")),
    (dict(f="write", path="{tmp}/x.binvox", compress=True),
     ("convert", *SPHERES, "{tmp}/x.binvox", "--compress")),
    (dict(f="write", path="{tmp}/x.binvox", labels="class"),
     ("convert", *SPHERES, "{tmp}/x.binvox", "--labels", "class")),
    (dict(f="write", path="{tmp}/x.vol", labels="ids"),
     ("convert", *SPHERES, "{tmp}/x.vol", "--labels", "ids")),
    (dict(f="write", path="{tmp}/x.vol", format="xyz"),
     ("convert", *SPHERES, "{tmp}/x.vol", "--format", "xyz")),
]


@pytest.mark.parametrize("call,command", OPTION_CASES, ids=lambda c: str(c)[:60])
def test_option_values_are_refused_as_the_cli(tmp_path, call, command):
    kw = {k: (v.format(tmp=tmp_path) if isinstance(v, str) else v) for k, v in call.items()}
    f = kw.pop("f")
    with pytest.raises(ValueError) as e:
        if f == "voxelize":
            scene = kw.pop("scene", "paper:two-spheres")
            libvox.voxelize(scene, **{**({} if "voxel_size" in kw else {"res": 20}), **kw})
        else:
            scene = libvox.voxelize("paper:two-spheres", res=20)
            if f == "write":
                scene.write(kw.pop("path"), **kw)
            else:
                getattr(libvox, f)(scene, **kw)
    assert str(e.value) == cli_error(*[a.format(tmp=tmp_path) for a in command])


def test_unwritable_outputs_are_refused_before_work_as_the_cli(tmp_path):
    """An output folder that does not exist, or a path that is a folder: OSError with the CLI's
    message, and nothing written (write_volume and Scene.write check before writing)."""
    scene = libvox.voxelize("paper:two-spheres", res=20)
    ids = np.ones((2, 2, 2), dtype=np.uint16)
    for path in [tmp_path / "no" / "x.vol", tmp_path]:
        for write in (lambda p: scene.write(p, format="vol"),
                      lambda p: libvox.write_volume(p, ids, format="vol")):
            with pytest.raises(OSError) as e:
                write(path)
            assert str(e.value) == cli_error("convert", *SPHERES, path, "--format", "vol")
    with pytest.raises(ValueError) as e:
        libvox.write_volume(tmp_path / "x.raw", ids, compress=True)
    assert "--compress: .raw has no compressed form" in str(e.value)
    assert list(tmp_path.iterdir()) == []


def test_scene_arguments_are_typed_and_views_keep_the_scene_alive():
    """help() names libvox.Scene; a wrong argument is a TypeError; the arrays visible() and
    surface_points() return are views on the scene that outlive the caller's reference."""
    for f in (libvox.visible, libvox.surface_points, libvox.compare, libvox.render, libvox.check):
        assert f.__doc__.splitlines()[0].startswith(f.__name__ + "(scene: libvox.Scene"), f
    with pytest.raises(TypeError, match="libvox.Scene"):
        libvox.visible("paper:two-spheres", ortho=(0, 0, -1))
    scene = libvox.voxelize("paper:two-cuboids", res=16)
    want = np.array(scene.points)
    vis = libvox.visible(scene, ortho=(0, 0, -1))
    pts = libvox.surface_points(scene)
    assert np.shares_memory(vis["points"], scene.points) and np.shares_memory(pts, scene.points)
    assert np.shares_memory(vis["object"], scene.point_objects)
    del scene
    import gc
    gc.collect()
    libvox.voxelize("paper:two-spheres", res=24)  # reuse freed memory if the scene had died
    np.testing.assert_array_equal(vis["points"], want)
    np.testing.assert_array_equal(pts, want)
