find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
losae_library(NAME map_picture SOURCES map_picture.cc
              DEPS losae::world losae::proto absl::status absl::statusor
              PRIVATE_DEPS opencv_imgcodecs opencv_imgproc absl::strings absl::str_format)
target_include_directories(losae_map_picture SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
