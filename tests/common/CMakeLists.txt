losae_test(NAME graph_test SOURCES graph_test.cc DEPS losae::graph LABEL unit)
losae_test(NAME world_test SOURCES world_test.cc DEPS losae::world nlohmann_json::nlohmann_json
           LABEL unit)
losae_test(NAME flags_test SOURCES flags_test.cc DEPS losae::config LABEL unit)
losae_test(NAME log_test SOURCES log_test.cc DEPS losae::logging nlohmann_json::nlohmann_json
           LABEL unit)
losae_test(NAME grpc_status_test SOURCES grpc_status_test.cc DEPS losae::grpc_status losae::proto
           LABEL unit)
losae_test(NAME server_options_test SOURCES server_options_test.cc DEPS losae::runtime LABEL unit)
losae_test(NAME access_test SOURCES access_test.cc DEPS losae::security LABEL unit)
losae_test(NAME search_policy_test SOURCES search_policy_test.cc DEPS losae::search_policy LABEL unit)
losae_test(NAME confirmation_test SOURCES confirmation_test.cc DEPS losae::search_policy LABEL unit)
losae_test(NAME time_left_test SOURCES time_left_test.cc DEPS losae::search_policy LABEL unit)
losae_test(NAME search_session_test SOURCES search_session_test.cc DEPS losae::search_policy LABEL unit)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
losae_test(NAME map_picture_test SOURCES map_picture_test.cc
           DEPS losae::map_picture opencv_imgcodecs opencv_core LABEL unit)
target_include_directories(map_picture_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
losae_test(NAME learning_test SOURCES learning_test.cc DEPS losae::search_policy LABEL unit)
