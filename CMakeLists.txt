# Dome: a GPU-free inference engine for grasp pose detection networks.
# C is enabled because Debian 12's PCL/VTK config needs it (VTK::mpi).
cmake_minimum_required(VERSION 3.22)
project(dome VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(DOME_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DOME_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(DOME_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

include(GNUInstallDirs)
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(PCL 1.10 REQUIRED COMPONENTS common io kdtree search features filters)

# Sources are collected per folder so that adding a file needs no edit here.
# Files ending in _avx2.cpp / _avx512.cpp are the only ones compiled with
# ISA flags; the rest of the library targets baseline x86-64 so one binary runs
# everywhere and picks its kernels at run time (engine/isa.cpp).
set(DOME_SOURCE_DIRS engine engine/kernels models weights encoders sim detect train)
set(DOME_SOURCES)
foreach(dir ${DOME_SOURCE_DIRS})
  file(GLOB dir_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  list(APPEND DOME_SOURCES ${dir_sources})
endforeach()
include(cmake/isa_flags.cmake)
dome_apply_isa_flags("${DOME_SOURCES}")

# Public headers are included as "dome/<folder>/<file>.hpp" both here and
# after installation; in the build tree "dome" is a link to the source root.
set(DOME_BUILD_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${DOME_BUILD_INCLUDE})
if(NOT EXISTS ${DOME_BUILD_INCLUDE}/dome)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR} ${DOME_BUILD_INCLUDE}/dome SYMBOLIC)
endif()

add_library(dome SHARED ${DOME_SOURCES})
add_library(Dome::dome ALIAS dome)
set_target_properties(dome PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
target_include_directories(dome PUBLIC
  $<BUILD_INTERFACE:${DOME_BUILD_INCLUDE}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(dome SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(dome PUBLIC ${PCL_DEFINITIONS})
target_compile_options(dome PRIVATE -Wall -Wextra)
target_link_libraries(dome
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS} ${PCL_LIBRARIES}
  PRIVATE Threads::Threads ZLIB::ZLIB)
include(cmake/optional_deps.cmake OPTIONAL)
include(cmake/embree.cmake)

add_subdirectory(tools)
if(DOME_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DOME_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DOME_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/install.cmake)
