"""Batch generation of simulated frames on Dask distributed.

A sweep file expands a base scene (a `warpslice run` scene) along axes — scenes, probe paths,
materials, speckle seeds, modalities, anything a scene says — into combinations, each a scene
with one variant of every axis merged in (a JSON merge patch, RFC 7386), and each combination's
trajectory into tasks of a few frames. The tasks run on a `distributed` cluster: a LocalCluster
of worker processes by default, or the scheduler at --scheduler tcp://HOST:8786 with `dask
scheduler` and `dask worker` processes on other machines. ::

    {"scene": "scene.json",                      (or the scene itself; paths relative to this file)
     "axes": {"speckle": [{"label": "seed1", "patch": {"source": {"demo_phantom": {"seed": 1}}}},
                          {"label": "seed2", "patch": {"source": {"demo_phantom": {"seed": 2}}}}],
              "press":   [{"patch": {"trajectory": {...}}}, ...]},
     "frames_per_task": 4,
     "output": "dataset",
     "previews": false}

Each worker keeps the scene players it loaded (mesh, volumes, speckle, the model's condensation
or factorization), keyed by a hash of the merged scene and of the files it names, so a worker
loads each combination once. A task writes its frames into the dataset's Zarr arrays (one chunk
per frame, each written to a temporary file and renamed) and then, atomically, its record in
tasks/; a task whose record exists is skipped, so a re-run resumes an interrupted sweep and a
task that a dead worker left half done is simply done again. A task whose scene is bad records
its message and the others go on. At the end the records become manifest.json: every frame's
combination, parameters, pose, timing and checksum.

The dataset:

    dataset/frames.zarr/<combination>/grey         (frames, height, width) uint8, one chunk per frame
    dataset/frames.zarr/<combination>/element_ids  (frames, height, width) int32
    dataset/frames.zarr/<combination>/poses        (frames, 9) float64: centre, axis, lateral
    dataset/tasks/<task>.json                      each task's record
    dataset/manifest.json                          the sweep, its combinations and every frame
    dataset/previews/<combination>_<frame>.png     with "previews": true
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import itertools
import json
import os
import pathlib
import sys
import threading
import time
import uuid
from typing import Any, Optional

SWEEP_KEYS = {"scene", "axes", "frames_per_task", "output", "previews"}


class SweepError(ValueError):
    """A sweep file that cannot be expanded: the message names the file and the key."""


def merge_patch(target: Any, patch: Any) -> Any:
    """RFC 7386: objects merge key by key, null removes a key, anything else replaces."""
    if not isinstance(patch, dict):
        return copy.deepcopy(patch)
    merged = dict(target) if isinstance(target, dict) else {}
    for key, value in patch.items():
        if value is None:
            merged.pop(key, None)
        else:
            merged[key] = merge_patch(merged.get(key), value)
    return merged


def write_atomically(path: pathlib.Path, text: str) -> None:
    """Writes a temporary file beside `path`, then renames it: readers see all or nothing."""
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.partial")  # unique across hosts sharing a disk
    temporary.write_text(text)
    os.replace(temporary, path)


class Sweep:
    """A sweep file, checked and expanded into combinations and tasks."""

    def __init__(self, spec: dict, folder: pathlib.Path, source: str = "sweep"):
        self.source = source
        self.folder = folder.resolve()
        if not isinstance(spec, dict):
            raise SweepError(f"{source}: a sweep is a JSON object")
        unknown = set(spec) - SWEEP_KEYS
        if unknown:
            raise SweepError(f"{source}: unknown key {sorted(unknown)[0]!r}; a sweep has {sorted(SWEEP_KEYS)}")
        scene = spec.get("scene")
        if isinstance(scene, str):
            scene_path = self.folder / scene
            try:
                scene = json.loads(scene_path.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise SweepError(f"{source}: scene {scene_path}: {e}") from e
            self.scene_folder = scene_path.parent
        else:
            self.scene_folder = self.folder
        if not isinstance(scene, dict):
            raise SweepError(f"{source}: \"scene\" must be a scene file's path or a scene object")
        self.scene = scene
        self.axes: list[tuple[str, list[tuple[str, dict]]]] = []
        axes = spec.get("axes", {})
        if not isinstance(axes, dict):
            raise SweepError(f"{source}: \"axes\" must be an object of axis name -> list of variants")
        for name, variants in axes.items():
            if not isinstance(variants, list) or not variants:
                raise SweepError(f"{source}: axes.{name} must be a non-empty list of variants")
            parsed = []
            for k, variant in enumerate(variants):
                if isinstance(variant, dict) and set(variant) <= {"label", "patch"} and "patch" in variant:
                    label, patch = str(variant.get("label", k)), variant["patch"]
                else:
                    label, patch = str(k), variant
                if not isinstance(patch, dict):
                    raise SweepError(f"{source}: axes.{name}[{k}]: a variant is a JSON merge patch (an object)")
                parsed.append((label, patch))
            self.axes.append((name, parsed))
        self.frames_per_task = spec.get("frames_per_task", 4)
        if not isinstance(self.frames_per_task, int) or self.frames_per_task < 1:
            raise SweepError(f"{source}: frames_per_task must be a whole number >= 1")
        self.output = self.folder / spec.get("output", "dataset")
        self.previews = bool(spec.get("previews", False))

    @classmethod
    def read(cls, path: os.PathLike | str) -> "Sweep":
        path = pathlib.Path(path)
        try:
            spec = json.loads(path.read_text())
        except OSError as e:
            raise SweepError(f"{path}: cannot read: {e.strerror}") from e
        except json.JSONDecodeError as e:
            raise SweepError(f"{path}: not JSON: {e}") from e
        return cls(spec, path.parent, str(path))

    def combinations(self) -> list[dict]:
        """Every combination of one variant per axis, in axis order (the last axis fastest)."""
        names = [name for name, _ in self.axes]
        out = []
        for k, choice in enumerate(itertools.product(*[variants for _, variants in self.axes])):
            scene = self.scene
            for _, patch in choice:
                scene = merge_patch(scene, patch)
            scene.pop("output", None)  # a batch writes the dataset, not a scene's frames folder
            out.append({"id": f"c{k:04d}", "params": {n: label for n, (label, _) in zip(names, choice)},
                        "scene": scene})
        return out

    def tasks(self) -> list[dict]:
        """The combinations' frames, frames_per_task at a time. A combination whose scene does not
        parse is one task that fails with its message."""
        import warpslice as ws

        tasks = []
        for combination in self.combinations():
            scene = combination["scene"]
            inputs = scene_inputs(scene, self.scene_folder)
            base = {"combination": combination["id"], "params": combination["params"], "scene": scene,
                    "folder": str(self.scene_folder), "key": scene_key(scene, self.scene_folder, inputs),
                    "inputs": inputs}
            try:
                count = len(ws.scene_frame_times(scene, self.scene_folder))
                # The image's size is the probe's, whatever its pose: the arrays are made before any
                # task writes into them.
                plane = ws.Probe({**scene["probe"], "centre": [0, 0, 0], "axis": [0, 0, -1],
                                  "lateral": [1, 0, 0]}).image_plane()
                base["shape"] = [int(plane.size[1]), int(plane.size[0])]
            except (ws.InputError, ws.IoError, KeyError, TypeError) as e:
                tasks.append({**base, "task": f"{combination['id']}_bad", "frames": [0, 0], "count": 0,
                              "error": str(e)})
                continue
            for first in range(0, count, self.frames_per_task):
                last = min(first + self.frames_per_task, count)
                tasks.append({**base, "task": f"{combination['id']}_f{first:05d}", "frames": [first, last],
                              "count": count})
        return tasks


# SHA-256 of each input file's bytes, by what stat says of it (device, inode, size, modification
# and change times): a file is read once per process however many combinations name it, and again
# when it is rewritten. As git's index does, a file modified in the last seconds is not memoized:
# a rewrite within one timestamp tick would keep the same times.
_file_digests: dict[tuple, str] = {}
_used_digests: set[tuple] = set()  # those this process looked up: what its cache file keeps
_file_digests_lock = threading.Lock()
_RACY_SECONDS = 2.0


def _stat_key(path: pathlib.Path) -> tuple:
    st = path.stat()
    return (str(path.resolve()), st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns)


def file_digest(path: pathlib.Path) -> str:
    """SHA-256 of a file's contents (memoized while stat says it is the same file, unchanged)."""
    memo = _stat_key(path)
    with _file_digests_lock:
        if memo in _file_digests:
            _used_digests.add(memo)
            return _file_digests[memo]
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    if time.time_ns() - memo[4] > _RACY_SECONDS * 1e9:
        with _file_digests_lock:
            _file_digests[memo] = digest.hexdigest()
            _used_digests.add(memo)
    return digest.hexdigest()


def load_digest_cache(path: pathlib.Path) -> None:
    """Digests kept by an earlier run (the output's input_digests.json): a resumed sweep does not
    read its inputs again. An unreadable cache is ignored: the digests are computed afresh."""
    try:
        entries = json.loads(path.read_text())
        with _file_digests_lock:
            for entry in entries:
                _file_digests[tuple(entry["stat"])] = str(entry["sha256"])
    except (OSError, ValueError, TypeError, KeyError):
        pass


def save_digest_cache(path: pathlib.Path) -> None:
    with _file_digests_lock:
        entries = [{"stat": list(k), "sha256": _file_digests[k]} for k in sorted(_used_digests) if k in _file_digests]
    write_atomically(path, json.dumps(entries))


# The keys of a scene that name files (scene/include/warpslice/scene/scene.hpp): what its readers open.
_SCENE_PATHS = (("mesh",), ("source", "echo"), ("source", "ct"), ("source", "labels"), ("source", "mr"),
                ("source", "speckle"), ("tissues",), ("model", "setup"), ("trajectory", "csv"))


def _companions(path: pathlib.Path) -> list[pathlib.Path]:
    """The files a volume reader opens beside the one named: a MetaImage header's ElementDataFile,
    an Analyze/NIfTI pair's image; a DICOM folder's files (not its subfolders)."""
    if path.is_dir():
        return sorted(q for q in path.iterdir() if q.is_file())
    name = path.name.lower()
    if name.endswith(".mhd"):
        with open(path, "rb") as f:
            for line in f.read(1 << 16).decode("latin-1").splitlines():
                key, _, value = line.partition("=")
                if key.strip().upper() == "ELEMENTDATAFILE":
                    value = value.strip()
                    return [] if value.upper() in ("LOCAL", "LIST") or "%" in value else [path.parent / value]
        return []
    for header, image in ((".hdr", ".img"), (".hdr.gz", ".img.gz")):
        if name.endswith(header):
            return [path.with_name(path.name[: -len(header)] + image)]
    return []


def scene_inputs(scene: dict, folder: pathlib.Path) -> dict[str, str]:
    """The files a scene names (its mesh, volumes or DICOM series folders, speckle, tissue table,
    setup and tracker CSV, relative to `folder`) and the SHA-256 of what its readers read of each:
    the file, and the data file beside a MetaImage header or an Analyze/NIfTI header; a folder's
    digest is over its files' names and digests."""
    inputs = {}
    for keys in _SCENE_PATHS:
        value: Any = scene
        for key in keys:
            value = value.get(key) if isinstance(value, dict) else None
        if not isinstance(value, str):
            continue
        path = folder / value
        if not path.exists():
            continue  # the scene's reader names it when the task runs
        companions = [c for c in _companions(path) if c.is_file()]
        if not companions:  # one file: its own SHA-256, as sha256sum prints it
            inputs[value] = file_digest(path)
            continue
        digest = hashlib.sha256()
        if path.is_file():
            digest.update(f"{path.name}:{file_digest(path)}\n".encode())
        for companion in companions:
            digest.update(f"{companion.name}:{file_digest(companion)}\n".encode())
        inputs[value] = digest.hexdigest()
    return inputs


def scene_key(scene: dict, folder: pathlib.Path, inputs: Optional[dict[str, str]] = None) -> str:
    """A content hash of a scene: its JSON, its folder and the contents of every file it names (a
    volume rewritten is a new scene; one touched but unchanged is not)."""
    digest = hashlib.sha256(json.dumps(scene, sort_keys=True).encode())
    digest.update(str(folder).encode())
    for name, file_hash in sorted((inputs if inputs is not None else scene_inputs(scene, folder)).items()):
        digest.update(f"{name}:{file_hash}".encode())
    return digest.hexdigest()[:16]


# Per worker process: the scene players it has loaded, by scene key (the most recent few), and
# a lock, since a worker may run several tasks at once on threads.
_players: dict[str, Any] = {}
_players_lock = threading.Lock()
_MAX_PLAYERS = 4


def _player(task: dict) -> tuple[Any, bool]:
    """The task's scene player, and whether it was loaded for this task."""
    import warpslice as ws

    with _players_lock:
        player = _players.pop(task["key"], None)
        loaded = player is None
        if loaded:
            player = ws.ScenePlayer(task["scene"], task["folder"])
        _players[task["key"]] = player  # most recent last
        while len(_players) > _MAX_PLAYERS:
            _players.pop(next(iter(_players)))
    return player, loaded


def record_path(output: pathlib.Path, task: dict) -> pathlib.Path:
    return output / "tasks" / f"{task['task']}.json"


def finished_record(path: pathlib.Path, task: dict) -> Optional[dict]:
    """The task's record if it finished these frames of this scene (marked skipped), else None.
    A failed task runs again, since what failed it may have been fixed; so does a record of
    another scene or frame range under the same name (a sweep edited between runs)."""
    try:
        record = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    if record.get("status") != "done" or record.get("key") != task["key"] or record.get("range") != task["frames"]:
        return None
    record["skipped"] = True
    return record


def prepare_arrays(output: pathlib.Path, tasks: list[dict]) -> None:
    """Each combination's arrays, made once by the client (workers only write frames into them:
    two workers making one array at once would collide)."""
    import numpy as np
    import zarr

    root = zarr.open_group(str(output / "frames.zarr"), mode="a")
    made = set()
    for task in tasks:
        if "error" in task or task["combination"] in made:
            continue
        made.add(task["combination"])
        group = root.require_group(task["combination"])
        n, (height, width) = task["count"], task["shape"]
        try:
            group.require_dataset("grey", shape=(n, height, width), chunks=(1, height, width), dtype="u1",
                                  fill_value=0, exact=True)
            group.require_dataset("element_ids", shape=(n, height, width), chunks=(1, height, width), dtype="i4",
                                  fill_value=-3, exact=True)
            group.require_dataset("poses", shape=(n, 9), chunks=(1, 9), dtype="f8", fill_value=np.nan, exact=True)
        except TypeError as e:
            raise SweepError(f"{output}: combination {task['combination']} is stored there with other frames "
                             f"than this sweep's {n} of {width} x {height} pixels ({e}); give another output "
                             "folder or remove it") from e


def run_task(task: dict, output: str, previews: bool = False) -> dict:
    """Renders a task's frames into the dataset and writes its record; returns the record. A task
    already recorded is not run again."""
    import numpy as np
    import zarr

    out = pathlib.Path(output)
    done = record_path(out, task)
    record = finished_record(done, task)
    if record is not None:
        return record
    start = time.perf_counter()
    record = {"task": task["task"], "combination": task["combination"], "params": task["params"],
              "key": task["key"], "inputs": task.get("inputs", {}), "range": task["frames"], "frames": [],
              "worker": os.getpid(), "loaded_scene": False}
    try:
        if "error" in task:
            raise ValueError(task["error"])
        player, record["loaded_scene"] = _player(task)
        group = zarr.open_group(str(out / "frames.zarr"), mode="r+")[task["combination"]]
        grey, ids, poses = group["grey"], group["element_ids"], group["poses"]
        for k in range(*task["frames"]):
            frame_start = time.perf_counter()
            f = player.render(k)
            if list(f["grey"].shape) != task["shape"]:
                raise ValueError(f"frame {k} is {f['grey'].shape[1]} x {f['grey'].shape[0]} pixels, the probe's "
                                 f"{task['shape'][1]} x {task['shape'][0]}")
            grey[k] = f["grey"]
            ids[k] = f["element_ids"]
            pose = f["pose"]
            poses[k] = pose["centre"] + pose["axis"] + pose["lateral"]
            if previews:
                write_preview(out / "previews" / f"{task['combination']}_{k:05d}.png", f["grey"])
            record["frames"].append({
                "combination": task["combination"], "frame": k, "time_s": f["time_s"], "pose": pose,
                "contact_nodes": f["contact_nodes"], "converged": f["converged"],
                "seconds": {"total": time.perf_counter() - frame_start, "deform": f["deform_seconds"],
                            "slice": f["slice_seconds"], "acoustic": f["acoustic_seconds"],
                            "display": f["display_seconds"]},
                "sha256": hashlib.sha256(np.ascontiguousarray(f["grey"]).tobytes()).hexdigest(),
                "shape": list(f["grey"].shape)})
        record["status"] = "done"
    except Exception as e:  # noqa: BLE001 -- a bad scene fails its task with its message, not the sweep
        record["status"] = "failed"
        record["error"] = str(e)
        record["frames"] = []
    record["seconds"] = time.perf_counter() - start
    write_atomically(done, json.dumps(record))
    return record


def write_preview(path: pathlib.Path, grey) -> None:
    import matplotlib.image

    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.stem}.{uuid.uuid4().hex}.partial.png")
    matplotlib.image.imsave(temporary, grey, cmap="gray", vmin=0, vmax=255)
    os.replace(temporary, path)


def _progress(done: int, total: int, skipped: int, failed: int, quiet: bool) -> None:
    """One line rewritten on a terminal; otherwise a line at every quarter, as the CLI's progress."""
    if quiet:
        return
    line = f"batch: {done}/{total} tasks ({skipped} skipped, {failed} failed)"
    if sys.stderr.isatty():
        print("\r" + line, end="\n" if done == total else "", file=sys.stderr, flush=True)
    elif done == total or (4 * done) // max(total, 1) != (4 * (done - 1)) // max(total, 1):
        print(line, file=sys.stderr, flush=True)


def write_manifest(sweep: Sweep, records: list[dict], seconds: float, workers: Optional[int]) -> dict:
    frames = sorted((f for r in records for f in r["frames"]), key=lambda f: (f["combination"], f["frame"]))
    failed = sorted(({"task": r["task"], "combination": r["combination"], "params": r["params"], "error": r["error"]}
                     for r in records if r.get("status") == "failed"), key=lambda f: f["task"])
    # Each combination's scene key and the SHA-256 of every input file, as its tasks saw them.
    provenance = {r["combination"]: {"key": r["key"], "inputs": r.get("inputs", {})} for r in records if "key" in r}
    combinations = [{"id": c["id"], "params": c["params"], **provenance.get(c["id"], {})}
                    for c in sweep.combinations()]
    rendered = sum(len(r["frames"]) for r in records if not r.get("skipped"))
    summary = {"tasks": len(records), "skipped": sum(1 for r in records if r.get("skipped")),
               "failed_tasks": len(failed), "frames": len(frames), "rendered_frames": rendered, "seconds": seconds,
               "workers": workers, "frames_per_second": rendered / seconds if seconds > 0 else None}
    manifest = {"sweep": sweep.source, "axes": [name for name, _ in sweep.axes], "combinations": combinations,
                "frames": frames, "failed": failed, "summary": summary}
    write_atomically(sweep.output / "manifest.json", json.dumps(manifest, indent=1))
    return manifest


# What Dask's nanny sets in a worker's environment before it starts: one OpenMP and BLAS thread
# (a worker process per core), but not its default MALLOC_TRIM_THRESHOLD_=65536, which turns off
# glibc's adaptive mmap threshold: every frame's image buffers were then mapped and faulted in
# afresh, and a 5 ms frame took 12.7 ms (docs/python.md).
WORKER_ENVIRON = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}
# For `dask worker` processes started by hand, whose nanny merges its defaults with what the
# environment's DASK_DISTRIBUTED__NANNY__PRE_SPAWN_ENVIRON gives: large fixed thresholds instead,
# so that frame buffers come from the heap again.
REMOTE_WORKER_ENVIRON = {**WORKER_ENVIRON, "MALLOC_TRIM_THRESHOLD_": 1 << 27, "MALLOC_MMAP_THRESHOLD_": 1 << 25}


def _planned(sweep: Sweep | str | os.PathLike) -> tuple[Sweep, list[dict]]:
    """The sweep (read if a path), its tasks, and its output folder with the arrays they write."""
    if not isinstance(sweep, Sweep):
        sweep = Sweep.read(sweep)
    sweep.output.mkdir(parents=True, exist_ok=True)
    load_digest_cache(sweep.output / "input_digests.json")
    tasks = sweep.tasks()
    save_digest_cache(sweep.output / "input_digests.json")
    prepare_arrays(sweep.output, tasks)
    return sweep, tasks


def run(sweep: Sweep | str | os.PathLike, scheduler: Optional[str] = None, workers: int = 2, client=None,
        quiet: bool = False) -> dict:
    """Runs a sweep on a cluster: `client` if given, else the scheduler at `scheduler`, else a
    LocalCluster of `workers` processes of one thread. Returns the manifest."""
    import dask
    from distributed import Client, LocalCluster, as_completed

    sweep, tasks = _planned(sweep)
    start = time.perf_counter()
    cluster = None
    own_client = client is None
    if own_client:
        if scheduler:
            client = Client(scheduler)
        else:
            with dask.config.set({"distributed.nanny.pre-spawn-environ": WORKER_ENVIRON}):
                # ":0", not None: the scheduler's HTTP server starts either way, and on its default
                # port 8787 it warns on stderr whenever another cluster holds that port.
                cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                       dashboard_address=":0")
            client = Client(cluster)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        records, skipped, failed = [], 0, 0
        pending = []
        for task in tasks:  # finished ones are read here, not shipped to a worker
            record = finished_record(record_path(sweep.output, task), task)
            if record is not None:
                records.append(record)
                skipped += 1
            else:
                pending.append(task)
        # Each task is its own key (pure=False): a task resubmitted after a worker died runs again.
        futures = client.map(run_task, pending, output=str(sweep.output), previews=sweep.previews, pure=False,
                             retries=2)
        _progress(len(records), len(tasks), skipped, failed, quiet)
        task_of = {future.key: task for future, task in zip(futures, pending)}
        try:
            for future in as_completed(futures):
                try:
                    record = future.result()
                except Exception as e:  # noqa: BLE001 -- a task Dask gave up on (its workers died), or its record unwritable
                    task = task_of[future.key]
                    record = {"task": task["task"], "combination": task["combination"], "params": task["params"],
                              "frames": [], "status": "failed", "error": f"{type(e).__name__}: {e}"}
                failed += record.get("status") == "failed"
                # A task whose worker died after writing its record runs again and finds it.
                skipped += bool(record.get("skipped"))
                records.append(record)
                _progress(len(records), len(tasks), skipped, failed, quiet)
        except BaseException:
            client.cancel(futures)  # interrupted: leave no task running on a caller's cluster
            raise
    finally:
        if own_client:
            client.close()
            if cluster is not None:
                cluster.close()
    manifest = write_manifest(sweep, records, time.perf_counter() - start, n_workers)
    if not quiet:
        s = manifest["summary"]
        print(f"batch: {s['frames']} frames of {len(manifest['combinations'])} combinations, {s['rendered_frames']} "
              f"rendered in {s['seconds']:.1f} s on {n_workers} workers ({s['frames_per_second']:.1f} frames/s); "
              f"{s['skipped']} tasks skipped, {s['failed_tasks']} failed; {sweep.output / 'manifest.json'}",
              file=sys.stderr)
    return manifest


def run_serial(sweep: Sweep | str | os.PathLike, quiet: bool = True) -> dict:
    """The same sweep in this process, task after task (the reference a cluster's frames must match)."""
    sweep, tasks = _planned(sweep)
    start = time.perf_counter()
    records = [run_task(task, str(sweep.output), sweep.previews) for task in tasks]
    return write_manifest(sweep, records, time.perf_counter() - start, None)


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="warpslice batch", description="Run a sweep of simulated frames on Dask.")
    parser.add_argument("sweep", help="the sweep file (JSON)")
    parser.add_argument("--scheduler", help="a running scheduler's address, e.g. tcp://HOST:8786 (default: a "
                                            "LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (default 2)")
    parser.add_argument("--out", help="the dataset folder (replaces the sweep's \"output\")")
    parser.add_argument("--serial", action="store_true", help="run in this process, without Dask")
    parser.add_argument("--quiet", action="store_true", help="no progress")
    args = parser.parse_args(argv)
    import warpslice as ws

    try:
        sweep = Sweep.read(args.sweep)
        if args.out:
            sweep.output = pathlib.Path(args.out).resolve()
        if args.serial:
            manifest = run_serial(sweep, quiet=args.quiet)
        else:
            manifest = run(sweep, scheduler=args.scheduler, workers=args.workers, quiet=args.quiet)
    except (SweepError, ws.InputError, ws.IoError) as e:
        print(f"warpslice: error: {e}", file=sys.stderr)
        return 1
    failed = manifest["failed"]
    if failed:  # said even with --quiet: a sweep that failed never ends in silence
        first = failed[0]
        print(f"warpslice: error: {len(failed)} of {manifest['summary']['tasks']} tasks failed; the first, "
              f"{first['task']} ({_params_text(first['params'])}): {first['error']}", file=sys.stderr)
    return 1 if failed else 0


def _params_text(params: dict) -> str:
    return ", ".join(f"{axis}={label}" for axis, label in params.items()) or "no axes"


if __name__ == "__main__":
    # Run as `python3 -m warpslice.batch`, this file is the module __main__, and Dask would ship its
    # run_task to the workers by value, pickled with this module's globals (the player cache's lock
    # among them), which fails. The importable module's main sends tasks by reference instead.
    from warpslice.batch import main as importable_main

    sys.exit(importable_main())
