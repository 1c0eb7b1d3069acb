find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs aruco dnn)
find_package(Eigen3 REQUIRED NO_MODULE)
losae_library(NAME perception_core
              SOURCES types.cc image_io.cc label_map.cc aruco_detector.cc yolo_detector.cc
                      detector_factory.cc localization.cc segmentation.cc grasp.cc
              DEPS losae::geometry absl::status absl::statusor absl::strings opencv_core
              PRIVATE_DEPS losae::world opencv_imgproc opencv_imgcodecs opencv_aruco opencv_dnn
                           Eigen3::Eigen absl::str_format nlohmann_json::nlohmann_json)
target_include_directories(losae_perception_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
