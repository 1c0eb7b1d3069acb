losae_library(NAME perception_service SOURCES perception_service.cc perception_requests.cc
              DEPS losae::perception_core losae::proto gRPC::grpc++
              PRIVATE_DEPS losae::grpc_status losae::pose_v1 absl::time)
