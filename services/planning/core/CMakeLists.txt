losae_library(NAME planning_core SOURCES instance.cc solver.cc objective.cc planner.cc
              DEPS losae::graph absl::status absl::statusor absl::strings absl::flat_hash_map)
