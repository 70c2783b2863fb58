# One GoogleTest binary per area (tests/<area>/*.cpp), registered with CTest.
# Tests that need ../shared skip with a message when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

set(DOME_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The shared data folder")
set(DOME_TEST_DATA_DIR "${CMAKE_BINARY_DIR}/test-data")
file(MAKE_DIRECTORY ${DOME_TEST_DATA_DIR})

file(GLOB DOME_TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${DOME_TEST_AREAS})
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    continue()
  endif()
  file(GLOB area_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(NOT area_sources)
    continue()
  endif()
  add_executable(test_${area} ${area_sources} ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  target_link_libraries(test_${area} PRIVATE dome GTest::gtest)
  target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${area} PRIVATE
    DOME_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DOME_SHARED_DIR="${DOME_SHARED_DIR}"
    DOME_TEST_DATA_DIR="${DOME_TEST_DATA_DIR}"
    DOME_CLI="$<TARGET_FILE:dome_cli>")
  add_dependencies(test_${area} dome_cli)
  # An area may add set-up tests and properties (tests/<area>/area.cmake).
  set(DOME_AREA_TEST_PROPERTIES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/area.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${area}/area.cmake)
  endif()
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 ${DOME_AREA_TEST_PROPERTIES})
endforeach()

# cmake --install and find_package(Dome) from a separate project.
add_test(NAME install_and_find_package
         COMMAND bash ${CMAKE_SOURCE_DIR}/tools/check_install.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/install-check)
set_tests_properties(install_and_find_package PROPERTIES TIMEOUT 600 PASS_REGULAR_EXPRESSION "score of image 0")
