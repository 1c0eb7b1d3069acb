# The split of a search between robots: pure.
losae_library(NAME fleet_split SOURCES fleet_split.cc
              DEPS losae::world losae::search_policy absl::status absl::statusor
              PRIVATE_DEPS absl::strings)
# One fleet search over the robots' orchestrators, and their gRPC client.
losae_library(NAME fleet_core SOURCES fleet_search.cc fleet_explore.cc grpc_orchestrator.cc
              DEPS losae::fleet_split losae::orchestrator_core losae::channel losae::proto
                   absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::logging losae::grpc_status gRPC::grpc++ absl::strings absl::str_format)
