# Pure element math (shape functions, edge and face tables, inverse maps): Eigen only, header-only.
add_library(warpslice_elements INTERFACE)
add_library(warpslice::elements ALIAS warpslice_elements)
set_target_properties(warpslice_elements PROPERTIES EXPORT_NAME elements)
target_include_directories(warpslice_elements INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(warpslice_elements INTERFACE Eigen3::Eigen)
