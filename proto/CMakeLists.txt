# The wire contract: generated protobuf and gRPC code in one library, pcm_proto, so the server and
# the client stay thin (core/ never links it).
set(PCM_PROTOS pcm/v1/point_cloud.proto grpc/health/v1/health.proto)
set(PCM_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(PCM_PROTO_SOURCES)
foreach(proto ${PCM_PROTOS})
  string(REGEX REPLACE "\\.proto$" "" stem ${proto})
  set(outputs ${PCM_PROTO_OUT}/${stem}.pb.cc ${PCM_PROTO_OUT}/${stem}.pb.h
              ${PCM_PROTO_OUT}/${stem}.grpc.pb.cc ${PCM_PROTO_OUT}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${PCM_PROTOC} --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${PCM_PROTO_OUT}
            --grpc_out=${PCM_PROTO_OUT} --plugin=protoc-gen-grpc=${PCM_GRPC_CPP_PLUGIN} ${proto}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${proto}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND PCM_PROTO_SOURCES ${PCM_PROTO_OUT}/${stem}.pb.cc ${PCM_PROTO_OUT}/${stem}.grpc.pb.cc)
endforeach()

add_library(pcm_proto STATIC ${PCM_PROTO_SOURCES})
# Generated code: include it as a system directory so its warnings are not ours.
target_include_directories(pcm_proto SYSTEM PUBLIC ${PCM_PROTO_OUT})
target_link_libraries(pcm_proto PUBLIC ${PCM_GRPC_LIBRARIES} protobuf::libprotobuf)
