losae_test(NAME spot_proto_facts_test SOURCES spot_proto_facts_test.cc LABEL unit
           DEPS losae::proto protobuf::libprotobuf nlohmann_json::nlohmann_json)
losae_test(NAME spot_wire_compat_test SOURCES wire_compat_test.cc LABEL unit
           DEPS losae::proto protobuf::libprotobuf)
find_package(OpenCV REQUIRED COMPONENTS core imgproc aruco imgcodecs)
losae_test(NAME renderer_test SOURCES renderer_test.cc LABEL unit
           DEPS losae::sim_render opencv_aruco opencv_imgcodecs)
losae_test(NAME sim_robot_test SOURCES sim_robot_test.cc LABEL unit
           DEPS losae::sim_core losae::world opencv_aruco opencv_imgproc)
losae_test(NAME spot_client_sim_test SOURCES spot_client_sim_test.cc LABEL integration TIMEOUT 180
           DEPS losae::spot_client losae::test_support losae::proto losae::world opencv_aruco
                opencv_imgproc opencv_imgcodecs)
target_compile_definitions(spot_client_sim_test PRIVATE LOSAE_SPOT_SIM="$<TARGET_FILE:losae-spot-sim>")
add_dependencies(spot_client_sim_test losae-spot-sim)
losae_test(NAME robot_error_test SOURCES robot_error_test.cc LABEL unit
           DEPS losae::spot_client losae::proto)
losae_test(NAME spot_responses_test SOURCES spot_responses_test.cc LABEL unit
           DEPS losae::spot_client losae::spot_pose_proto losae::proto)
losae_test(NAME sdk_flows_test SOURCES sdk_flows_test.cc LABEL e2e TIMEOUT 180
           DEPS losae::test_support losae::proto losae::geometry opencv_aruco opencv_imgproc
                opencv_imgcodecs)
target_compile_definitions(sdk_flows_test PRIVATE LOSAE_SPOT_SIM="$<TARGET_FILE:losae-spot-sim>")
add_dependencies(sdk_flows_test losae-spot-sim)
