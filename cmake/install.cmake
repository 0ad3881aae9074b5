# cmake --install: the shared library, include/retex.h, retex.pc and a CMake
# package (find_package(retex) -> retex::retex). The static library stays in
# the build tree: it carries every internal symbol and needs every private
# dependency on the link line.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS retex_shared EXPORT retexTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        PUBLIC_HEADER DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT retexTargets NAMESPACE retex:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retex)
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/retexConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/retexConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retex)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/retexConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/retexConfig.cmake ${CMAKE_BINARY_DIR}/retexConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/retex)
# retex.pc finds its prefix from where it lies, so any --prefix works.
file(RELATIVE_PATH RX_PC_UP /p/${CMAKE_INSTALL_LIBDIR}/pkgconfig /p)
configure_file(${CMAKE_SOURCE_DIR}/cmake/retex.pc.in ${CMAKE_BINARY_DIR}/retex.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/retex.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
