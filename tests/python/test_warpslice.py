"""The warpslice Python module against the CLI: the same inputs give the same numbers, bit for bit;
numpy arrays come in and out as documented (views where promised, checked by address); bad input
raises the library's message."""

import gc
import json
import os
import pathlib
import subprocess
import sys
import threading
import weakref

import numpy as np
import pytest

import warpslice as ws
from cli_support import cli, read_mha_raw

SETUP = {
    "materials": [{"name": "gel", "E": 15.0, "nu": 0.45}],
    "fixed": {"z_max": 0.0},
    "probe": {"centre": [30, 45, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0], "half_length": 19,
              "half_width": 5, "depth": 6},
}
PLANE = {"origin": [1.0, 45.2, 89.0], "u": [1.0, 0.0, 0.0], "v": [0.0, 0.0, -1.0], "spacing": [0.3, 0.3],
         "size": [190, 290]}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    """A mixed mesh of a 60 x 90 x 90 mm box, pressed 6 mm by the CLI, and a random speckle volume
    over it written from numpy."""
    d = tmp_path_factory.mktemp("scene")
    cli("mesh", "--box", "60", "90", "90", "--cells", "6", "9", "9", "--elements", "mixed", "--out", str(d / "rest.vtu"))
    (d / "setup.json").write_text(json.dumps(SETUP))
    cli("deform", "--mesh", str(d / "rest.vtu"), "--setup", str(d / "setup.json"), "--model", "corotational",
        "--out", str(d / "deformed.vtu"))
    rng = np.random.default_rng(5)
    voxels = rng.integers(0, 256, size=(92, 92, 62), dtype=np.uint8)  # (k, j, i)
    ws.write_volume(d / "speckle.mha", ws.Volume(voxels, spacing=(1.0, 1.0, 1.0), origin=(-1.0, -1.0, -1.0)))
    (d / "plane.json").write_text(json.dumps(PLANE))
    return d


def test_meshes_read_as_the_cli_wrote_them_and_write_back_unchanged(scene, tmp_path):
    mesh = ws.read_mesh(scene / "rest.vtu")
    assert mesh.is_mixed
    assert mesh.description.startswith("mixed elements (")
    assert set(mesh.element_types) == {"linear tet", "hexahedron", "wedge", "pyramid"}
    assert mesh.rest_nodes.shape == (mesh.num_nodes, 3)
    assert not mesh.rest_nodes.flags.writeable and not mesh.rest_nodes.flags.owndata
    info = json.loads(cli("info", str(scene / "rest.vtu")))
    assert info["nodes"] == mesh.num_nodes and info["elements"] == mesh.num_elements
    u = np.linspace(-1.0, 1.0, 3 * mesh.num_nodes).reshape(-1, 3) / 3.0
    for name in ("copy.vtu", "copy.vtk", "copy.msh"):
        ws.write_mesh(tmp_path / name, mesh, displacement=u)
        back = ws.read_mesh(tmp_path / name)
        assert np.array_equal(back.rest_nodes, mesh.rest_nodes), name
        assert np.array_equal(back.connectivity, mesh.connectivity), name
        assert back.element_types == mesh.element_types, name
        assert np.array_equal(back.point_data("displacement"), u), name


def test_volumes_borrow_c_ordered_arrays_copy_others_and_go_out_as_views(tmp_path):
    rng = np.random.default_rng(1)
    for dtype in (np.uint8, np.int16, np.uint16, np.float32):
        voxels = (rng.random((5, 6, 7)) * 100).astype(dtype)
        direction = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        volume = ws.Volume(voxels, spacing=(0.5, 0.25, 2.0), origin=(1.0, 2.0, 3.0), direction=direction)
        assert volume.size == [7, 6, 5]
        view = volume.array
        assert view.dtype == dtype and np.array_equal(view, voxels)
        # A C-ordered array is borrowed: the volume's voxels are its memory; the view shows them.
        assert volume.borrows and voxels.__array_interface__["data"][0] == volume.buffer_address
        assert view.__array_interface__["data"][0] == volume.buffer_address
        assert not view.flags.writeable
        # Another layout (Fortran order, a strided view) or copy=True is copied, C-ordered.
        for other in (np.asfortranarray(voxels), voxels[:, :, ::-1]):
            copied = ws.Volume(other)
            assert not copied.borrows and other.__array_interface__["data"][0] != copied.buffer_address
            assert np.array_equal(copied.array, other) and copied.array.flags.c_contiguous
        forced = ws.Volume(voxels, copy=True)
        assert not forced.borrows and forced.buffer_address != volume.buffer_address
        ws.write_volume(tmp_path / "v.mha", volume)
        back = ws.read_volume(tmp_path / "v.mha")
        assert np.array_equal(back.array, voxels) and not back.borrows
        assert np.array_equal(back.spacing, volume.spacing) and np.array_equal(back.origin, volume.origin)
        assert np.array_equal(back.direction, direction)
    # A borrowed array lives as long as its volume, and no longer; what is written to it is what
    # the volume holds.
    arr = np.zeros((4, 4, 4), dtype=np.float32)
    volume = ws.Volume(arr)
    alive = weakref.ref(arr)
    arr[1, 2, 3] = 5.0
    assert volume.array[1, 2, 3] == 5.0
    del arr
    gc.collect()
    assert alive() is not None and volume.array[1, 2, 3] == 5.0
    del volume
    gc.collect()
    assert alive() is None
    # Memory that lives with its array is borrowed (bytes, an unpickled array: numpy's equivalent
    # dtype); a view of a buffer the volume cannot tell is owned is copied unless copy=False.
    data = bytes(range(64))
    assert ws.Volume(np.frombuffer(data, np.uint8).reshape(4, 4, 4)).borrows
    import pickle
    unpickled = pickle.loads(pickle.dumps(np.ones((2, 3, 4), np.float32)))
    assert ws.Volume(unpickled).borrows
    view = np.frombuffer(memoryview(bytearray(64)), np.uint8).reshape(4, 4, 4)
    assert not ws.Volume(view).borrows and ws.Volume(view, copy=False).borrows
    with pytest.raises(ws.InputError, match="in the machine's byte order"):
        ws.Volume(np.ones((2, 2, 2), dtype=">f4" if sys.byteorder == "little" else "<f4"))
    # A view holds its volume: the volume is the view's base, so it lives as long as the view.
    volume = ws.Volume(np.arange(8, dtype=np.uint8).reshape(2, 2, 2))
    view = volume.array
    assert view.base is volume
    del volume
    assert isinstance(view.base, ws.Volume) and list(view.ravel()) == list(range(8))


def test_a_slice_is_the_cli_slice_bit_for_bit(scene, tmp_path):
    cli("slice", "--mesh", str(scene / "deformed.vtu"), "--volume", str(scene / "speckle.mha"), "--plane",
        str(scene / "plane.json"), "--out", str(tmp_path / "frame.mha"), "--element-ids", str(tmp_path / "ids.mha"))
    mesh = ws.read_mesh(scene / "deformed.vtu")
    deformed = mesh.rest_nodes + mesh.point_data("displacement")
    slicer = ws.Slicer(mesh, ws.read_volume(scene / "speckle.mha"))
    result = slicer.slice(ws.read_plane(scene / "plane.json"), deformed, element_ids=True, rest_points=True)
    width, height = PLANE["size"]
    assert result.image.shape == (height, width) and result.image.dtype == np.float32
    expected = ws.read_volume(tmp_path / "frame.mha").array.reshape(height, width)
    assert np.array_equal(result.image, expected)
    ids = read_mha_raw(tmp_path / "ids.mha", np.int32).reshape(height, width)
    assert np.array_equal(result.element_ids, ids)
    assert result.stats["pixels_inside"] == int((ids >= 0).sum()) > 0
    assert result.stats["unresolved_pixels"] == 0
    inside = ids >= 0
    assert np.isfinite(result.rest_points[inside]).all() and np.isnan(result.rest_points[~inside]).all()
    # The same voxels borrowed from a numpy array slice the same.
    stored = ws.read_volume(scene / "speckle.mha")
    borrowed = ws.Volume(np.array(stored.array), stored.spacing, stored.origin, stored.direction)
    assert borrowed.borrows
    again = ws.Slicer(mesh, borrowed).slice(ws.read_plane(scene / "plane.json"), deformed)
    assert np.array_equal(again.image, expected)
    # The rest mesh (no deformed nodes given) is the identity: rest points are the pixel centres.
    plane = ws.read_plane(scene / "plane.json")
    rest = slicer.slice(plane, rest_points=True)
    j, i = np.nonzero(np.isfinite(rest.rest_points[..., 0]))
    centres = plane.origin + np.outer(i * plane.spacing[0], plane.u) + np.outer(j * plane.spacing[1], plane.v)
    assert np.abs(rest.rest_points[j, i] - centres).max() < 1e-9


def test_a_model_is_the_cli_deform_bit_for_bit(scene):
    rest = ws.read_mesh(scene / "rest.vtu")
    for setup in (SETUP, scene / "setup.json", str(scene / "setup.json")):
        model = ws.Model("corotational", rest, setup)
        report = model.solve()
        assert report["converged"], report
        expected = ws.read_mesh(scene / "deformed.vtu").point_data("displacement")
        assert np.array_equal(model.displacements, expected)
        assert model.displacements.min() == pytest.approx(-6.0)
        assert np.array_equal(model.deformed_nodes(), rest.rest_nodes + expected)
    assert ws.models == ["linear", "corotational", "mass-spring"]


def test_bad_input_raises_the_librarys_message(scene, tmp_path):
    with pytest.raises(ws.IoError, match="missing.vtu: cannot open"):
        ws.read_mesh(tmp_path / "missing.vtu")
    (tmp_path / "bad.json").write_text('{"origin": [0,0,0], "u": [2,0,0], "v": [0,1,0], "spacing": [1,1], "size": [4,4]}')
    with pytest.raises(ws.InputError, match="bad.json: u and v must be unit vectors"):
        ws.read_plane(tmp_path / "bad.json")
    with pytest.raises(ws.InputError, match="ImagePlane: u and v must be unit vectors"):
        ws.ImagePlane([0, 0, 0], [2, 0, 0], [0, 1, 0], [1, 1], [4, 4])
    with pytest.raises(ws.InputError, match="dtype float64 are not supported"):
        ws.Volume(np.zeros((2, 2, 2)))
    mesh = ws.read_mesh(scene / "rest.vtu")
    slicer = ws.Slicer(mesh, ws.read_volume(scene / "speckle.mha"))
    with pytest.raises(ws.InputError, match="expected an \\(n, 3\\) array"):
        slicer.slice(ws.read_plane(scene / "plane.json"), np.zeros((3, 3)))
    with pytest.raises(ws.InputError, match="interpolation \"bicubic\""):
        slicer.slice(ws.read_plane(scene / "plane.json"), interpolation="bicubic")
    with pytest.raises(ws.InputError, match="linear, corotational or mass-spring"):
        ws.Model("fem", mesh, SETUP)
    with pytest.raises(ws.InputError, match="setup"):
        ws.Model("linear", mesh, {"materials": []})
    assert issubclass(ws.InputError, ValueError) and issubclass(ws.IoError, OSError)


def test_threads_slice_in_parallel_and_get_the_serial_frames(scene):
    mesh = ws.read_mesh(scene / "deformed.vtu")
    volume = ws.read_volume(scene / "speckle.mha")
    deformed = mesh.rest_nodes + mesh.point_data("displacement")
    plane = ws.read_plane(scene / "plane.json")
    serial = ws.Slicer(mesh, volume).slice(plane, deformed, threads=1).image
    results = [None] * 4

    def work(k, slicer):
        results[k] = slicer.slice(plane, deformed, threads=1).image

    shared = ws.Slicer(mesh, volume)  # calls on one slicer take turns
    threads = [threading.Thread(target=work, args=(k, ws.Slicer(mesh, volume) if k % 2 else shared)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for image in results:
        assert np.array_equal(image, serial)


def test_python_m_warpslice_runs_the_cli(scene):
    env = dict(os.environ)
    run = subprocess.run([sys.executable, "-m", "warpslice", "info", str(scene / "rest.vtu")], capture_output=True,
                         text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["kind"] == "mesh"
    env.pop("WARPSLICE_CLI", None)  # the build tree's own path, written by CMake
    run = subprocess.run([sys.executable, "-m", "warpslice", "info", str(scene / "rest.vtu")], capture_output=True,
                         text=True, env=env)
    assert run.returncode == 0, run.stderr
    # docs/python.md's `python3 -m warpslice slice --mesh ...`: the CLI's own image, byte for byte.
    words = ["slice", "--mesh", str(scene / "deformed.vtu"), "--volume", str(scene / "speckle.mha"), "--plane",
             str(scene / "plane.json")]
    run = subprocess.run([sys.executable, "-m", "warpslice", *words, "--out", str(scene / "via_python_m.mha")],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    cli(*words, "--out", str(scene / "via_cli.mha"))
    assert (scene / "via_python_m.mha").read_bytes() == (scene / "via_cli.mha").read_bytes()


def test_a_scene_player_renders_the_frames_warpslice_run_writes(tmp_path):
    scene = {
        "mesh": {"demo_phantom": {}},
        "source": {"demo_phantom": {"spacing_mm": 0.5}},
        "model": {"type": "condensed-linear"},
        "probe": {"preset": "convex-60", "depth_mm": 50, "spacing_mm": 0.4},
        "trajectory": {"fps": 3, "keys": [{"t": 0, "centre": [30, 40, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
                                          {"t": 1, "centre": [30, 50, 85], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
        "output": {"folder": "frames", "png": False, "mha": "sequence.mha"},
    }
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    cli("run", str(tmp_path / "scene.json"))
    player = ws.ScenePlayer(tmp_path / "scene.json")
    assert player.num_frames == len(ws.scene_frame_times(scene)) == 4
    frames = [player.render(k) for k in range(player.num_frames)]
    height, width = frames[0]["grey"].shape
    sequence = read_mha_raw(tmp_path / "frames" / "sequence.mha", np.uint8).reshape(-1, height, width)
    assert len(sequence) == 4
    for k, frame in enumerate(frames):
        assert np.array_equal(frame["grey"], sequence[k]), f"frame {k}"
    assert frames[3]["contact_nodes"] > 0 and frames[3]["pose"]["centre"] == [30, 50, 85]
    # The same scene as a dict, its relative paths from `folder`; a frame past the end is refused.
    assert np.array_equal(ws.ScenePlayer(scene, folder=tmp_path).render(2)["grey"], sequence[2])
    with pytest.raises(ws.InputError, match="frame 4 does not exist: the trajectory has 4 frames"):
        player.render(4)


def test_run_scene_writes_warpslice_runs_files_byte_for_byte(tmp_path):
    scene = {
        "mesh": {"demo_phantom": {}},
        "source": {"demo_phantom": {"spacing_mm": 0.5}},
        "model": {"type": "condensed-linear"},
        "probe": {"preset": "linear-38", "depth_mm": 40},
        "trajectory": {"fps": 4, "keys": [{"t": 0, "centre": [30, 40, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
                                          {"t": 1, "centre": [30, 50, 87], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
        "output": {"folder": "cli", "png": True, "exr": True, "element_ids": True, "mha": "sequence.mha",
                   "contact_sheet": "sheet.png"},
    }
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    cli("run", str(tmp_path / "scene.json"))
    summary = ws.run_scene(scene, folder=tmp_path, out=tmp_path / "python")
    assert summary["frames"] == 5 and summary["most_contact_nodes"] > 0 and summary["slice_seconds"] > 0
    written = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert written == sorted(p.name for p in (tmp_path / "python").iterdir())
    assert {"sequence.mha", "sheet.png", "frame_0004.png", "frame_0004.exr", "frame_0004_ids.mha"} <= set(written)
    for name in written:
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "python" / name).read_bytes(), name
    assert ws.run_scene(tmp_path / "scene.json", out=tmp_path / "two", frames=2)["frames"] == 2
    assert len(list((tmp_path / "two").glob("frame_*.png"))) == 2
    with pytest.raises(ws.InputError, match="an mr source makes no ultrasound"):
        ws.run_scene({**scene, "source": {"mr": "t1.mha"}}, folder=tmp_path)


def test_a_probe_slice_is_the_cli_probe_slice_bit_for_bit(scene, tmp_path):
    probe_json = {"preset": "convex-60", "centre": [30, 45, 84], "axis": [0, 0, -1], "lateral": [1, 0, 0],
                  "depth_mm": 60, "spacing_mm": 0.4}
    (tmp_path / "probe.json").write_text(json.dumps(probe_json))
    cli("slice", "--mesh", str(scene / "deformed.vtu"), "--volume", str(scene / "speckle.mha"), "--probe",
        str(tmp_path / "probe.json"), "--out", str(tmp_path / "frame.mha"), "--element-ids", str(tmp_path / "ids.mha"))
    mesh = ws.read_mesh(scene / "deformed.vtu")
    probe = ws.read_probe(tmp_path / "probe.json")
    result = ws.Slicer(mesh, ws.read_volume(scene / "speckle.mha")).slice(
        probe, mesh.rest_nodes + mesh.point_data("displacement"), element_ids=True)
    height, width = result.image.shape
    assert np.array_equal(result.image, ws.read_volume(tmp_path / "frame.mha").array.reshape(height, width))
    assert np.array_equal(result.element_ids, read_mha_raw(tmp_path / "ids.mha", np.int32).reshape(height, width))
    fov = probe.field_of_view()
    assert fov.shape == (height, width) and 0 < fov.mean() < 1  # a fan, not the whole rectangle
    assert (result.element_ids[~fov] == -3).all() and (result.element_ids[fov] != -3).all()
    assert ws.Probe(probe_json).to_json() == probe.to_json()


def test_several_planes_of_one_deformed_state_are_each_planes_own_slice(scene):
    mesh = ws.read_mesh(scene / "deformed.vtu")
    slicer = ws.Slicer(mesh, [ws.read_volume(scene / "speckle.mha"), ws.read_volume(scene / "speckle.mha")])
    deformed = mesh.rest_nodes + mesh.point_data("displacement")
    axial = ws.read_plane(scene / "plane.json")
    sagittal = ws.ImagePlane([30.0, 1.0, 89.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [0.3, 0.3], [290, 290])
    results = slicer.slice_planes([axial, sagittal], deformed, element_ids=True, interpolation="nearest")
    assert len(results) == 2
    for plane, result in zip((axial, sagittal), results):
        alone = slicer.slice(plane, deformed, element_ids=True, interpolation="nearest")
        assert np.array_equal(result.image, alone.image) and np.array_equal(result.element_ids, alone.element_ids)
        # Two volumes through one mapping: the second image is the first's, bit for bit (same volume).
        assert len(result.further_images) == 1 and np.array_equal(result.further_images[0], result.image)


def test_the_typed_stubs_name_everything_the_module_has():
    """Editors complete from _warpslice.pyi: every public name and member of the module is in it, and
    it names nothing the module lacks."""
    import ast
    import inspect

    module = ws._warpslice
    stubs = ast.parse((pathlib.Path(module.__file__).parent / "_warpslice.pyi").read_text())
    stubbed = {}
    for node in stubs.body:
        if isinstance(node, ast.ClassDef):
            stubbed[node.name] = {n.name if not isinstance(n, ast.AnnAssign) else n.target.id
                                  for n in node.body if isinstance(n, (ast.FunctionDef, ast.AnnAssign))}
        elif isinstance(node, ast.FunctionDef):
            stubbed[node.name] = None
        elif isinstance(node, ast.AnnAssign):
            stubbed[node.target.id] = None
    helpers = {"Pose", "PathLike", "Vector3"}  # the stubs' own type aliases
    public = {name for name in dir(module) if not name.startswith("_")}
    assert public == set(stubbed) - helpers
    for name, members in stubbed.items():
        if members is None or name in helpers or issubclass(getattr(module, name), Exception):
            continue
        cls = getattr(module, name)
        have = {m for m, _ in inspect.getmembers(cls) if not m.startswith("_")}
        assert have == members - {"__init__"}, name
