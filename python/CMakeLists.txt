# The warpslice Python package: the _warpslice module (pybind11) and the pure-Python files beside
# it, laid out in ${PROJECT_BINARY_DIR}/python/warpslice so that PYTHONPATH=<build>/python imports
# it from the build tree; `cmake --install` puts it where Debian's /usr/bin/python3 finds it.
pybind11_add_module(_warpslice MODULE NO_EXTRAS src/module.cpp src/mesh_bindings.cpp src/volume_bindings.cpp
                    src/slicer_bindings.cpp src/model_bindings.cpp)
target_link_libraries(_warpslice PRIVATE warpslice_core warpslice_io warpslice_models fmt::fmt)
warpslice_set_warnings(_warpslice)
set(package_dir ${PROJECT_BINARY_DIR}/python/warpslice)
set_target_properties(_warpslice PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

set(package_files __init__.py __main__.py _warpslice.pyi py.typed)
foreach(file IN LISTS package_files)
  configure_file(warpslice/${file} ${package_dir}/${file} COPYONLY)
endforeach()
# Where `python -m warpslice` finds the CLI in the build tree (installed, it is <prefix>/bin's).
if(TARGET warpslice_cli)
  file(GENERATE OUTPUT ${package_dir}/_cli_path.py CONTENT "CLI = \"$<TARGET_FILE:warpslice_cli>\"\n")
endif()

# Debian's python3 looks in /usr/lib/python3/dist-packages and /usr/local/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(default_python_dir lib/python3/dist-packages)
else()
  set(default_python_dir ${CMAKE_INSTALL_LIBDIR}/python3.${Python_VERSION_MINOR}/dist-packages)
endif()
set(WARPSLICE_PYTHON_INSTALL_DIR ${default_python_dir} CACHE STRING
    "where cmake --install puts the warpslice package (relative to the prefix)")
# Relative, so that the installed tree can move (cmake --install --prefix, DESTDIR).
file(RELATIVE_PATH libraries_from_package /${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice /${CMAKE_INSTALL_LIBDIR})
set_target_properties(_warpslice PROPERTIES INSTALL_RPATH "$ORIGIN/${libraries_from_package}")
install(TARGETS _warpslice LIBRARY DESTINATION ${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice)
foreach(file IN LISTS package_files)
  install(FILES warpslice/${file} DESTINATION ${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice)
endforeach()
