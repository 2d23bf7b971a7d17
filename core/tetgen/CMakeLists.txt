# TetGen is AGPL-3+: it lives in this target alone, so warpslice::core links without it.
warpslice_add_library(tetgen
  SOURCES src/tetrahedralize.cpp
  PUBLIC warpslice_core warpslice_meshing
  PRIVATE warpslice_tetgen_library fmt::fmt)
