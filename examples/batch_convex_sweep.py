#!/usr/bin/env python3
"""A 1 000-frame training set on Dask: a convex probe (convex-60) wandering over the demo phantom
at random positions, tilts and indentations (0-8 mm), two speckle realisations, run by
warpslice.batch on a LocalCluster of worker processes. Writes the sweep file it runs
(examples/batch_convex_sweep.json is one such file) and the dataset beside it.

    PYTHONPATH=build/release/python python3 examples/batch_convex_sweep.py [--out DIR] [--workers N]
    python3 examples/batch_dataset_plot.py DIR/dataset     # a few frames of it, with matplotlib
"""

import argparse
import json
import math
import pathlib
import random

from warpslice import batch


def random_keys(count: int, seed: int) -> list:
    """Trajectory keys one second apart: the face centre over the phantom's top (z = 90 mm),
    pressed 0-8 mm in, the beam tilted up to 20 degrees about the y axis."""
    rng = random.Random(seed)
    keys = []
    for k in range(count):
        tilt = math.radians(rng.uniform(-20.0, 20.0))
        depth = rng.uniform(0.0, 8.0)
        axis = [math.sin(tilt), 0.0, -math.cos(tilt)]
        lateral = [math.cos(tilt), 0.0, math.sin(tilt)]
        keys.append({"t": 0.998 * k, "centre": [rng.uniform(24.0, 36.0), rng.uniform(30.0, 60.0), 90.0 - depth],
                     "axis": axis, "lateral": lateral})
    return keys


def sweep_spec(frames_per_task: int = 10) -> dict:
    scene = {
        "mesh": {"demo_phantom": {}},
        "source": {"demo_phantom": {"spacing_mm": 0.4}},
        "model": {"type": "condensed-linear"},
        "probe": {"preset": "convex-60", "depth_mm": 70, "spacing_mm": 0.3},
        "trajectory": {"fps": 5, "keys": random_keys(101, 2026)},
        "ultrasound": {"frequency_mhz": 5.0},
        "display": {"tgc": [[0, 0], [70, 6]], "dynamic_range_db": 55},
    }
    return {"scene": scene,
            "axes": {"speckle": [{"label": f"seed{s}", "patch": {"source": {"demo_phantom": {"seed": s}}}}
                                 for s in (1, 2)]},
            "frames_per_task": frames_per_task, "output": "dataset", "previews": False}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="batch_convex_sweep", help="folder for the sweep file and the dataset")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scheduler", help="a running dask scheduler (tcp://HOST:8786) instead of a LocalCluster")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "sweep.json"
    path.write_text(json.dumps(sweep_spec(), indent=1))
    manifest = batch.run(path, scheduler=args.scheduler, workers=args.workers)
    print(json.dumps(manifest["summary"], indent=1))


if __name__ == "__main__":
    main()
