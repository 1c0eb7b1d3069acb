losae_test(NAME aruco_detector_test SOURCES aruco_detector_test.cc
           DEPS losae::perception_core losae::perception_scenes LABEL unit)
