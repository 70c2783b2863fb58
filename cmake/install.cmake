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
# Dome's trained weights (weights/shipped/*.dwt) go to <prefix>/share/dome/weights;
# weights/shipped.cpp looks there, then in the source tree.
install(DIRECTORY weights/shipped/ DESTINATION ${CMAKE_INSTALL_DATADIR}/dome/weights
  FILES_MATCHING PATTERN "*.dwt")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/weights/shipped.cpp PROPERTIES
  COMPILE_DEFINITIONS
  "DOME_INSTALLED_WEIGHTS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/dome/weights\";DOME_SOURCE_WEIGHTS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/weights/shipped\"")
