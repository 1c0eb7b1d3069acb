# The operator CLI. Each subcommand group lives in its own file; main.cc only dispatches.
losae_library(NAME cli_common SOURCES command.cc DEPS losae::config absl::statusor)
losae_library(NAME cli_world SOURCES world_command.cc
              DEPS losae::cli_common losae::world losae::config absl::status absl::strings
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
losae_library(NAME cli_plan SOURCES plan_command.cc
              DEPS losae::cli_common losae::channel losae::world losae::config losae::planning_service losae::grpc_status
                   losae::map_picture
                   losae::proto gRPC::grpc++ absl::strings absl::time
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
losae_library(NAME cli_score SOURCES score_command.cc
              DEPS losae::cli_common losae::channel losae::world losae::config losae::reasoning_core losae::grpc_status
                   losae::proto gRPC::grpc++ absl::strings absl::time
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
losae_library(NAME cli_robot SOURCES robot_command.cc
              DEPS losae::cli_common losae::spot_client losae::config
              PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_imgcodecs opencv_imgproc)
target_include_directories(losae_cli_robot SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
losae_library(NAME cli_detect SOURCES detect_command.cc
              DEPS losae::cli_common losae::channel losae::perception_service losae::config
              PRIVATE_DEPS losae::grpc_status nlohmann_json::nlohmann_json opencv_imgcodecs
                           opencv_imgproc absl::str_format)
losae_library(NAME cli_live_line SOURCES live_line.cc DEPS losae::proto absl::str_format)
losae_library(NAME cli_orchestrator SOURCES orchestrator_command.cc episode_plot.cc
              DEPS losae::cli_common losae::config losae::world losae::proto gRPC::grpc++
                   losae::sim_requests losae::cli_live_line
              PRIVATE_DEPS losae::channel losae::grpc_status losae::map_picture absl::str_format)
losae_executable(NAME losae INSTALL SOURCES main.cc
                 DEPS losae::cli_world losae::cli_plan losae::cli_score losae::cli_robot
                      losae::cli_detect losae::cli_orchestrator)
