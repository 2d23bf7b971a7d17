"""warpslice.batch on Dask distributed: a LocalCluster of two worker processes gives exactly the
frames of a serial in-process run; a worker killed mid-sweep loses nothing; an interrupted sweep
resumes where it stopped; a task whose scene is bad fails with its message while the rest complete."""

import hashlib
import json
import os
import pathlib
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")
zarr = pytest.importorskip("zarr")

import warpslice as ws  # noqa: E402
from warpslice import batch  # noqa: E402
from cli_support import CLI  # noqa: E402

SCENE = {
    "mesh": {"demo_phantom": {}},
    "source": {"demo_phantom": {"spacing_mm": 0.5}},
    "model": {"type": "condensed-linear"},
    "probe": {"preset": "linear-38", "depth_mm": 50, "spacing_mm": 0.35},
    "trajectory": {"fps": 10, "keys": [
        {"t": 0, "centre": [30, 35, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
        {"t": 1, "centre": [30, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
        {"t": 2, "centre": [30, 55, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
    "display": {"dynamic_range_db": 50},
}
AXES = {"speckle": [{"label": "seed1", "patch": {"source": {"demo_phantom": {"seed": 1}}}},
                    {"label": "seed2", "patch": {"source": {"demo_phantom": {"seed": 2}}}}]}


def write_sweep(folder: pathlib.Path, axes=AXES, frames_per_task=2) -> pathlib.Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scene.json").write_text(json.dumps(SCENE))
    path = folder / "sweep.json"
    path.write_text(json.dumps({"scene": "scene.json", "axes": axes, "frames_per_task": frames_per_task,
                                "output": "dataset"}))
    return path


def checksums(manifest: dict) -> dict:
    keys = [(f["combination"], f["frame"]) for f in manifest["frames"]]
    assert len(keys) == len(set(keys)), "a frame recorded twice"
    return {(f["combination"], f["frame"]): f["sha256"] for f in manifest["frames"]}


def stored_checksums(output: pathlib.Path) -> dict:
    """The frames as the dataset holds them, read back from Zarr."""
    root = zarr.open_group(str(output / "frames.zarr"), mode="r")
    out = {}
    for combination, group in root.groups():
        for k in range(group["grey"].shape[0]):
            out[(combination, k)] = hashlib.sha256(np.ascontiguousarray(group["grey"][k]).tobytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    path = write_sweep(tmp_path_factory.mktemp("serial"))
    manifest = batch.run_serial(path)
    assert not manifest["failed"]
    return manifest


@pytest.fixture(scope="module")
def cluster():
    import dask

    with dask.config.set({"distributed.nanny.pre-spawn-environ": batch.WORKER_ENVIRON}), distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c, distributed.Client(c) as client:
        yield client


def test_the_sweep_expands_into_combinations_and_tasks(tmp_path, serial):
    sweep = batch.Sweep.read(write_sweep(tmp_path))
    combinations = sweep.combinations()
    assert [c["params"] for c in combinations] == [{"speckle": "seed1"}, {"speckle": "seed2"}]
    assert combinations[1]["scene"]["source"]["demo_phantom"] == {"spacing_mm": 0.5, "seed": 2}
    frames = len(ws.scene_frame_times(SCENE))
    assert frames == 21
    assert len(sweep.tasks()) == 2 * 11  # 21 frames, 2 at a time
    assert serial["summary"]["frames"] == 2 * frames
    # Different seeds, different speckle: the combinations are not one image twice.
    sums = checksums(serial)
    assert sums[("c0000", 5)] != sums[("c0001", 5)]
    with pytest.raises(batch.SweepError, match="unknown key 'axis'"):
        batch.Sweep({"scene": SCENE, "axis": {}}, tmp_path)
    with pytest.raises(batch.SweepError, match="axes.speckle must be a non-empty list"):
        batch.Sweep({"scene": SCENE, "axes": {"speckle": []}}, tmp_path)
    assert batch.merge_patch({"a": {"b": 1, "c": 2}}, {"a": {"b": None, "d": 3}}) == {"a": {"c": 2, "d": 3}}


def test_a_scenes_key_hashes_the_contents_of_the_files_it_names(tmp_path, serial):
    tissues, series = tmp_path / "tissues.json", tmp_path / "series"
    tissues.write_text("{}")
    series.mkdir()
    (series / "slice1.dcm").write_bytes(b"one")
    scene = {"mesh": "missing.vtu", "tissues": "tissues.json", "source": {"ct": "series"}, "model": {"type": "none"}}
    inputs = batch.scene_inputs(scene, tmp_path)
    assert set(inputs) == {"tissues.json", "series"}  # neither a missing file nor a plain string
    assert inputs["tissues.json"] == hashlib.sha256(b"{}").hexdigest()
    key = batch.scene_key(scene, tmp_path)
    stat = tissues.stat()
    os.utime(tissues, ns=(stat.st_atime_ns, stat.st_mtime_ns + 5_000_000_000))  # touched, the same bytes
    assert batch.scene_key(scene, tmp_path) == key
    tissues.write_text('{"labels": {}}')
    assert batch.scene_key(scene, tmp_path) != key
    tissues.write_text("{}")
    assert batch.scene_key(scene, tmp_path) == key
    (series / "slice1.dcm").write_bytes(b"two")  # a file inside a folder input, rewritten at once
    assert batch.scene_key(scene, tmp_path) != key
    key = batch.scene_key(scene, tmp_path)
    (series / "sub").mkdir()
    (series / "sub" / "notes.txt").write_text("not read by the DICOM reader")
    (tmp_path / "mesh").mkdir()  # a folder that happens to be named as the value of "reach"
    assert batch.scene_key(scene, tmp_path) == key
    assert batch.scene_inputs({**scene, "reach": "mesh"}, tmp_path) == batch.scene_inputs(scene, tmp_path)
    # A MetaImage header's data file is an input too: rewriting only the .raw is a new scene.
    ws.write_volume(tmp_path / "ct.mhd", ws.Volume(np.zeros((2, 2, 2), np.uint8)))
    assert (tmp_path / "ct.raw").exists()
    mhd_scene = {**scene, "source": {"ct": "ct.mhd"}}
    mhd_key = batch.scene_key(mhd_scene, tmp_path)
    ws.write_volume(tmp_path / "ct.mhd", ws.Volume(np.ones((2, 2, 2), np.uint8)))
    assert batch.scene_key(mhd_scene, tmp_path) != mhd_key
    # Digests kept in the output's cache are used (a resumed sweep does not read its inputs again);
    # a file modified in the last seconds is never cached.
    old = tmp_path / "old.json"
    old.write_text("{}")
    os.utime(old, ns=(time.time_ns() - 10**10, time.time_ns() - 10**10))
    assert batch.file_digest(old) == hashlib.sha256(b"{}").hexdigest()
    batch.save_digest_cache(tmp_path / "digests.json")
    cache = json.loads((tmp_path / "digests.json").read_text())
    assert [e["stat"][0] for e in cache if e["stat"][0] == str(old.resolve())]
    assert not [e for e in cache if e["stat"][0] == str((tmp_path / "ct.raw").resolve())]  # just written
    for e in cache:
        e["sha256"] = "f" * 64
    (tmp_path / "digests.json").write_text(json.dumps(cache))
    batch._file_digests.clear()
    batch.load_digest_cache(tmp_path / "digests.json")
    assert batch.file_digest(old) == "f" * 64
    batch._file_digests.clear()
    batch._used_digests.clear()
    # The manifest names each combination's key and inputs (the demo phantom has no files).
    tasks = batch.Sweep.read(serial["sweep"]).tasks()
    assert [(c["id"], c["key"], c["inputs"]) for c in serial["combinations"]] == [
        ("c0000", tasks[0]["key"], {}), ("c0001", tasks[-1]["key"], {})]


def test_two_worker_processes_give_the_serial_frames(tmp_path, serial, cluster):
    path = write_sweep(tmp_path)
    manifest = batch.run(path, client=cluster, quiet=True)
    assert manifest["summary"]["workers"] == 2 and not manifest["failed"]
    assert checksums(manifest) == checksums(serial)
    assert stored_checksums(tmp_path / "dataset") == checksums(serial)
    # Both workers took part, each loading each combination at most once.
    records = [json.loads(p.read_text()) for p in (tmp_path / "dataset" / "tasks").glob("*.json")]
    assert len({r["worker"] for r in records}) == 2
    loads = [(r["worker"], r["combination"]) for r in records if r["loaded_scene"]]
    assert len(loads) == len(set(loads)) and len(loads) <= 4
    poses = zarr.open_group(str(tmp_path / "dataset" / "frames.zarr"), mode="r")["c0000"]["poses"][:]
    assert np.array_equal(poses[10, :3], [30, 45, 86]) and np.isfinite(poses).all()


def test_a_worker_killed_mid_sweep_loses_nothing(tmp_path, serial, cluster):
    path = write_sweep(tmp_path, frames_per_task=1)
    tasks = tmp_path / "dataset" / "tasks"
    killed = []

    def kill_one_worker_once_tasks_are_done():
        deadline = time.time() + 120
        while time.time() < deadline and len(list(tasks.glob("*.json"))) < 3:
            time.sleep(0.02)
        pids = cluster.run(os.getpid)
        pid = sorted(pids.values())[0]
        os.kill(pid, signal.SIGKILL)
        killed.append((pid, len(list(tasks.glob("*.json")))))

    killer = threading.Thread(target=kill_one_worker_once_tasks_are_done)
    killer.start()
    manifest = batch.run(path, client=cluster, quiet=True)
    killer.join()
    assert killed, "no worker was killed"
    pid, done_at_kill = killed[0]
    assert done_at_kill < 42, "the sweep was over before the kill"
    # Tasks finished after the kill, by the other worker or the nanny's new one, not the dead one.
    after = [json.loads(p.read_text()) for p in tasks.glob("*.json")]
    assert sum(r["worker"] != pid for r in after) >= 42 - done_at_kill
    done = len(list(tasks.glob("*.json")))
    assert done == 42, f"{done} task records"
    assert not manifest["failed"]
    assert checksums(manifest) == checksums(serial)
    assert stored_checksums(tmp_path / "dataset") == checksums(serial)
    # The nanny started a new worker in the killed one's place.
    deadline = time.time() + 60
    while len(cluster.scheduler_info()["workers"]) < 2 and time.time() < deadline:
        time.sleep(0.1)


def test_an_interrupted_sweep_resumes_and_skips_what_was_done(tmp_path, serial, cluster):
    path = write_sweep(tmp_path)
    sweep = batch.Sweep.read(path)
    first = sweep.tasks()[:7]
    batch.prepare_arrays(sweep.output, first)
    for task in first:  # the part an interrupted run finished
        batch.run_task(task, str(sweep.output))
    manifest = batch.run(path, client=cluster, quiet=True)
    assert manifest["summary"]["skipped"] == 7
    assert checksums(manifest) == checksums(serial)
    again = batch.run(path, client=cluster, quiet=True)
    assert again["summary"]["skipped"] == again["summary"]["tasks"] == 22
    # The sweep edited between runs (3 frames a task): the old records do not match the new tasks'
    # frames, so nothing is skipped and every frame is rendered again.
    spec = json.loads(path.read_text())
    spec["frames_per_task"] = 3
    path.write_text(json.dumps(spec))
    edited = batch.run(path, client=cluster, quiet=True)
    assert edited["summary"]["skipped"] == 0 and edited["summary"]["tasks"] == 2 * 7
    assert checksums(edited) == checksums(serial)


def test_a_bad_scene_fails_its_tasks_with_its_message_and_the_rest_complete(tmp_path, serial, cluster):
    axes = {"speckle": AXES["speckle"],
            "mesh": [{"label": "phantom", "patch": {}},
                     {"label": "missing", "patch": {"mesh": "missing.vtu", "model": {"type": "none"}}}]}
    manifest = batch.run(write_sweep(tmp_path, axes=axes), client=cluster, quiet=True)
    failed = manifest["failed"]
    assert {f["params"]["mesh"] for f in failed} == {"missing"}
    assert all("missing.vtu" in f["error"] for f in failed), failed
    good = {c["id"] for c in manifest["combinations"] if c["params"]["mesh"] == "phantom"}
    assert {(f["combination"]) for f in manifest["frames"]} == good
    assert manifest["summary"]["frames"] == 2 * 21


def test_the_cli_runs_a_sweep_and_refuses_a_bad_one(tmp_path, serial):
    path = write_sweep(tmp_path)
    run = subprocess.run([CLI, "batch", str(path), "--serial", "--quiet", "--out", str(tmp_path / "elsewhere")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    manifest = json.loads((tmp_path / "elsewhere" / "manifest.json").read_text())
    assert checksums(manifest) == checksums(serial)
    (tmp_path / "bad.json").write_text('{"scene": "scene.json", "axes": {"seed": "1"}}')
    run = subprocess.run([CLI, "batch", str(tmp_path / "bad.json")], capture_output=True, text=True)
    assert run.returncode == 1
    assert "warpslice: error:" in run.stderr and "axes.seed must be a non-empty list" in run.stderr
