losae_library(NAME spot_client SOURCES grpc_robot.cc
              DEPS losae::geometry absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::proto losae::grpc_status losae::logging gRPC::grpc++ absl::strings)
