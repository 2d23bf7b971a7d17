# TetGen is AGPL-3+: it lives in this target alone, so warpslice::core links without it.
add_library(warpslice_tetgen SHARED src/tetrahedralize.cpp)
add_library(warpslice::tetgen ALIAS warpslice_tetgen)
set_target_properties(warpslice_tetgen PROPERTIES EXPORT_NAME tetgen OUTPUT_NAME warpslice_tetgen)
target_include_directories(warpslice_tetgen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(warpslice_tetgen PUBLIC warpslice_core PRIVATE warpslice_tetgen_library fmt::fmt)
warpslice_set_warnings(warpslice_tetgen)
