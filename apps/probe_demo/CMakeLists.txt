# warpslice-probe: the live sector-probe demo (GLFW + OpenGL 3 + Dear ImGui from Debian). The
# library never links these; without them (or with -DWARPSLICE_BUILD_PROBE_APP=OFF) everything
# else builds.
add_executable(warpslice_probe main.cpp probe_app.cpp wireframe_view.cpp screenshot.cpp)
set_target_properties(warpslice_probe PROPERTIES OUTPUT_NAME warpslice-probe)
target_link_libraries(warpslice_probe PRIVATE warpslice_scene PkgConfig::IMGUI glfw OpenGL::GL PNG::PNG CLI11::CLI11
                                              fmt::fmt ${CMAKE_DL_LIBS})
warpslice_set_warnings(warpslice_probe)
install(TARGETS warpslice_probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
