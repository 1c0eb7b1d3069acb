losae_library(NAME planning_core SOURCES instance.cc solver.cc objective.cc planner.cc stop_planner.cc
              DEPS losae::graph losae::world losae::search_policy absl::status absl::statusor absl::strings
                   absl::flat_hash_map)
