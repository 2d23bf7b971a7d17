#!/usr/bin/env python3
"""An abdominal-style label phantom as a MetaImage (uint8, 0.5 mm voxels, no numpy needed).

Box 160 x 40 x 100 mm (x lateral, y elevation, z up; the skin at z = 100):
  1 soft tissue (liver-like) everywhere below a 4 mm layer of 2 fat under the skin,
  5 a stiff, hyperechoic lesion (sphere r 10 mm at x 62, z 66),
  3 a soft, anechoic cyst (sphere r 9 mm at x 100, z 62),
  4 a bone-like plate (cortical bone, 5 mm thick at z 28-33, x 35-75) that shadows what lies under it.
Labels follow warpslice's default tissue table (1 soft tissue, 2 fat, 3 fluid, 4 cortical bone); 5 is
defined in the scene's "tissues".
"""
import sys

SPACING = 0.5
SIZE = (321, 81, 201)  # voxel centres 0..160, 0..40, 0..100 mm


def label(x, z):
    if z > 96.0:
        return 2
    if (x - 62.0) ** 2 + (z - 66.0) ** 2 < 10.0 ** 2:
        return 5
    if (x - 100.0) ** 2 + (z - 62.0) ** 2 < 9.0 ** 2:
        return 3
    if 28.0 <= z <= 33.0 and 35.0 <= x <= 75.0:
        return 4
    return 1


def main(path):
    nx, ny, nz = SIZE
    out = bytearray()
    for k in range(nz):
        z = k * SPACING
        # The phantom is uniform along y: one row per z, repeated.
        row = bytes(label(i * SPACING, z) for i in range(nx))
        out += row * ny
    header = (
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        f"DimSize = {nx} {ny} {nz}\nElementSpacing = {SPACING} {SPACING} {SPACING}\n"
        "Offset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nElementType = MET_UCHAR\n"
        "ElementDataFile = LOCAL\n"
    )
    temporary = path + ".part"
    with open(temporary, "wb") as f:
        f.write(header.encode())
        f.write(out)
    import os
    os.replace(temporary, path)


if __name__ == "__main__":
    main(sys.argv[1])
