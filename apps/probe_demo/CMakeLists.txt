# warpslice-probe, the live sector-probe demo. Its session (probe control, contact-following,
# path recording, the frame worker, the headless run) needs no GUI and is built and tested
# always; the window (GLFW + OpenGL 3 + Dear ImGui from Debian) only when those are found and
# WARPSLICE_BUILD_PROBE_APP is on. The library never links them.
add_library(warpslice_probe_session STATIC surface_follower.cpp probe_controller.cpp path_recorder.cpp scripted_path.cpp
                                           image_overlays.cpp live_renderer.cpp frame_worker.cpp headless_run.cpp
                                           stage_timings.cpp)
target_include_directories(warpslice_probe_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(warpslice_probe_session PUBLIC warpslice_scene Threads::Threads PRIVATE fmt::fmt)
warpslice_set_warnings(warpslice_probe_session)

if(WARPSLICE_PROBE_APP_ENABLED)
  add_executable(warpslice_probe main.cpp probe_app.cpp wireframe_view.cpp screenshot.cpp)
  set_target_properties(warpslice_probe PROPERTIES OUTPUT_NAME warpslice-probe)
  target_link_libraries(warpslice_probe PRIVATE warpslice_probe_session PkgConfig::IMGUI glfw OpenGL::GL PNG::PNG
                                                warpslice_cli_support CLI11::CLI11 fmt::fmt ${CMAKE_DL_LIBS})
  warpslice_set_warnings(warpslice_probe)
  # Installed, it finds the libraries in the prefix's lib beside bin.
  set_target_properties(warpslice_probe PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS warpslice_probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
