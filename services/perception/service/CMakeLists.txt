# Detect and SegmentAndGrasp requests through decoding, detection, segmentation and the grasp:
# what the wire may bring, fuzzed on their own.
losae_library(NAME perception_requests SOURCES perception_requests.cc
              DEPS losae::perception_core losae::proto absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::pose_v1 absl::strings)
losae_library(NAME perception_service SOURCES perception_service.cc
              DEPS losae::perception_requests losae::perception_core losae::proto losae::access_gate
                   gRPC::grpc++
              PRIVATE_DEPS losae::grpc_status losae::pose_v1 absl::time)
