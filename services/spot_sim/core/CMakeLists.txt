losae_library(NAME sim_core SOURCES sim_robot.cc sim_access.cc sim_estop.cc
              DEPS losae::world losae::sim_render absl::status absl::statusor absl::strings
                   absl::time absl::str_format)
