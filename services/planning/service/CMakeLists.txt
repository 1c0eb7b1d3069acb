losae_library(NAME planning_service SOURCES planning_service.cc
              DEPS losae::planning_core losae::proto losae::grpc_status losae::logging losae::access_gate
                   gRPC::grpc++)
