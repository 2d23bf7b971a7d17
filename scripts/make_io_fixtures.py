#!/usr/bin/python3
"""Writes the small mesh fixtures in tests/data with meshio (Debian's python3-meshio), plus an
appended-data .vtu packed by hand after VTK's file-format document, so the readers are checked
against writers other than warpslice's own. Run once; the outputs are committed."""
import base64, os, struct, sys, zlib
import numpy as np
import meshio

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data")
points = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1.5]], dtype=float)
tets = np.array([[0, 1, 2, 3], [1, 2, 3, 4]])
displacement = np.array([[0.1 * i, -0.05 * i, 0.02 * i * i] for i in range(5)])
material = np.array([3, 7], dtype=np.int32)
mesh = meshio.Mesh(points, [("tetra", tets)], point_data={"displacement": displacement},
                   cell_data={"material_id": [material]})
meshio.write(os.path.join(out, "meshio_binary_zlib.vtu"), mesh)  # meshio's default
meshio.write(os.path.join(out, "meshio_binary_raw.vtu"), mesh, compression=None)
meshio.write(os.path.join(out, "meshio_ascii.vtu"), mesh, binary=False)
meshio.write(os.path.join(out, "meshio_binary.vtk"), mesh)
meshio.write(os.path.join(out, "meshio_ascii.vtk"), mesh, binary=False)

def appended(encoding, compress):
    arrays = [("PointData", "displacement", "Float64", 3, displacement.astype("<f8").tobytes()),
              ("CellData", "material_id", "Int32", 1, material.astype("<i4").tobytes()),
              ("Points", "Points", "Float32", 3, points.astype("<f4").tobytes()),
              ("Cells", "connectivity", "Int64", 1, tets.astype("<i8").tobytes()),
              ("Cells", "offsets", "Int64", 1, np.array([4, 8], "<i8").tobytes()),
              ("Cells", "types", "UInt8", 1, np.array([10, 10], "u1").tobytes())]
    blob, offsets = b"", []
    for _, _, _, _, raw in arrays:
        if compress:
            c = zlib.compress(raw)
            header, data = struct.pack("<4I", 1, len(raw), len(raw), len(c)), c
        else:
            header, data = struct.pack("<I", len(raw)), raw
        chunk = base64.b64encode(header) + base64.b64encode(data) if encoding == "base64" else header + data
        offsets.append(len(blob))
        blob += chunk
    xml = ['<?xml version="1.0"?>',
           '<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian" header_type="UInt32"%s>'
           % (' compressor="vtkZLibDataCompressor"' if compress else ""),
           '<UnstructuredGrid><Piece NumberOfPoints="5" NumberOfCells="2">']
    for section in ("PointData", "CellData", "Points", "Cells"):
        xml.append("<%s>" % section)
        for (s, name, typ, comps, _), off in zip(arrays, offsets):
            if s == section:
                xml.append('<DataArray type="%s" Name="%s" NumberOfComponents="%d" format="appended" offset="%d"/>'
                           % (typ, name, comps, off))
        xml.append("</%s>" % section)
    xml.append('</Piece></UnstructuredGrid><AppendedData encoding="%s">' % encoding)
    data = ("\n".join(xml) + "\n_").encode() + blob + b"\n</AppendedData></VTKFile>\n"
    name = "hand_appended_%s%s.vtu" % (encoding, "_zlib" if compress else "")
    with open(os.path.join(out, name), "wb") as f:
        f.write(data)

for encoding in ("raw", "base64"):
    for compress in (False, True):
        appended(encoding, compress)
