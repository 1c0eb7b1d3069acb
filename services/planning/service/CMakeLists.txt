losae_library(NAME planning_service SOURCES planning_service.cc
              DEPS losae::planning_core losae::proto losae::grpc_status losae::logging gRPC::grpc++)
