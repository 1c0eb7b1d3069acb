# Generated code for the project's schema lives in one target, losae::proto, that only adapters and
# clients link. Generated sources are compiled without the project's warning flags.

file(GLOB_RECURSE LOSAE_OWN_PROTOS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}"
     CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.proto")
losae_generate_protos(OUT_SRCS own_srcs ROOT "${CMAKE_CURRENT_SOURCE_DIR}" FILES ${LOSAE_OWN_PROTOS})
# Compiled in so that reflection can describe grpc.health.v1.Health (gRPC's built-in health service
# is implemented with upb and is absent from protobuf's descriptor pool otherwise).
losae_generate_protos(OUT_SRCS health_srcs ROOT "${LOSAE_GRPC_PROTO_DIR}"
                      FILES grpc/health/v1/health.proto)

add_library(losae_proto ${own_srcs} ${health_srcs})
add_library(losae::proto ALIAS losae_proto)
target_include_directories(losae_proto SYSTEM PUBLIC "${LOSAE_PROTO_OUT}")
target_link_libraries(losae_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

# A reflection client for tests. Never link it together with gRPC::grpc++_reflection: that library
# carries its own copy of these descriptors and the two would collide in the descriptor pool.
losae_generate_protos(OUT_SRCS reflection_srcs ROOT "${LOSAE_GRPC_PROTO_DIR}"
                      FILES grpc/reflection/v1alpha/reflection.proto)
add_library(losae_reflection_client_proto ${reflection_srcs})
add_library(losae::reflection_client_proto ALIAS losae_reflection_client_proto)
target_include_directories(losae_reflection_client_proto SYSTEM PUBLIC "${LOSAE_PROTO_OUT}")
target_link_libraries(losae_reflection_client_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
