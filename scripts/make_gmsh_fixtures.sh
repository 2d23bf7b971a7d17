#!/usr/bin/env bash
# Regenerates the Gmsh fixtures of tests/data/gmsh from their .geo files with Debian's gmsh
# (apt-get install gmsh; 4.8.4 made the committed ones). Not run by the tests, which read the
# committed files: Gmsh itself is the independent writer they are checked against, including its
# own VTK export of the prism, 10-node tet and hybrid meshes (the node orders warpslice converts).
set -euo pipefail
cd "$(dirname "$0")/../tests/data/gmsh"
for name in hex prism tet hybrid; do
  gmsh "$name.geo" -3 -format msh41 -o "${name}_ascii.msh" >/dev/null
  gmsh "$name.geo" -3 -format msh41 -bin -o "${name}_binary.msh" >/dev/null
done
gmsh tet.geo -3 -format msh22 -o tet_v22.msh >/dev/null
gmsh tet.geo -3 -order 2 -format msh41 -o tet10_ascii.msh >/dev/null
gmsh prism_ascii.msh -0 -format vtk -o prism_gmsh.vtk >/dev/null
gmsh tet10_ascii.msh -0 -format vtk -o tet10_gmsh.vtk >/dev/null
gmsh hybrid_ascii.msh -0 -format vtk -o hybrid_gmsh.vtk >/dev/null
