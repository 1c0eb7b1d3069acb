# FindObject's request checks: what the wire may bring, fuzzed on their own.
losae_library(NAME find_request SOURCES find_request.cc
              DEPS losae::proto absl::status
              PRIVATE_DEPS losae::grpc_status losae::label_text losae::planning_core losae::search_policy
                           absl::strings)
losae_library(NAME orchestrator_service SOURCES orchestrator_service.cc
              DEPS losae::find_request losae::orchestrator_core losae::access_gate losae::proto gRPC::grpc++ prometheus-cpp::core
              PRIVATE_DEPS losae::grpc_status losae::logging losae::label_text losae::planning_core losae::map_picture absl::strings
                           absl::str_format)
