"""What the Python tests share to compare with the CLI: running it, and reading the MetaImages it
writes in the types read_volume does not take (int32 ids, multi-frame uint8 sequences)."""

import os
import pathlib
import subprocess
import zlib

import numpy as np

CLI = os.environ.get("WARPSLICE_CLI", "warpslice")


def cli(*args: str) -> str:
    """Runs the CLI; its stdout, after asserting that it succeeded."""
    run = subprocess.run([CLI, *args], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    return run.stdout


def read_mha_raw(path: pathlib.Path, dtype) -> np.ndarray:
    """A MetaImage's voxels as written, flat."""
    data = path.read_bytes()
    marker = b"ElementDataFile = LOCAL\n"
    header = data[: data.index(marker)].decode()
    body = data[data.index(marker) + len(marker):]
    if "CompressedData = True" in header:
        body = zlib.decompress(body)
    return np.frombuffer(body, dtype=dtype)
