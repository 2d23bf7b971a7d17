add_subdirectory(cli_support)
add_subdirectory(warpslice)
add_subdirectory(probe_demo)  # its GUI-free session library always; the window when GLFW, GL and ImGui are found
