losae_library(NAME search_policy
              SOURCES search_policy.cc time_left.cc look_plan.cc search_spec.cc belief.cc
                      distance_oracle.cc offline_episode.cc calibration.cc
                      time_learning.cc outcome.cc confirmation.cc
              DEPS losae::geometry losae::graph losae::world absl::status absl::statusor
              PRIVATE_DEPS absl::strings)
