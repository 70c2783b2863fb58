# libFuzzer targets for the importers and the native weight-file loader.
# Built with clang by tools/fuzz.sh (into build-fuzz/); each target links a
# sanitizer-instrumented static copy of only the sources it needs.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DOME_BUILD_FUZZ needs clang (CC=clang CXX=clang++); use tools/fuzz.sh")
endif()
set(DOME_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1)

file(GLOB fuzz_core_sources CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/weights/*.cpp ${CMAKE_SOURCE_DIR}/models/*.cpp)
list(APPEND fuzz_core_sources ${CMAKE_SOURCE_DIR}/engine/model_desc.cpp ${CMAKE_SOURCE_DIR}/engine/tensor.cpp)
add_library(dome_fuzz_core STATIC ${fuzz_core_sources} ${DOME_PROTO_SOURCES})
add_dependencies(dome_fuzz_core dome_proto_gen)
target_compile_options(dome_fuzz_core PRIVATE ${DOME_FUZZ_FLAGS})
target_include_directories(dome_fuzz_core PUBLIC ${DOME_BUILD_INCLUDE} ${DOME_PROTO_OUT})
target_link_libraries(dome_fuzz_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ZLIB::ZLIB
  protobuf::libprotobuf tinyxml2::tinyxml2 Threads::Threads)

foreach(target weight_file gpd caffe onnx openvino)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE ${DOME_FUZZ_FLAGS})
  target_link_libraries(fuzz_${target} PRIVATE dome_fuzz_core -fsanitize=fuzzer,address,undefined)
endforeach()
