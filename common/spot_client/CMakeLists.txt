# SE3Pose conversion, shared by the client and the simulator (both link the generated protos).
losae_library(NAME spot_pose_proto SOURCES pose_proto.cc DEPS losae::geometry losae::proto)
losae_library(NAME spot_client SOURCES grpc_robot.cc
              DEPS losae::geometry absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::spot_pose_proto losae::proto losae::grpc_status losae::logging
                           gRPC::grpc++ absl::strings)
