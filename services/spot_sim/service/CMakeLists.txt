find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
losae_library(NAME sim_service SOURCES sim_services.cc
              DEPS losae::sim_core losae::runtime losae::access_gate losae::proto gRPC::grpc++
              PRIVATE_DEPS losae::geometry losae::spot_pose_proto losae::grpc_status opencv_imgcodecs opencv_imgproc)
