# Mesh, volume, image plane, the slicer and file I/O. Third-party headers stay in .cpp files.
add_library(warpslice_core SHARED
  src/image_plane.cpp
  src/mesh.cpp
  src/parallel.cpp
  src/slicer.cpp
  src/volume.cpp
)
add_library(warpslice::core ALIAS warpslice_core)
set_target_properties(warpslice_core PROPERTIES EXPORT_NAME core OUTPUT_NAME warpslice_core)
target_include_directories(warpslice_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(warpslice_core
  PUBLIC warpslice_elements Eigen3::Eigen
  PRIVATE fmt::fmt OpenMP::OpenMP_CXX)
# Shared edges must give bit-identical crossings wherever they are evaluated: no FMA contraction.
target_compile_options(warpslice_core PRIVATE -ffp-contract=off)
warpslice_set_warnings(warpslice_core)
