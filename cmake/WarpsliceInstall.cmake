# Installs headers, libraries and an exported CMake package: find_package(warpslice) then link
# warpslice::core, warpslice::io, warpslice::meshing, warpslice::models, warpslice::modalities or
# the umbrella warpslice::warpslice.
include(CMakePackageConfigHelpers)

set(warpslice_install_targets warpslice_elements warpslice_core warpslice_io warpslice_meshing warpslice_models
    warpslice_modalities warpslice)
if(WARPSLICE_WITH_TETGEN)
  list(APPEND warpslice_install_targets warpslice_tetgen)
endif()

install(TARGETS ${warpslice_install_targets}
        EXPORT warpsliceTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

foreach(folder elements core core/io core/meshing models modalities)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
if(WARPSLICE_WITH_TETGEN)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/core/tetgen/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()

set(warpslice_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/warpslice)
install(EXPORT warpsliceTargets NAMESPACE warpslice:: DESTINATION ${warpslice_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/warpsliceConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/warpsliceConfig.cmake
                              INSTALL_DESTINATION ${warpslice_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/warpsliceConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/warpsliceConfig.cmake ${PROJECT_BINARY_DIR}/warpsliceConfigVersion.cmake
        DESTINATION ${warpslice_cmake_dir})
