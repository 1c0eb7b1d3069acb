# Page tokens of the list calls: pure, and fuzzed on their own.
losae_library(NAME page_token SOURCES page_token.cc DEPS absl::status absl::statusor absl::strings
              absl::str_format)
# What a stop's frames say about the memory (sightings, misses): pure.
losae_library(NAME memory_update SOURCES memory_update.cc DEPS losae::geometry absl::status)
losae_library(NAME orchestrator_core
              SOURCES object_memory.cc episode_store.cc grpc_clients.cc robot_session.cc odometer.cc explorer.cc
                      episode_config.cc episode_events.cc service_requests.cc stop_scan.cc target_grasp.cc
                      episode_runner.cc target_resolution.cc learned_store.cc episode_listing.cc
              DEPS losae::page_token losae::memory_update losae::channel losae::store losae::spot_client losae::world losae::geometry losae::proto
                   losae::search_policy
                   absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::planning_core losae::logging losae::grpc_status losae::pose_v1 gRPC::grpc++ absl::strings
                           absl::str_format)
