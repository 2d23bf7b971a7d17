#!/usr/bin/env python3
"""Python's overhead on one frame: the demo frame (the phantom pressed 5 mm at 30 degrees, 223 x 412
pixels, linear interpolation, one thread) sliced from Python, Slicer.slice() timed around the call,
against the same frames timed inside C++ (Slicer.time_slices), alternating in one process. Then a
B-mode frame (the phantom pressed by a convex probe, one thread, 3 elevational samples):
UltrasoundSimulator.render() timed around the call, against the same frames timed inside C++
(UltrasoundSimulator.time_renders), alternating.

    PYTHONPATH=build/release/python python3 scripts/python_overhead.py [--frames N] [--json]
"""

import argparse
import json
import pathlib
import statistics
import subprocess
import tempfile
import time

import warpslice as ws
from warpslice.__main__ import cli_path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=500)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        demo = pathlib.Path(tmp)
        subprocess.run([cli_path(), "demo", "--out", str(demo)], check=True, stdout=subprocess.DEVNULL)
        mesh = ws.read_mesh(demo / "tilt30_indent05mm_mesh.vtu")
        volume = ws.read_volume(demo / "reference_volume.mha")
        plane = ws.read_plane(demo / "tilt30_indent05mm_plane.json")
    deformed = mesh.rest_nodes + mesh.point_data("displacement")
    slicer = ws.Slicer(mesh, volume)
    python_ms, cpp_ms = [], []
    for _ in range(5):  # warm-up
        slicer.slice(plane, deformed, threads=1)
    for _ in range(args.frames):
        start = time.perf_counter()
        slicer.slice(plane, deformed, threads=1)
        python_ms.append(1e3 * (time.perf_counter() - start))
        cpp_ms.append(1e3 * slicer.time_slices(plane, deformed, 1, threads=1)[0])
    result = {
        "frames": args.frames,
        "pixels": plane.size[0] * plane.size[1],
        "python_median_ms": statistics.median(python_ms),
        "cpp_median_ms": statistics.median(cpp_ms),
    }
    result["overhead"] = result["python_median_ms"] / result["cpp_median_ms"] - 1.0
    result.update(bmode_overhead(args.frames))
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(f"demo frame ({result['pixels']} pixels), medians of {args.frames}: Python slice() "
              f"{result['python_median_ms']:.3f} ms, C++ {result['cpp_median_ms']:.3f} ms, overhead "
              f"{100 * result['overhead']:+.1f} %")
        print(f"B-mode frame ({result['bmode_pixels']} pixels), medians of {args.frames}: Python render() "
              f"{result['bmode_python_median_ms']:.3f} ms, C++ {result['bmode_cpp_median_ms']:.3f} ms, "
              f"overhead {100 * result['bmode_overhead']:+.1f} %")


def bmode_overhead(frames: int) -> dict:
    scene = {
        "mesh": {"demo_phantom": {}},
        "source": {"demo_phantom": {}},
        "model": {"type": "condensed-linear"},
        "probe": {"preset": "convex-60", "depth_mm": 60},
        "trajectory": {"keys": [{"t": 0, "centre": [30, 45, 86], "axis": [0, 0, -1], "lateral": [1, 0, 0]}]},
        "ultrasound": {"beam": {"samples": 3}, "threads": 1},
        "output": {"png": False, "mha": "unused.mha"},
    }
    player = ws.ScenePlayer(scene)
    frame = player.render(0, deformed_nodes=True)
    simulator = ws.UltrasoundSimulator(player.mesh, player.probe, echo=player.volume, ultrasound=scene["ultrasound"])
    python_ms, cpp_ms = [], []
    for _ in range(5):  # warm-up
        simulator.render(frame["pose"], frame["deformed_nodes"])
    for _ in range(frames):
        start = time.perf_counter()
        f = simulator.render(frame["pose"], frame["deformed_nodes"])
        python_ms.append(1e3 * (time.perf_counter() - start))
        cpp_ms.append(1e3 * simulator.time_renders(frame["pose"], frame["deformed_nodes"], 1)[0])
    out = {"bmode_pixels": int(f.grey.size), "bmode_python_median_ms": statistics.median(python_ms),
           "bmode_cpp_median_ms": statistics.median(cpp_ms)}
    out["bmode_overhead"] = out["bmode_python_median_ms"] / out["bmode_cpp_median_ms"] - 1.0
    return out


if __name__ == "__main__":
    main()
