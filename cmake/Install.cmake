# `cmake --install` puts the library, headers, CLI and a package config in place, so another
# project can find_package(armctl) and link armctl::armctl (every module) or one module's
# target, armctl::armctl_<module>.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS armctl ${ARMCTL_MODULE_TARGETS} EXPORT armctlTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS armctl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/armctl DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT armctlTargets NAMESPACE armctl:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)

configure_package_config_file(cmake/armctlConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/armctlConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/armctlConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armctlConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/armctlConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/armctlDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/armctl)
