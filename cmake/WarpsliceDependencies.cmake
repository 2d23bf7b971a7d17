# Every dependency comes from a Debian package (scripts/setup.sh installs them); nothing is downloaded.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(fmt 9 CONFIG REQUIRED)
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(tinyxml2 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
# Surface files (STL, OBJ, OFF, PLY). No version file is shipped: no version argument.
find_package(OpenMesh CONFIG REQUIRED)
# DICOM series. The config defines plain targets (gdcmMSFF and the libraries under it) that carry
# their include directory, so GDCM_USE_FILE (global include and link directories, a VTK lookup) is
# not needed. It also lists the gdcm command-line tools, which libgdcm-dev does not install, and
# says so once per tool: those status lines are hidden, nothing else it reports is a status line.
set(warpslice_saved_log_level "${CMAKE_MESSAGE_LOG_LEVEL}")
set(CMAKE_MESSAGE_LOG_LEVEL NOTICE)
find_package(GDCM 3.0 CONFIG REQUIRED)
set(CMAKE_MESSAGE_LOG_LEVEL "${warpslice_saved_log_level}")

# libnifti2-dev ships a broken CMake config: find the header and the libraries by hand.
find_path(NIFTI2_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
if(NOT TARGET warpslice_nifti2)
  add_library(warpslice_nifti2 INTERFACE IMPORTED)
  target_include_directories(warpslice_nifti2 SYSTEM INTERFACE ${NIFTI2_INCLUDE_DIR})
  target_link_libraries(warpslice_nifti2 INTERFACE ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ZLIB::ZLIB m)
endif()

if(WARPSLICE_WITH_TETGEN)
  find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
  find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
  if(NOT TARGET warpslice_tetgen_library)
    add_library(warpslice_tetgen_library INTERFACE IMPORTED)
    target_include_directories(warpslice_tetgen_library SYSTEM INTERFACE ${TETGEN_INCLUDE_DIR})
    target_compile_definitions(warpslice_tetgen_library INTERFACE TETLIBRARY)
    target_link_libraries(warpslice_tetgen_library INTERFACE ${TETGEN_LIBRARY})
  endif()
endif()

if(WARPSLICE_BUILD_APPS)
  find_package(CLI11 2 CONFIG REQUIRED)
endif()

# The probe demo's GUI stack: optional, and never linked by the library.
set(WARPSLICE_PROBE_APP_ENABLED OFF)
if(WARPSLICE_BUILD_APPS AND WARPSLICE_BUILD_PROBE_APP)
  find_package(glfw3 3.3 CONFIG QUIET)
  find_package(OpenGL QUIET COMPONENTS OpenGL)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
  endif()
  if(glfw3_FOUND AND OpenGL_OpenGL_FOUND AND IMGUI_FOUND)
    set(WARPSLICE_PROBE_APP_ENABLED ON)
  else()
    message(STATUS "warpslice-probe: skipped (needs libglfw3-dev, an OpenGL library and libimgui-dev)")
  endif()
endif()

# The Python module: pybind11 and numpy from Debian, for Debian's python3; optional.
set(WARPSLICE_PYTHON_ENABLED OFF)
if(WARPSLICE_BUILD_PYTHON AND (WARPSLICE_SANITIZE OR WARPSLICE_FUZZ OR WARPSLICE_THREAD_SANITIZE))
  # Debian's python3 is not built with the sanitizers' runtimes, so it would refuse the module.
  message(STATUS "warpslice Python module: skipped in a sanitizer build")
elseif(WARPSLICE_BUILD_PYTHON)
  set(PYBIND11_FINDPYTHON ON)  # FindPython's Python::Module, not pybind11's own search
  # Debian's interpreter, where python3-numpy is, rather than whichever python3 is first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(WARPSLICE_PYTHON_ENABLED ON)
  else()
    message(STATUS "warpslice Python module: skipped (needs python3-dev and pybind11-dev)")
  endif()
endif()
# Debian's python3 looks in /usr/lib/python3/dist-packages and /usr/local/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr" OR NOT WARPSLICE_PYTHON_ENABLED)
  set(default_python_dir lib/python3/dist-packages)
else()
  set(default_python_dir ${CMAKE_INSTALL_LIBDIR}/python3.${Python_VERSION_MINOR}/dist-packages)
endif()
set(WARPSLICE_PYTHON_INSTALL_DIR ${default_python_dir} CACHE STRING
    "where cmake --install puts the warpslice package (relative to the prefix)")
