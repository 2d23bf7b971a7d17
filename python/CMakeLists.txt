# The warpslice Python package: the _warpslice module (pybind11) and the pure-Python files beside
# it, laid out in ${PROJECT_BINARY_DIR}/python/warpslice so that PYTHONPATH=<build>/python imports
# it from the build tree; `cmake --install` puts it where Debian's /usr/bin/python3 finds it.
pybind11_add_module(_warpslice MODULE NO_EXTRAS src/module.cpp src/conversions.cpp src/mesh_bindings.cpp src/volume_bindings.cpp
                    src/slicer_bindings.cpp src/model_bindings.cpp)
target_link_libraries(_warpslice PRIVATE warpslice_core warpslice_io warpslice_models warpslice_modalities fmt::fmt)
warpslice_set_warnings(_warpslice)
# Scenes come from warpslice::scene, whose demo phantom is meshed by TetGen (AGPL-3+) only when
# WARPSLICE_WITH_TETGEN is on. The modality chain comes with them: its settings are a scene's
# sections, read by the scene's reader.
target_sources(_warpslice PRIVATE src/scene_bindings.cpp src/modality_bindings.cpp)
target_link_libraries(_warpslice PRIVATE warpslice_scene)
set(package_dir ${PROJECT_BINARY_DIR}/python/warpslice)
set_target_properties(_warpslice PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})

set(package_files __init__.py __main__.py batch.py _warpslice.pyi py.typed)
# Copied at build time, so that an edit reaches the build tree without a re-configure.
set(copied_files "")
foreach(file IN LISTS package_files)
  add_custom_command(OUTPUT ${package_dir}/${file}
                     COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/warpslice/${file} ${package_dir}/${file}
                     DEPENDS warpslice/${file})
  list(APPEND copied_files ${package_dir}/${file})
endforeach()
add_custom_target(warpslice_python_files ALL DEPENDS ${copied_files})
add_dependencies(_warpslice warpslice_python_files)
# Where `python -m warpslice` finds the CLI in the build tree (installed, it is <prefix>/bin's).
if(TARGET warpslice_cli)
  file(GENERATE OUTPUT ${package_dir}/_cli_path.py CONTENT "CLI = \"$<TARGET_FILE:warpslice_cli>\"\n")
endif()

# Relative, so that the installed tree can move (cmake --install --prefix, DESTDIR).
file(RELATIVE_PATH libraries_from_package /${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice /${CMAKE_INSTALL_LIBDIR})
set_target_properties(_warpslice PROPERTIES INSTALL_RPATH "$ORIGIN/${libraries_from_package}")
install(TARGETS _warpslice LIBRARY DESTINATION ${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice)
foreach(file IN LISTS package_files)
  install(FILES warpslice/${file} DESTINATION ${WARPSLICE_PYTHON_INSTALL_DIR}/warpslice)
endforeach()
