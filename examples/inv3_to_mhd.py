#!/usr/bin/python3
"""Turns an InVesalius project (.inv3: a gzip tar of main.plist and matrix.dat) into a MetaImage
(.mhd header + .raw voxels) that warpslice, ITK and 3D Slicer read. Python's standard library
only. InVesalius keeps the CT's voxels in HU as int16, slice-major (shape = slices, rows, columns),
with spacing (x, y, z), and its rows bottom-up (it flips each DICOM image on import: in the stored
matrix the head rest lies at row 0). The header undoes that flip with a direction of -y for the row
index, so that the volume lands in LPS with anterior at the top of an axial view, as a radiology
viewer shows it. The project stores no patient position or left-right marker: the volume is placed
axis-aligned within [0, size * spacing] and its left-right sense is taken as DICOM's.

usage: inv3_to_mhd.py PROJECT.inv3 OUT.mhd
"""
import os
import plistlib
import sys
import tarfile
import tempfile


def main(project, out):
    with tarfile.open(project, "r:gz") as tar:
        members = {os.path.basename(m.name): m for m in tar.getmembers() if m.isfile()}
        if "main.plist" not in members:
            sys.exit(f"{project}: no main.plist: not an InVesalius project")
        info = plistlib.loads(tar.extractfile(members["main.plist"]).read())
        matrix = info.get("matrix", {})
        shape, dtype, spacing = matrix.get("shape"), matrix.get("dtype"), info.get("spacing")
        if dtype != "int16" or not shape or len(shape) != 3 or not spacing or len(spacing) != 3:
            sys.exit(f"{project}: expected an int16 matrix with a 3-D shape and spacing, got {dtype}, {shape}, {spacing}")
        data = members.get(matrix.get("filename", "matrix.dat"))
        slices, rows, columns = shape
        if data is None or data.size != 2 * slices * rows * columns:
            sys.exit(f"{project}: the voxel file does not hold {slices} x {rows} x {columns} int16 values")
        raw = os.path.splitext(out)[0] + ".raw"
        # Written to temporaries and renamed, so that no half-written pair is ever left behind.
        folder = os.path.dirname(os.path.abspath(out))
        with tempfile.NamedTemporaryFile(dir=folder, delete=False) as f:
            source = tar.extractfile(data)
            while chunk := source.read(1 << 20):
                f.write(chunk)
            raw_tmp = f.name
    header = (
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        "CompressedData = False\nTransformMatrix = 1 0 0 0 -1 0 0 0 1\n"
        f"Offset = 0 {(rows - 1) * spacing[1]!r} 0\n"
        f"ElementSpacing = {spacing[0]!r} {spacing[1]!r} {spacing[2]!r}\n"
        f"DimSize = {columns} {rows} {slices}\nElementType = MET_SHORT\n"
        f"ElementDataFile = {os.path.basename(raw)}\n"
    )
    with tempfile.NamedTemporaryFile("w", dir=folder, delete=False) as f:
        f.write(header)
        header_tmp = f.name
    os.replace(raw_tmp, raw)
    os.replace(header_tmp, out)
    print(f"wrote {out} ({columns} x {rows} x {slices} int16 HU, spacing {spacing[0]:.4g} x {spacing[1]:.4g} x {spacing[2]:.4g} mm)")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
