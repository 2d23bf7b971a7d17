# Deformation sources behind one interface.
warpslice_add_library(models
  SOURCES src/analytic_field.cpp
  PUBLIC warpslice_core
  PRIVATE fmt::fmt)
