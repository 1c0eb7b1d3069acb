// 3-D localisation against the renderer's exact geometry, with realistic depth noise and holes.
#include "services/perception/core/localization.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"
#include "services/perception/core/aruco_detector.h"
#include "services/perception/testing/rendered_scene.h"

namespace losae::perception {
namespace {

double Distance(const geometry::Vec3& a, const geometry::Vec3& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) +
                   (a.z - b.z) * (a.z - b.z));
}

TEST(LocalizationTest, DetectedObjectsAreLocatedWithinThreeCentimetresAtOneToThreeMetres) {
  auto detector = *ArucoDetector::Create({{5, "bucket"}}, {});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> range(1.0, 3.0), azimuth(0, 2 * M_PI), height(0.5, 1.1);
  std::vector<double> errors;
  for (int i = 0; i < 30; ++i) {
    const sim::Point3d base = {1.0, -2.0, i % 4 == 0 ? 0.8 : 0.0};
    testing::Scene scene = testing::RenderScene(
        {{"bucket", base, 0.15, 5}},
        testing::CameraFacing(base, 0.15, range(rng), azimuth(rng), height(rng) + base.z));
    testing::CorruptDepth(&scene.view.depth_mm, 0.05, 0.002, 0.002, static_cast<uint64_t>(i));
    absl::StatusOr<std::vector<Detection>> found = detector->Detect(scene.view.rgb, 0.8);
    ASSERT_TRUE(found.ok());
    ASSERT_EQ(found->size(), 1u);
    const testing::SceneTruth truth = scene.Truth(0, &(*found)[0].box);
    absl::StatusOr<Localization> where = Localize((*found)[0].box, scene.Camera(), {});
    ASSERT_TRUE(where.ok()) << where.status();
    ASSERT_TRUE(where->map.has_value());
    errors.push_back(Distance(*where->map, truth.surface_map));
    // The map position is the camera position carried through the pose.
    EXPECT_LT(Distance(scene.Camera().map_T_camera->Apply(where->camera), *where->map), 1e-9);
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.03) << "median error";
  EXPECT_LT(errors.back(), 0.08) << "worst error";
}

TEST(LocalizationTest, IgnoresBackgroundAndHolesInALooseBox) {
  // A loose box, twice the object's size, full of ground and sky, and a third of its depth missing.
  const sim::Point3d base = {0, 0, 0};
  testing::Scene scene = testing::RenderScene({{"bucket", base, 0.15, 5}},
                                              testing::CameraFacing(base, 0.15, 2.0, 0.3, 0.8));
  const testing::SceneTruth exact = scene.Truth(0);
  testing::CorruptDepth(&scene.view.depth_mm, 0.33, 0.002, 0.002, 99);
  const Box loose = exact.box.Expanded(0.5, scene.camera.width, scene.camera.height);
  absl::StatusOr<Localization> where = Localize(loose, scene.Camera(), {});
  ASSERT_TRUE(where.ok()) << where.status();
  EXPECT_LT(Distance(*where->map, exact.surface_map), 0.03);
  EXPECT_LT(where->points, static_cast<int>(loose.area()) / 2) << "background pixels were left out";
}

TEST(LocalizationTest, ClearErrorsForBadInput) {
  CameraView view;
  view.intrinsics = {500, 500, 320, 240};
  view.depth.values = cv::Mat(480, 640, CV_16UC1, cv::Scalar(0));
  EXPECT_EQ(Localize({10, 10, 50, 50}, view, {}).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(Localize({-5, 10, 50, 50}, view, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Localize({10, 10, 5, 50}, view, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  view.intrinsics.fx = 0;
  EXPECT_EQ(Localize({10, 10, 50, 50}, view, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
  view.intrinsics.fx = std::nan("");
  EXPECT_EQ(Localize({10, 10, 50, 50}, view, {}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace losae::perception
