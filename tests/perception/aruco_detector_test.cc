// The aruco backend on rendered farm scenes with exact ground truth.
#include "services/perception/core/aruco_detector.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"
#include "services/perception/core/label_map.h"
#include "services/perception/testing/rendered_scene.h"

namespace losae::perception {
namespace {

using sim::SceneBox;
using testing::CameraFacing;
using testing::RenderScene;
using testing::Scene;

constexpr double kSize = 0.15;

std::unique_ptr<ArucoDetector> MakeDetector(LabelMap labels = {
                                                {3, "hammer"}, {7, "bucket"}, {11, "drill"}}) {
  absl::StatusOr<std::unique_ptr<ArucoDetector>> detector = ArucoDetector::Create(labels, {});
  EXPECT_TRUE(detector.ok()) << detector.status();
  return *std::move(detector);
}

TEST(ArucoDetectorTest, FindsEveryUnoccludedObjectAtOneToThreeMetresWithItsLabel) {
  auto detector = MakeDetector();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> range(1.0, 3.0), azimuth(0, 2 * M_PI), height(0.5, 1.1);
  int views = 0;
  for (int i = 0; i < 40; ++i) {
    const sim::Point3d base = {0, 0, i % 3 == 0 ? 0.8 : 0.0};  // on a shelf or on the ground
    const double r = range(rng), a = azimuth(rng), h = height(rng);
    const Scene scene =
        RenderScene({{"hammer", base, kSize, 3}}, CameraFacing(base, kSize, r, a, h + base.z));
    absl::StatusOr<std::vector<Detection>> found = detector->Detect(scene.view.rgb, 0.8);
    ASSERT_TRUE(found.ok()) << found.status();
    ASSERT_EQ(found->size(), 1u) << "range " << r << " azimuth " << a << " height " << h;
    EXPECT_EQ((*found)[0].label, "hammer");
    EXPECT_EQ((*found)[0].marker_id, 3);
    EXPECT_GE((*found)[0].confidence, 0.8);
    EXPECT_LE((*found)[0].confidence, 1.0);
    // The detection (the marker quads) lies on the object.
    const testing::SceneTruth truth = scene.Truth(0);
    const Box& box = (*found)[0].box;
    const Box overlap = {std::max(box.x_min, truth.box.x_min), std::max(box.y_min, truth.box.y_min),
                         std::min(box.x_max, truth.box.x_max),
                         std::min(box.y_max, truth.box.y_max)};
    EXPECT_GT(overlap.area() / box.area(), 0.95);
    ++views;
  }
  EXPECT_EQ(views, 40);
}

TEST(ArucoDetectorTest, SeveralObjectsAndTwoInstancesOfOneLabel) {
  auto detector = MakeDetector();
  const std::vector<SceneBox> boxes = {{"hammer", {2.0, -0.6, 0}, kSize, 3},
                                       {"bucket", {2.2, 0.0, 0}, kSize, 7},
                                       {"hammer", {2.0, 0.6, 0}, kSize, 3},
                                       {"unknown", {2.5, 1.2, 0}, kSize, 40}};
  const Scene scene = RenderScene(boxes, sim::CameraPose::LookAt({0, 0, 0.8}, {2.1, 0.2, 0.1}));
  absl::StatusOr<std::vector<Detection>> found = detector->Detect(scene.view.rgb, 0.8);
  ASSERT_TRUE(found.ok());
  int hammers = 0, buckets = 0;
  for (const Detection& d : *found) {
    hammers += d.label == "hammer";
    buckets += d.label == "bucket";
    EXPECT_NE(d.marker_id, 40) << "a marker missing from the label map is not an object of ours";
  }
  EXPECT_EQ(hammers, 2);
  EXPECT_EQ(buckets, 1);
  for (size_t i = 1; i < found->size(); ++i)
    EXPECT_GE((*found)[i - 1].confidence, (*found)[i].confidence);
}

TEST(ArucoDetectorTest, AMostlyOccludedMarkerIsMissedOrScoredBelowThreshold) {
  auto detector = MakeDetector();
  // A plain crate in front hides most of the drill's marker; the camera sees the drill face-on.
  const sim::Point3d drill = {2.0, 0, 0};
  const sim::CameraPose pose = sim::CameraPose::LookAt({0, 0, kSize / 2}, {2.0, 0, kSize / 2});
  for (double shift : {0.0, 0.015, 0.03}) {
    const Scene scene = RenderScene(
        {{"drill", drill, kSize, 11}, {"crate", {1.2, 0.035 + shift, 0}, 0.1, -1}}, pose);
    absl::StatusOr<std::vector<ArucoDetector::Marker>> markers =
        detector->FindMarkers(scene.view.rgb);
    ASSERT_TRUE(markers.ok());
    for (const auto& m : *markers) {
      EXPECT_LT(m.quality.confidence(), 0.8) << "shift " << shift;
    }
    absl::StatusOr<std::vector<Detection>> found = detector->Detect(scene.view.rgb, 0.8);
    ASSERT_TRUE(found.ok());
    EXPECT_TRUE(found->empty());
  }
  // Without the crate the same view finds it.
  const Scene clear = RenderScene({{"drill", drill, kSize, 11}}, pose);
  absl::StatusOr<std::vector<Detection>> found = detector->Detect(clear.view.rgb, 0.8);
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 1u);
  EXPECT_GE((*found)[0].confidence, 0.9);
}

double BestConfidence(const ArucoDetector& detector, const Scene& scene) {
  absl::StatusOr<std::vector<Detection>> found = detector.Detect(scene.view.rgb, 0.0);
  EXPECT_TRUE(found.ok());
  return found->empty() ? 0.0 : (*found)[0].confidence;
}

TEST(ArucoDetectorTest, SkewedAndDistantMarkersScoreLower) {
  // A marker only on a wall-like slab: one face, seen from ever steeper angles.
  auto detector = MakeDetector();
  const sim::Point3d base = {0, 0, 0};
  const auto face_on =
      RenderScene({{"hammer", base, kSize, 3}}, CameraFacing(base, kSize, 1.2, 0, kSize / 2));
  const auto skewed = RenderScene({{"hammer", base, kSize, 3}},
                                  CameraFacing(base, kSize, 1.2, 70 * M_PI / 180, kSize / 2));
  const auto far =
      RenderScene({{"hammer", base, kSize, 3}}, CameraFacing(base, kSize, 7.0, 0, kSize / 2));
  const double c_face = BestConfidence(*detector, face_on);
  const double c_skew = BestConfidence(*detector, skewed);
  const double c_far = BestConfidence(*detector, far);
  EXPECT_GT(c_face, 0.9);
  EXPECT_LT(c_skew, c_face);
  EXPECT_LT(c_far, c_face);
}

TEST(ArucoDetectorTest, RejectsBadConfigurationAndMaps) {
  EXPECT_FALSE(ArucoDetector::Create({}, {}).ok());
  EXPECT_FALSE(ArucoDetector::Create({{300, "x"}}, {}).ok());
  ArucoConfig bad;
  bad.min_confidence = 1.5;
  EXPECT_FALSE(ArucoDetector::Create({{1, "x"}}, bad).ok());
  auto detector = MakeDetector();
  EXPECT_EQ(detector->Labels(), (std::vector<std::string>{"bucket", "drill", "hammer"}));
  EXPECT_FALSE(detector->Detect(cv::Mat(), 0.8).ok());
}

TEST(LabelMapTest, ParsesMapsAndWorldFiles) {
  absl::StatusOr<LabelMap> map = ParseLabelMap(R"({"0": "hammer", "12": "water hose nozzle"})");
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->at(12), "water hose nozzle");
  EXPECT_TRUE(ParseLabelMap(R"({"markers": {"5": "bucket"}})").ok());
  for (const char* bad : {"[]", "{}", R"({"x": "a"})", R"({"250": "a"})", R"({"-1": "a"})",
                          R"({"3": ""})", R"({"3": 4})", "not json"}) {
    absl::StatusOr<LabelMap> parsed = ParseLabelMap(bad);
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument) << bad;
  }
  absl::StatusOr<LabelMap> world = LoadLabelMapFile(LOSAE_SOURCE_DIR "/tools/worlds/tiny.json");
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ(world->at(0), "hammer");
  // The trial targets get the top of the dictionary: tiny's are "nails" then "bucket".
  EXPECT_EQ(world->at(249), "nails");
  EXPECT_EQ(world->at(248), "bucket");
  EXPECT_EQ(LoadLabelMapFile("/nonexistent.json").status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace losae::perception
