find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
losae_library(NAME eval_core SOURCES evaluation.cc
              DEPS losae::world absl::status absl::statusor
              PRIVATE_DEPS losae::planning_core nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc
                           absl::strings absl::str_format)
target_include_directories(losae_eval_core SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
losae_executable(NAME losae-eval INSTALL SOURCES main.cc
                 DEPS losae::eval_core losae::sim_requests losae::channel losae::config losae::world losae::reasoning_core losae::search_policy losae::proto gRPC::grpc++
                      absl::str_format)
