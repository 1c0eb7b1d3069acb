losae_library(NAME orchestrator_service SOURCES orchestrator_service.cc find_request.cc
              DEPS losae::orchestrator_core losae::access_gate losae::proto gRPC::grpc++ prometheus-cpp::core
              PRIVATE_DEPS losae::grpc_status losae::logging losae::label_text losae::planning_core losae::map_picture absl::strings
                           absl::str_format)
