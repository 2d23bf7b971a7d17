#!/usr/bin/env python3
"""The numbers of docs/python.md's batch section, on this machine:

- sweep throughput (frames per second) on a LocalCluster of 1 and of 2 worker processes, warm
  (each worker has loaded the scenes: a first run into a scratch dataset);
- a task's overhead against an in-process loop over the same frames (ScenePlayer.render, then
  the same Zarr writes), for frames of about 5 ms;
- the same sweep with the scheduler and the workers as separate processes (`dask scheduler`,
  `dask worker`) talking TCP on localhost;
- Python threads slicing in parallel (the GIL released), against one thread.

    PYTHONPATH=build/release/python python3 scripts/batch_throughput.py [--json]
"""

import os

# One OpenMP thread here too, as in Dask's workers: the in-process loop is timed on equal terms.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse  # noqa: E402
import json  # noqa: E402
import pathlib  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402

import dask  # noqa: E402
import distributed  # noqa: E402

import warpslice as ws  # noqa: E402
from warpslice import batch  # noqa: E402

# Frames of about 5 ms each on one thread: a linear probe of 0.12 mm pixels pressing the phantom
# (condensed linear FEM), its beam sampled 5 times across the elevation.
SCENE = {
    "mesh": {"demo_phantom": {}},
    "source": {"demo_phantom": {"spacing_mm": 0.5}},
    "model": {"type": "condensed-linear"},
    "probe": {"preset": "linear-38", "depth_mm": 60, "spacing_mm": 0.12},
    "ultrasound": {"beam": {"focus_depth_mm": 30, "focal_width_mm": 1.5, "samples": 5}},
    "trajectory": {"fps": 50, "keys": [{"t": 0, "centre": [30, 30, 90], "axis": [0, 0, -1], "lateral": [1, 0, 0]},
                                       {"t": 4, "centre": [30, 60, 88], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
}


def sweep_file(folder: pathlib.Path, frames_per_task: int) -> pathlib.Path:
    spec = {"scene": SCENE, "axes": {"speckle": [{"label": f"seed{s}", "patch": {"source": {"demo_phantom": {"seed": s}}}}
                                                 for s in (1, 2, 3, 4)]},
            "frames_per_task": frames_per_task, "output": "dataset"}
    path = folder / "sweep.json"
    path.write_text(json.dumps(spec))
    return path


def timed_run(path: pathlib.Path, client) -> float:
    sweep = batch.Sweep.read(path)
    shutil.rmtree(sweep.output, ignore_errors=True)
    start = time.perf_counter()
    manifest = batch.run(sweep, client=client, quiet=True)
    assert not manifest["failed"], manifest["failed"]
    return time.perf_counter() - start, manifest["summary"]["frames"]


def in_process_loop(path: pathlib.Path) -> tuple[float, int]:
    """The tasks' frames rendered and written by one process with its players already loaded."""
    sweep = batch.Sweep.read(path)
    tasks = sweep.tasks()
    for task in tasks:
        batch._player(task)  # load first, as the warm workers have
    shutil.rmtree(sweep.output, ignore_errors=True)
    batch.prepare_arrays(sweep.output, tasks)
    start = time.perf_counter()
    for task in tasks:
        batch.run_task(task, str(sweep.output))
    return time.perf_counter() - start, sum(t["frames"][1] - t["frames"][0] for t in tasks)


def thread_scaling() -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        demo = pathlib.Path(tmp)
        cli = os.environ.get("WARPSLICE_CLI") or __import__("warpslice.__main__").__main__.cli_path()
        subprocess.run([cli, "demo", "--out", str(demo), "--coarse"], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        mesh = ws.read_mesh(demo / "tilt30_indent05mm_mesh.vtu")
        volume = ws.read_volume(demo / "reference_volume.mha")
        plane = ws.read_plane(demo / "tilt30_indent05mm_plane.json")
    nodes = mesh.rest_nodes + mesh.point_data("displacement")
    frames = 400

    def work(slicer, count):
        for _ in range(count):
            slicer.slice(plane, nodes, threads=1)

    result = {}
    for threads in (1, 2):
        slicers = [ws.Slicer(mesh, volume) for _ in range(threads)]
        work(slicers[0], 10)
        pool = [threading.Thread(target=work, args=(s, frames // threads)) for s in slicers]
        start = time.perf_counter()
        for t in pool:
            t.start()
        for t in pool:
            t.join()
        result[f"{threads}_threads_frames_per_second"] = frames / (time.perf_counter() - start)
    result["speedup"] = result["2_threads_frames_per_second"] / result["1_threads_frames_per_second"]
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = pathlib.Path(tmp)
        path = sweep_file(folder, frames_per_task=20)
        for workers in (1, 2):
            with dask.config.set({"distributed.nanny.pre-spawn-environ": batch.WORKER_ENVIRON}), distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster, distributed.Client(cluster) as client:
                timed_run(path, client)  # warm: every worker loads the scenes it gets
                seconds, frames = min(timed_run(path, client) for _ in range(3))
                results[f"{workers}_workers"] = {"seconds": seconds, "frames": frames,
                                                 "frames_per_second": frames / seconds}
        results["scaling_2_over_1"] = (results["2_workers"]["frames_per_second"] /
                                       results["1_workers"]["frames_per_second"])
        loop_seconds, frames = min(in_process_loop(path) for _ in range(3))
        results["in_process"] = {"seconds": loop_seconds, "frames": frames,
                                 "ms_per_frame": 1e3 * loop_seconds / frames}
        results["task_overhead_1_worker"] = results["1_workers"]["seconds"] / loop_seconds - 1.0
        # Scheduler and workers as separate processes over TCP on localhost.
        port = 8787 + os.getpid() % 1000
        address = f"tcp://127.0.0.1:{port}"
        scheduler = subprocess.Popen(["dask", "scheduler", "--port", str(port), "--no-dashboard"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        environ = dict(os.environ, DASK_DISTRIBUTED__NANNY__PRE_SPAWN_ENVIRON=repr(batch.REMOTE_WORKER_ENVIRON))
        workers = [subprocess.Popen(["dask", "worker", address, "--nthreads", "1", "--no-dashboard"], env=environ,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for _ in range(2)]
        try:
            with distributed.Client(address, timeout=60) as client:
                client.wait_for_workers(2, timeout=60)
                timed_run(path, client)
                seconds, frames = min(timed_run(path, client) for _ in range(3))
                results["tcp_2_workers"] = {"seconds": seconds, "frames": frames,
                                            "frames_per_second": frames / seconds}
        finally:
            for p in workers + [scheduler]:
                p.terminate()
            for p in workers + [scheduler]:
                p.wait(timeout=30)
    results["python_threads"] = thread_scaling()
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for key, value in results.items():
            print(f"{key}: {value}")


if __name__ == "__main__":
    sys.exit(main())
