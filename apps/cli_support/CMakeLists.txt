# What both command lines (warpslice, warpslice-probe) share so that their usage errors read the
# same: option checks worded like warpslice's other errors, and the one-line usage error.
add_library(warpslice_cli_support INTERFACE)
target_include_directories(warpslice_cli_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(warpslice_cli_support INTERFACE warpslice_core CLI11::CLI11)
