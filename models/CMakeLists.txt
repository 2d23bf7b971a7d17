# Deformation sources behind one interface.
add_library(warpslice_models SHARED
  src/analytic_field.cpp
)
add_library(warpslice::models ALIAS warpslice_models)
set_target_properties(warpslice_models PROPERTIES EXPORT_NAME models OUTPUT_NAME warpslice_models)
target_include_directories(warpslice_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(warpslice_models PUBLIC warpslice_core PRIVATE fmt::fmt)
warpslice_set_warnings(warpslice_models)
