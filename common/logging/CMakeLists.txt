losae_library(NAME logging SOURCES log.cc
              DEPS absl::strings absl::time absl::synchronization
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
