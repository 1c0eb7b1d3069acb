# The robot error vocabulary: pure, for every caller of the robot.
losae_library(NAME robot_error SOURCES robot_error.cc DEPS absl::status absl::strings)
# SE3Pose conversion, shared by the client and the simulator (both link the generated protos).
losae_library(NAME spot_pose_proto SOURCES pose_proto.cc DEPS losae::geometry losae::proto)
# One client per Spot service over a shared connection, and the Robot made of them.
losae_library(NAME spot_client
              SOURCES grpc_robot.cc spot_connection.cc spot_errors.cc session_clients.cc
                      graph_nav_client.cc command_clients.cc sensing_clients.cc estop_client.cc
                      responses.cc
              DEPS losae::geometry losae::robot_error absl::status absl::statusor absl::time
              PRIVATE_DEPS losae::spot_pose_proto losae::proto losae::grpc_status losae::logging
                           gRPC::grpc++ absl::strings)
