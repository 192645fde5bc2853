# cmake --install: the libraries, the public headers, the agronav program,
# the shipped models and configs, an exported CMake package
# (find_package(agronav): agronav::agronav, agronav::core, agronav::nn,
# agronav::models, agronav::tools) and pkg-config files (agronav, agronav-core).
include(CMakePackageConfigHelpers)

install(TARGETS agronav_core agronav_nn agronav agronav_models agronav_tools EXPORT agronavTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS agronav_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The program's commands other than run; it finds them by its run path.
install(TARGETS agronav_cli_tools LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/agronav DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# DefaultModelPath() looks in bin/../share/agronav/models.
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/agronav/models FILES_MATCHING PATTERN "*.agronav" PATTERN "*.md")
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/agronav/configs)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/agronav)
install(EXPORT agronavTargets NAMESPACE agronav:: DESTINATION ${config_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/agronavConfig.cmake.in ${PROJECT_BINARY_DIR}/agronavConfig.cmake
                              INSTALL_DESTINATION ${config_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/agronavConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/agronavConfig.cmake ${PROJECT_BINARY_DIR}/agronavConfigVersion.cmake
        DESTINATION ${config_dir})

foreach(pc agronav agronav-core)
  configure_file(${PROJECT_SOURCE_DIR}/cmake/${pc}.pc.in ${PROJECT_BINARY_DIR}/${pc}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()
