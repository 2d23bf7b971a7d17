add_subdirectory(warpslice)
