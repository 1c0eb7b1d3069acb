# The operator CLI. Each subcommand group lives in its own file; main.cc only dispatches.
losae_library(NAME cli_world SOURCES world_command.cc
              DEPS losae::world losae::config absl::status absl::strings
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
losae_executable(NAME losae SOURCES main.cc DEPS losae::cli_world)
