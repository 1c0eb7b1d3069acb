find_package(OpenCV REQUIRED COMPONENTS core imgproc aruco)
losae_library(NAME sim_render SOURCES renderer.cc DEPS opencv_core PRIVATE_DEPS opencv_imgproc opencv_aruco)
target_include_directories(losae_sim_render SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
