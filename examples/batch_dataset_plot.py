#!/usr/bin/env python3
"""Loads a warpslice.batch dataset as a training loop would (the manifest, then Zarr arrays frame
by frame) and plots a few frames with their poses into one PNG: nothing is trained, this shows
the format.

    python3 examples/batch_dataset_plot.py DATASET [--out frames.png] [--count 6]
"""

import argparse
import json
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import zarr  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("dataset")
    parser.add_argument("--out", default="frames.png")
    parser.add_argument("--count", type=int, default=6)
    args = parser.parse_args()
    dataset = pathlib.Path(args.dataset)
    manifest = json.loads((dataset / "manifest.json").read_text())
    frames = manifest["frames"]
    root = zarr.open_group(str(dataset / "frames.zarr"), mode="r")
    picks = [frames[int(k)] for k in np.linspace(0, len(frames) - 1, args.count)]
    columns = min(3, args.count)
    rows = (args.count + columns - 1) // columns
    figure, axes = plt.subplots(rows, columns, figsize=(4 * columns, 4.6 * rows), squeeze=False)
    params = {c["id"]: c["params"] for c in manifest["combinations"]}
    for ax, frame in zip(axes.flat, picks):
        group = root[frame["combination"]]
        grey = group["grey"][frame["frame"]]  # one chunk: one frame read
        ax.imshow(grey, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        centre = frame["pose"]["centre"]
        label = ", ".join(f"{k} {v}" for k, v in params[frame["combination"]].items())
        ax.set_title(f"{label}, frame {frame['frame']}\ncentre ({centre[0]:.1f}, {centre[1]:.1f}, {centre[2]:.1f}) mm",
                     fontsize=9)
        ax.set_axis_off()
    for ax in list(axes.flat)[len(picks):]:
        ax.set_axis_off()
    s = manifest["summary"]
    figure.suptitle(f"{s['frames']} frames of {len(manifest['combinations'])} combinations")
    figure.tight_layout()
    figure.savefig(args.out, dpi=90)
    print(f"wrote {args.out}: {len(picks)} of {len(frames)} frames")


if __name__ == "__main__":
    main()
