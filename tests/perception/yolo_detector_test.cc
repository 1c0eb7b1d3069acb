// The yolo backend on the committed fixture (testdata/make_yolo_fixture.py says what it encodes).
#include "services/perception/core/yolo_detector.h"

#include <fstream>

#include "gtest/gtest.h"
#include "services/perception/core/detector_factory.h"

namespace losae::perception {
namespace {

const std::string kData = LOSAE_SOURCE_DIR "/tests/perception/testdata/";

YoloConfig FixtureConfig() {
  YoloConfig config;
  config.model_path = kData + "yolo_fixture.onnx";
  config.class_names_path = kData + "yolo_fixture.names";
  return config;
}

std::unique_ptr<YoloDetector> Fixture() {
  absl::StatusOr<std::unique_ptr<YoloDetector>> detector = YoloDetector::Create(FixtureConfig());
  EXPECT_TRUE(detector.ok()) << detector.status();
  return detector.ok() ? *std::move(detector) : nullptr;
}

void ExpectBox(const Box& box, double x_min, double y_min, double x_max, double y_max) {
  EXPECT_NEAR(box.x_min, x_min, 1e-3);
  EXPECT_NEAR(box.y_min, y_min, 1e-3);
  EXPECT_NEAR(box.x_max, x_max, 1e-3);
  EXPECT_NEAR(box.y_max, y_max, 1e-3);
}

TEST(LetterboxTest, MatchesUltralytics) {
  const Letterbox wide = ComputeLetterbox(1280, 720, 640);
  EXPECT_DOUBLE_EQ(wide.scale, 0.5);
  EXPECT_DOUBLE_EQ(wide.pad_x, 0);
  EXPECT_DOUBLE_EQ(wide.pad_y, 140);
  const Letterbox tall = ComputeLetterbox(480, 640, 640);
  EXPECT_DOUBLE_EQ(tall.scale, 1.0);
  EXPECT_DOUBLE_EQ(tall.pad_x, 80);
  EXPECT_DOUBLE_EQ(tall.pad_y, 0);
}

TEST(YoloDetectorTest, ReturnsTheFixtureBoxesInOriginalImageCoordinates) {
  auto detector = Fixture();
  ASSERT_NE(detector, nullptr);
  EXPECT_EQ(detector->Labels(), (std::vector<std::string>{"bucket", "hose", "shovel"}));
  // 1280×720 → scale 0.5, 140 rows of padding above: x = 2 u, y = 2 (v − 140).
  const cv::Mat gray(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  absl::StatusOr<std::vector<Detection>> found = detector->Detect(gray, 0.8);
  ASSERT_TRUE(found.ok()) << found.status();
  ASSERT_EQ(found->size(), 3u);
  // Most confident first: bucket 0.95 (its 0.90 twin suppressed), shovel 0.92 (overlaps the
  // bucket but is another class), hose 0.85. The 0.50 hose is below 0.8, and the 0.81 bucket
  // (v 85..115) lies wholly in the padding, outside the picture.
  EXPECT_EQ((*found)[0].label, "bucket");
  EXPECT_NEAR((*found)[0].confidence, 0.95, 1e-6);
  ExpectBox((*found)[0].box, 300, 240, 500, 400);  // cx 200 cy 300 w 100 h 80
  EXPECT_EQ((*found)[1].label, "shovel");
  ExpectBox((*found)[1].box, 320, 240, 520, 400);  // cx 210
  EXPECT_EQ((*found)[2].label, "hose");
  ExpectBox((*found)[2].box, 840, 000, 960, 240);  // cx 450 cy 200 w 60 h 120

  // 640×480 → scale 1, 80 rows of padding: the small bucket is now in the picture at v − 80.
  absl::StatusOr<std::vector<Detection>> vga =
      detector->Detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(128, 128, 128)), 0.8);
  ASSERT_TRUE(vga.ok());
  ASSERT_EQ(vga->size(), 4u);
  EXPECT_EQ((*vga)[3].label, "bucket");
  EXPECT_NEAR((*vga)[3].confidence, 0.81, 1e-6);
  ExpectBox((*vga)[3].box, 585, 5, 615, 35);
  ExpectBox((*vga)[0].box, 150, 180, 250, 260);
}

TEST(YoloDetectorTest, ThresholdAndPaddingOnlyBoxes) {
  auto detector = Fixture();
  ASSERT_NE(detector, nullptr);
  const cv::Mat square(640, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  absl::StatusOr<std::vector<Detection>> all = detector->Detect(square, 0.4);
  ASSERT_TRUE(all.ok());
  // No padding at 640×640: the 0.50 hose and the 0.6 shovel (black image) now pass; the twin
  // bucket is still suppressed. 6 in all.
  EXPECT_EQ(all->size(), 6u);
}

TEST(YoloDetectorTest, PixelsReachTheNetworkAsRgbInZeroToOne) {
  auto detector = Fixture();
  ASSERT_NE(detector, nullptr);
  auto has_small_shovel = [&](const cv::Scalar& colour) {
    absl::StatusOr<std::vector<Detection>> found =
        detector->Detect(cv::Mat(640, 640, CV_8UC3, colour), 0.8);
    EXPECT_TRUE(found.ok());
    for (const Detection& d : *found) {
      if (d.label == "shovel" && d.box.x_min < 100) return true;
    }
    return false;
  };
  EXPECT_TRUE(has_small_shovel(cv::Scalar(255, 0, 0)));   // red in RGB: 0.6 + 0.3
  EXPECT_FALSE(has_small_shovel(cv::Scalar(0, 0, 255)));  // blue: 0.6
}

TEST(YoloDetectorTest, RejectsIncompatibleModelsClearly) {
  YoloConfig wrong = FixtureConfig();
  wrong.model_path = kData + "yolo_wrong_shape.onnx";
  absl::StatusOr<std::unique_ptr<YoloDetector>> shape = YoloDetector::Create(wrong);
  ASSERT_FALSE(shape.ok());
  EXPECT_EQ(shape.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(shape.status().message().find("[1, 56]"), std::string::npos) << shape.status();

  const std::string names = ::testing::TempDir() + "/four.names";
  std::ofstream(names) << "a\nb\nc\nd\n";
  YoloConfig mismatch = FixtureConfig();
  mismatch.class_names_path = names;
  absl::StatusOr<std::unique_ptr<YoloDetector>> count = YoloDetector::Create(mismatch);
  ASSERT_FALSE(count.ok());
  EXPECT_NE(count.status().message().find("3 classes"), std::string::npos) << count.status();

  YoloConfig missing = FixtureConfig();
  missing.model_path = kData + "no_such_model.onnx";
  EXPECT_EQ(YoloDetector::Create(missing).status().code(), absl::StatusCode::kNotFound);

  const std::string garbage = ::testing::TempDir() + "/garbage.onnx";
  std::ofstream(garbage) << "this is not a protobuf";
  YoloConfig broken = FixtureConfig();
  broken.model_path = garbage;
  EXPECT_EQ(YoloDetector::Create(broken).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(DetectorFactoryTest, ChoosesByNameAndValidates) {
  DetectorConfig config;
  config.detector = "yolo";
  config.yolo = FixtureConfig();
  absl::StatusOr<std::unique_ptr<Detector>> yolo = CreateDetector(config);
  ASSERT_TRUE(yolo.ok()) << yolo.status();
  EXPECT_EQ((*yolo)->name(), "yolo");
  config.detector = "aruco";
  EXPECT_FALSE(CreateDetector(config).ok());  // no label map
  config.label_map_path = LOSAE_SOURCE_DIR "/tools/worlds/campus_farm.json";
  absl::StatusOr<std::unique_ptr<Detector>> aruco = CreateDetector(config);
  ASSERT_TRUE(aruco.ok()) << aruco.status();
  EXPECT_EQ((*aruco)->name(), "aruco");
  config.detector = "sam";
  EXPECT_NE(CreateDetector(config).status().message().find("aruco, yolo"), std::string::npos);
}

}  // namespace
}  // namespace losae::perception
