losae_library(NAME logging SOURCES log.cc
              DEPS absl::status absl::statusor absl::strings absl::time
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
