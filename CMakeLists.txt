cmake_minimum_required(VERSION 3.25)
project(warpslice VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Exact image synthesis of deformed tissue: ultrasound B-mode, CT and MR slices")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WARPSLICE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WARPSLICE_BUILD_APPS "Build the warpslice command-line app" ON)
option(WARPSLICE_BUILD_PROBE_APP "Build warpslice-probe, the live probe demo (needs GLFW, OpenGL and Dear ImGui; skipped when they are missing)" ON)
option(WARPSLICE_WITH_TETGEN "Build warpslice::tetgen (links TetGen, AGPL-3+)" ON)
option(WARPSLICE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WARPSLICE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; the fuzz preset)" OFF)
option(WARPSLICE_DCHECKS "Keep the debug-only hot-path checks (WS_DCHECK) in an optimized build" OFF)
option(WARPSLICE_THREAD_SANITIZE "Build the multi-threaded tests with ThreadSanitizer (clang, libomp and Archer; the thread-sanitize preset)" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(WarpsliceTargets)
include(WarpsliceDependencies)
include(GNUInstallDirs)

if(WARPSLICE_BUILD_APPS AND NOT WARPSLICE_WITH_TETGEN)
  message(FATAL_ERROR "The warpslice app meshes its demo scene with TetGen: set WARPSLICE_BUILD_APPS=OFF "
                      "as well to build without TetGen.")
endif()

if(WARPSLICE_THREAD_SANITIZE AND (WARPSLICE_SANITIZE OR WARPSLICE_FUZZ))
  message(FATAL_ERROR "WARPSLICE_THREAD_SANITIZE cannot be combined with WARPSLICE_SANITIZE or WARPSLICE_FUZZ")
endif()
if(WARPSLICE_THREAD_SANITIZE)
  # GCC's libgomp is not built with ThreadSanitizer, so its barriers look like races; clang's
  # libomp tells TSan about them through the Archer tool (OMP_TOOL_LIBRARIES, set by the ctest preset).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "WARPSLICE_THREAD_SANITIZE needs clang (the thread-sanitize preset uses clang++-14)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(WARPSLICE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(WARPSLICE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(WARPSLICE_DCHECKS)
  add_compile_definitions(WARPSLICE_DCHECKS)
endif()

add_subdirectory(elements)
add_subdirectory(core)
add_subdirectory(core/io)
add_subdirectory(core/meshing)
add_subdirectory(models)
add_subdirectory(modalities)
if(WARPSLICE_WITH_TETGEN)
  add_subdirectory(core/tetgen)
endif()
if(WARPSLICE_BUILD_APPS)
  add_subdirectory(apps)
endif()

# Umbrella target: link warpslice::warpslice to get every library that does not pull in AGPL code.
add_library(warpslice INTERFACE)
add_library(warpslice::warpslice ALIAS warpslice)
target_link_libraries(warpslice INTERFACE warpslice_core warpslice_io warpslice_meshing warpslice_models
                                           warpslice_modalities)
set_target_properties(warpslice PROPERTIES EXPORT_NAME warpslice)

include(WarpsliceInstall)

if(WARPSLICE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(WARPSLICE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
