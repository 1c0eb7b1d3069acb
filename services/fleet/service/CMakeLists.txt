losae_library(NAME fleet_service SOURCES fleet_service.cc
              DEPS losae::fleet_core losae::orchestrator_core losae::find_request losae::access_gate
                   losae::proto gRPC::grpc++
              PRIVATE_DEPS losae::grpc_status losae::logging absl::strings absl::str_format)
