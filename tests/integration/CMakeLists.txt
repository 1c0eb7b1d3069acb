# A small service used only to exercise the shared server runtime over real gRPC.
losae_generate_protos(OUT_SRCS echo_srcs ROOT "${CMAKE_CURRENT_SOURCE_DIR}/proto"
                      FILES losae/testing/echo.proto)
add_library(losae_testing_echo_proto ${echo_srcs})
target_include_directories(losae_testing_echo_proto SYSTEM PUBLIC "${LOSAE_PROTO_OUT}")
target_link_libraries(losae_testing_echo_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)

losae_executable(NAME losae-runtime-test-server SOURCES runtime_test_server.cc
                 DEPS losae::runtime losae::access_gate losae_testing_echo_proto)

losae_test(NAME runtime_integration_test SOURCES runtime_test.cc LABEL integration TIMEOUT 120
           DEPS losae::test_support losae::reflection_client_proto losae_testing_echo_proto
                losae::proto protobuf::libprotobuf)
target_compile_definitions(runtime_integration_test PRIVATE
  LOSAE_RUNTIME_TEST_SERVER="$<TARGET_FILE:losae-runtime-test-server>"
  LOSAE_HEALTH_PROBE="$<TARGET_FILE:losae-health-probe>")
add_dependencies(runtime_integration_test losae-runtime-test-server losae-health-probe)

losae_test(NAME planning_service_test SOURCES planning_service_test.cc LABEL integration
           DEPS losae::test_support losae::proto)
target_compile_definitions(planning_service_test PRIVATE
  LOSAE_PLANNING="$<TARGET_FILE:losae-planning>" LOSAE_HEALTH_PROBE="$<TARGET_FILE:losae-health-probe>")
add_dependencies(planning_service_test losae-planning losae-health-probe)

losae_test(NAME reasoning_service_test SOURCES reasoning_service_test.cc LABEL integration
           TIMEOUT 240 DEPS losae::test_support losae::proto nlohmann_json::nlohmann_json)
target_compile_definitions(reasoning_service_test PRIVATE
  LOSAE_REASONING="$<TARGET_FILE:losae-reasoning>" LOSAE_FAKE_LLM="$<TARGET_FILE:losae-fake-llm>")
add_dependencies(reasoning_service_test losae-reasoning losae-fake-llm)

losae_test(NAME perception_service_test SOURCES perception_service_test.cc LABEL integration
           DEPS losae::test_support losae::proto losae::pose_v1 losae::perception_core losae::perception_scenes
                opencv_imgcodecs)
target_compile_definitions(perception_service_test PRIVATE
  LOSAE_PERCEPTION="$<TARGET_FILE:losae-perception>")
add_dependencies(perception_service_test losae-perception)
