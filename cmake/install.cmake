# cmake --install: the shared library, the public headers under include/dome/
# and an exported package, so that other projects can find_package(Dome) and
# link Dome::dome.
include(CMakePackageConfigHelpers)
install(TARGETS dome EXPORT DomeTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir ${DOME_SOURCE_DIRS})
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dome/${dir}
    FILES_MATCHING PATTERN "*.hpp" PATTERN "kernels" EXCLUDE)
endforeach()
install(EXPORT DomeTargets NAMESPACE Dome:: FILE DomeTargets.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Dome)
configure_package_config_file(cmake/DomeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/DomeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Dome)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/DomeConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/DomeConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/DomeConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Dome)
