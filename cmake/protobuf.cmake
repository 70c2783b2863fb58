# Protobuf schemas of the Caffe and ONNX importers (weights/proto/*.proto),
# compiled with protoc at build time into the build tree. The generated
# sources join the dome library; their headers are private to it.
find_package(Protobuf REQUIRED)
set(DOME_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/proto)
file(MAKE_DIRECTORY ${DOME_PROTO_OUT})
set(DOME_PROTO_SOURCES)
foreach(name dome_caffe dome_onnx)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/weights/proto/${name}.proto)
  add_custom_command(
    OUTPUT ${DOME_PROTO_OUT}/${name}.pb.cc ${DOME_PROTO_OUT}/${name}.pb.h
    COMMAND protobuf::protoc --cpp_out=${DOME_PROTO_OUT} -I ${CMAKE_CURRENT_SOURCE_DIR}/weights/proto ${src}
    DEPENDS ${src} protobuf::protoc
    COMMENT "protoc ${name}.proto"
    VERBATIM)
  list(APPEND DOME_PROTO_SOURCES ${DOME_PROTO_OUT}/${name}.pb.cc)
endforeach()
# A target other directories (fuzz/) can depend on to get the files generated.
add_custom_target(dome_proto_gen DEPENDS ${DOME_PROTO_SOURCES})
# Generated code is not ours to warn about.
set_source_files_properties(${DOME_PROTO_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
