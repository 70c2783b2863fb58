# Embree 3 (Debian's libembree-dev) for the simulated depth camera in sim/.
# Linked privately: only sim/depth_camera.cpp includes <embree3/rtcore.h>.
find_path(EMBREE3_INCLUDE_DIR embree3/rtcore.h)
find_library(EMBREE3_LIBRARY NAMES embree3)
if(NOT EMBREE3_INCLUDE_DIR OR NOT EMBREE3_LIBRARY)
  message(FATAL_ERROR "Embree 3 not found: install libembree-dev (tools/install-deps.sh)")
endif()
target_include_directories(dome SYSTEM PRIVATE ${EMBREE3_INCLUDE_DIR})
target_link_libraries(dome PRIVATE ${EMBREE3_LIBRARY})
message(STATUS "Embree 3: ${EMBREE3_LIBRARY}")
