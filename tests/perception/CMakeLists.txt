losae_test(NAME aruco_detector_test SOURCES aruco_detector_test.cc
           DEPS losae::perception_core losae::perception_scenes LABEL unit)
losae_test(NAME yolo_detector_test SOURCES yolo_detector_test.cc DEPS losae::perception_core LABEL unit)
# The committed fixture is exactly what its script writes (Debian's python3-onnx).
add_test(NAME yolo_fixture_reproducible
         COMMAND sh -c "d=$(mktemp -d) && /usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/testdata/make_yolo_fixture.py' \"$d\" && for f in yolo_fixture.onnx yolo_wrong_shape.onnx yolo_fixture.names; do cmp \"$d/$f\" '${CMAKE_CURRENT_SOURCE_DIR}/testdata/'$f || exit 1; done; rm -rf \"$d\"")
set_tests_properties(yolo_fixture_reproducible PROPERTIES LABELS unit TIMEOUT 60)
losae_test(NAME grasp_test SOURCES grasp_test.cc
           DEPS losae::perception_core losae::perception_scenes LABEL unit)
losae_test(NAME localization_test SOURCES localization_test.cc
           DEPS losae::perception_core losae::perception_scenes LABEL unit)
losae_test(NAME image_io_test SOURCES image_io_test.cc DEPS losae::perception_core LABEL unit)
