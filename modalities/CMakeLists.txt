# Imaging modalities: synthetic B-mode reference volumes and phantoms.
add_library(warpslice_modalities SHARED
  src/speckle_volume.cpp
)
add_library(warpslice::modalities ALIAS warpslice_modalities)
set_target_properties(warpslice_modalities PROPERTIES EXPORT_NAME modalities OUTPUT_NAME warpslice_modalities)
target_include_directories(warpslice_modalities PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(warpslice_modalities PUBLIC warpslice_core PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
warpslice_set_warnings(warpslice_modalities)
