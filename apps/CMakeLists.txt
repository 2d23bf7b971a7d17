add_subdirectory(warpslice)
add_subdirectory(scene)
