# Meshes made rather than read: structured boxes and their splits, hexahedra from labelled voxels,
# and closed triangle surfaces (OpenMesh, run in a bounded child process) for TetGen to fill.
# TetGen itself stays in warpslice::tetgen (core/tetgen/), the one target under the AGPL.
warpslice_add_library(meshing
  SOURCES
    src/structured_mesh.cpp
    src/surface_file.cpp
    src/voxel_mesh.cpp
  PUBLIC warpslice_core
  PRIVATE fmt::fmt OpenMeshCore)
