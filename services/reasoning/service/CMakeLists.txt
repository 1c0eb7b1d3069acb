losae_library(NAME reasoning_service SOURCES reasoning_service.cc prometheus_observer.cc
              DEPS losae::reasoning_core losae::proto losae::grpc_status losae::logging
                   losae::access_gate gRPC::grpc++ prometheus-cpp::core)
