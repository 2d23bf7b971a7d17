"""`warpslice batch` as a user types it: on a LocalCluster, against a `dask scheduler` and two `dask
worker` processes this test starts on 127.0.0.1 (one of them SIGKILLed mid-sweep), through
`python3 -m warpslice.batch`, and with --serial, whose frames every other run must give, SHA-256
for SHA-256. A re-run skips every task; a failed sweep says why on stderr even with --quiet.

The commands run from PATH (ctest puts the build's warpslice first) in their own processes: what
reaches the workers is what the command sends, not what this test's interpreter could import."""

import hashlib
import json
import os
import re
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

zarr = pytest.importorskip("zarr")
distributed = pytest.importorskip("distributed")

SCENE = {
    "mesh": {"demo_phantom": {}},
    "source": {"demo_phantom": {"spacing_mm": 0.5}},
    "model": {"type": "condensed-linear"},
    "probe": {"preset": "linear-38", "depth_mm": 50, "spacing_mm": 0.25},
    "trajectory": {"fps": 20, "keys": [
        {"t": 0, "centre": [30, 35, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
        {"t": 1, "centre": [30, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
        {"t": 2, "centre": [30, 55, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
    "display": {"dynamic_range_db": 50},
}
SEEDS = {"speckle": [{"label": f"seed{s}", "patch": {"source": {"demo_phantom": {"seed": s}}}} for s in (1, 2)]}
FRAMES = 2 * 41  # two seeds, 2 s at 20 frames/s
TIMEOUT_S = 300


def run(*words: str, check: bool = True) -> subprocess.CompletedProcess:
    done = subprocess.run(list(words), capture_output=True, text=True, timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
    if check:
        assert done.returncode == 0, f"{' '.join(words)} exited {done.returncode}:\n{done.stdout}{done.stderr}"
    return done


def write_sweep(folder: pathlib.Path, axes=SEEDS, frames_per_task: int = 1) -> pathlib.Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scene.json").write_text(json.dumps(SCENE))
    path = folder / "sweep.json"
    path.write_text(json.dumps({"scene": "scene.json", "axes": axes, "frames_per_task": frames_per_task,
                                "output": "dataset"}))
    return path


def manifest_of(dataset: pathlib.Path) -> dict:
    return json.loads((dataset / "manifest.json").read_text())


def frame_hashes(dataset: pathlib.Path) -> dict:
    """Every frame's SHA-256, as the manifest records it and, checked against that, as Zarr holds it."""
    manifest = manifest_of(dataset)
    recorded = {(f["combination"], f["frame"]): f["sha256"] for f in manifest["frames"]}
    assert len(recorded) == len(manifest["frames"]), "a frame recorded twice"
    root = zarr.open_group(str(dataset / "frames.zarr"), mode="r")
    stored = {(name, k): hashlib.sha256(np.ascontiguousarray(group["grey"][k]).tobytes()).hexdigest()
              for name, group in root.groups() for k in range(group["grey"].shape[0])}
    assert stored == recorded
    return recorded


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> pathlib.Path:
    return write_sweep(tmp_path_factory.mktemp("sweep"))


@pytest.fixture(scope="module")
def serial(sweep) -> dict:
    run("warpslice", "batch", str(sweep), "--serial", "--quiet", "--out", str(sweep.parent / "serial"))
    hashes = frame_hashes(sweep.parent / "serial")
    assert len(hashes) == FRAMES and len(set(hashes.values())) == FRAMES  # every frame its own image
    return hashes


def test_warpslice_batch_on_a_local_cluster_gives_the_serial_frames_and_a_rerun_skips_every_task(sweep, serial):
    out = sweep.parent / "local"
    first = run("warpslice", "batch", str(sweep), "--out", str(out))
    assert "82 tasks skipped" not in first.stderr and "0 failed" in first.stderr, first.stderr
    assert "frames/s" in first.stderr and "on 2 workers" in first.stderr, first.stderr
    assert frame_hashes(out) == serial
    records = [json.loads(p.read_text()) for p in (out / "tasks").glob("*.json")]
    assert len(records) == FRAMES and len({r["worker"] for r in records}) == 2  # both workers rendered
    again = run("warpslice", "batch", str(sweep), "--out", str(out))
    summary = manifest_of(out)["summary"]
    assert summary["skipped"] == summary["tasks"] == FRAMES and summary["rendered_frames"] == 0
    assert f"{FRAMES} tasks skipped, 0 failed" in again.stderr, again.stderr
    assert frame_hashes(out) == serial


def test_python_m_warpslice_batch_runs_the_same_sweep(sweep, serial):
    out = sweep.parent / "python_m"
    env = {**os.environ, "PYTHONPATH": os.environ["DASK_WORKER_PYTHONPATH"]}
    done = subprocess.run([sys.executable, "-m", "warpslice.batch", str(sweep), "--workers", "1", "--quiet", "--out",
                           str(out)], capture_output=True, text=True, timeout=TIMEOUT_S, env=env)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # --quiet, and nothing failed
    assert frame_hashes(out) == serial


class Processes:
    """Processes this test started, each in its own session, all stopped at the end whatever happens."""

    def __init__(self):
        self.started: list[subprocess.Popen] = []

    def start(self, words: list[str], log: pathlib.Path, env: dict) -> subprocess.Popen:
        process = subprocess.Popen(words, stdout=open(log, "w"), stderr=subprocess.STDOUT, env=env,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        self.started.append(process)
        return process

    def stop_all(self):
        for p in self.started:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        deadline = time.time() + 20
        for p in self.started:
            try:
                p.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        for p in self.started:  # the nannies' worker processes too, were any left
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def wait_for(condition, what: str, seconds: float = 120, logs=()):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}\n" + "\n".join(p.read_text() for p in logs if p.exists()))


def test_a_scheduler_and_two_workers_survive_a_worker_killed_mid_sweep(sweep, serial, tmp_path):
    processes = Processes()
    scheduler_file = tmp_path / "scheduler.json"
    logs = [tmp_path / "scheduler.log", tmp_path / "worker0.log", tmp_path / "worker1.log"]
    # The workers' environment as docs/python.md gives it: the package on PYTHONPATH, one thread.
    env = {**os.environ, "PYTHONPATH": os.environ["DASK_WORKER_PYTHONPATH"],
           "DASK_DISTRIBUTED__NANNY__PRE_SPAWN_ENVIRON": "{'OMP_NUM_THREADS': 1, 'OPENBLAS_NUM_THREADS': 1, "
                                                         "'MALLOC_TRIM_THRESHOLD_': 134217728, "
                                                         "'MALLOC_MMAP_THRESHOLD_': 33554432}"}
    try:
        # Port 0: the scheduler takes a free port and writes its address into the scheduler file.
        scheduler = processes.start(["dask", "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                     "--scheduler-file", str(scheduler_file)], logs[0], env)
        wait_for(lambda: scheduler_file.exists() and "address" in scheduler_file.read_text(), "the scheduler file",
                 logs=logs)
        address = json.loads(scheduler_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:"), address
        for k in (0, 1):
            processes.start(["dask", "worker", address, "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"],
                            logs[1 + k], env)
        with distributed.Client(address, timeout=60) as client:
            wait_for(lambda: len(client.scheduler_info()["workers"]) == 2, "two workers", logs=logs)

        out = sweep.parent / "scheduled"
        tasks = out / "tasks"
        command = subprocess.Popen(["warpslice", "batch", str(sweep), "--scheduler", address, "--out", str(out)],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                   stdin=subprocess.DEVNULL)
        processes.started.append(command)
        # Once a few tasks are done, SIGKILL the worker process that rendered the first of them (the
        # nanny's child; the nanny starts a new one).
        wait_for(lambda: len(list(tasks.glob("*.json"))) >= 4 or command.poll() is not None, "the first tasks",
                 logs=logs)
        victim = json.loads(sorted(tasks.glob("*.json"))[0].read_text())["worker"]
        os.kill(victim, signal.SIGKILL)
        time.sleep(0.1)  # a record the victim was renaming as it died is in place by now
        done_at_kill = {p.name for p in tasks.glob("*.json")}
        stdout, stderr = command.communicate(timeout=TIMEOUT_S)
        assert command.returncode == 0, stderr
        assert len(done_at_kill) < FRAMES, "the sweep was over before the kill"
        assert "0 failed" in stderr and f"{FRAMES} frames of 2 combinations" in stderr, stderr
        sys.stderr.write(stderr)  # the closing note quotes it
        after = {p.name: json.loads(p.read_text()) for p in tasks.glob("*.json")}
        assert len(after) == FRAMES
        # Every task finished after the kill was rendered by a live worker, not the dead one.
        assert all(r["worker"] != victim for name, r in after.items() if name not in done_at_kill)
        assert frame_hashes(out) == serial
        assert scheduler.poll() is None  # the scheduler lived through it
        with distributed.Client(address, timeout=60) as client:  # and the nanny replaced the dead worker
            wait_for(lambda: len(client.scheduler_info()["workers"]) == 2, "the nanny's new worker", logs=logs)
            assert victim not in client.run(os.getpid).values()
    finally:
        processes.stop_all()
    assert all(p.poll() is not None for p in processes.started)


def test_a_failed_sweep_says_why_on_stderr_even_when_quiet(tmp_path):
    axes = {"mesh": [{"label": "missing", "patch": {"mesh": "missing.vtu", "model": {"type": "none"}}}]}
    path = write_sweep(tmp_path, axes=axes, frames_per_task=20)  # 41 frames: 3 tasks
    for extra in (["--serial"], ["--workers", "1"]):
        done = run("warpslice", "batch", str(path), "--quiet", *extra, check=False)
        assert done.returncode == 1
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1, done.stderr
        assert re.fullmatch(r"warpslice: error: 3 of 3 tasks failed; the first, c0000_f00000 \(mesh=missing\): "
                            r".*missing\.vtu.*", lines[0]), lines[0]
