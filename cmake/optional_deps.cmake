# Dependencies of the importers (weights/import_*.cpp): protobuf for Caffe and
# ONNX (cmake/protobuf.cmake), tinyxml2 for OpenVINO IR.
include(${CMAKE_CURRENT_LIST_DIR}/protobuf.cmake)
find_package(tinyxml2 REQUIRED)
target_sources(dome PRIVATE ${DOME_PROTO_SOURCES})
target_include_directories(dome PRIVATE ${DOME_PROTO_OUT})
target_link_libraries(dome PRIVATE protobuf::libprotobuf tinyxml2::tinyxml2)
