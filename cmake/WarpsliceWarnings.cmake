# Warnings for the project's own targets only; third-party headers come in as SYSTEM.
function(warpslice_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
endfunction()
