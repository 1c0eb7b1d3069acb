losae_library(NAME graph SOURCES graph.cc DEPS absl::status absl::statusor absl::strings absl::flat_hash_map)
losae_library(NAME world SOURCES world.cc
              DEPS losae::graph absl::status absl::statusor absl::strings
              PRIVATE_DEPS nlohmann_json::nlohmann_json)
