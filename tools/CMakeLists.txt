# The `dome` command-line program: one file per subcommand under tools/dome/,
# each registering itself (tools/dome/command.hpp).
file(GLOB DOME_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dome/*.cpp)
add_executable(dome_cli ${DOME_CLI_SOURCES})
set_target_properties(dome_cli PROPERTIES OUTPUT_NAME dome RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(dome_cli PRIVATE dome)
target_compile_options(dome_cli PRIVATE -Wall -Wextra)
install(TARGETS dome_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
