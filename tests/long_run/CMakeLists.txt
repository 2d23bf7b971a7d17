# The long run (tests/long_run/long_run.cpp): ctest plays 4 cycles; scripts/long_run.sh 100 000 frames.
add_executable(warpslice_long_run long_run.cpp)
target_link_libraries(warpslice_long_run PRIVATE warpslice_scene fmt::fmt)
warpslice_set_warnings(warpslice_long_run)
add_test(NAME long_run_four_cycles COMMAND warpslice_long_run --frames 160)
set_tests_properties(long_run_four_cycles PROPERTIES TIMEOUT 300)
target_include_directories(warpslice_long_run PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
