# Scene files, their player and their recorder, shared by `warpslice run`, the probe demo app and
# the Python module.
add_library(warpslice_scene STATIC scene.cpp scene_player.cpp scene_recorder.cpp)
target_include_directories(warpslice_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(warpslice_scene PUBLIC warpslice_demo_scene PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
warpslice_set_warnings(warpslice_scene)
# Linked into the Python module too, a shared object.
set_target_properties(warpslice_scene PROPERTIES POSITION_INDEPENDENT_CODE ON)
