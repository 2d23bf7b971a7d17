# Imaging modalities: synthetic B-mode reference volumes and phantoms.
warpslice_add_library(modalities
  SOURCES src/speckle_volume.cpp
  PUBLIC warpslice_core
  PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
