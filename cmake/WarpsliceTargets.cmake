# Warnings for the project's own targets only; third-party headers come in as SYSTEM.
function(warpslice_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endfunction()

# One shared library per folder: warpslice_<name>, aliased warpslice::<name>, headers in
# <folder>/include, warnings on.
function(warpslice_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(warpslice_${name} SHARED ${ARG_SOURCES})
  add_library(warpslice::${name} ALIAS warpslice_${name})
  # Installed, each finds the others beside it (the Python module loads them from site-packages).
  set_target_properties(warpslice_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME warpslice_${name}
                                                     INSTALL_RPATH "$ORIGIN")
  target_include_directories(warpslice_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(warpslice_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  # Each library's calls to the header templates it instantiates bind to its own copy: core is
  # compiled with -ffp-contract=off for bit-identical shared edges, models is not, and the
  # dynamic linker would otherwise let the first-loaded copy serve both.
  target_link_options(warpslice_${name} PRIVATE -Wl,-Bsymbolic-functions)
  warpslice_set_warnings(warpslice_${name})
endfunction()
