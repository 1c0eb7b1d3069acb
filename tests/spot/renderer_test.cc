#include "services/spot_sim/render/renderer.h"

#include <cmath>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "opencv2/aruco.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/imgproc.hpp"

namespace losae::sim {
namespace {

using ::testing::Contains;
using ::testing::Not;

std::vector<int> DetectedIds(const RenderedView& view) {
  cv::Mat gray;
  cv::cvtColor(view.rgb, gray, cv::COLOR_RGB2GRAY);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(gray, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_250),
                           corners, ids);
  return ids;
}

TEST(RendererTest, AMarkedBoxInFrontIsVisibleAndItsMarkerDecodes) {
  // Camera 0.6 m up, looking along +x and slightly down at a box 1.5 m ahead on the ground.
  const CameraPose pose = CameraPose::LookAt({0, 0, 0.6}, {1.5, 0, 0.15});
  const std::vector<SceneBox> boxes = {{"hammer", {1.5, 0, 0}, 0.3, 7}};
  RenderedView view = Render(boxes, PinholeCamera{}, pose);
  ASSERT_EQ(view.rgb.cols, 640);
  ASSERT_EQ(view.depth_mm.rows, 480);
  EXPECT_THAT(DetectedIds(view), Contains(7));
  // The front face (x = 1.35) at the image centre, seen along the optical axis.
  double u = 0, v = 0;
  ASSERT_TRUE(Project(PinholeCamera{}, pose, {1.35, 0, 0.15}, &u, &v));
  const double expected = pose.ToCamera({1.35, 0, 0.15}).z;
  const uint16_t depth = view.depth_mm.at<uint16_t>(static_cast<int>(v), static_cast<int>(u));
  EXPECT_NEAR(depth / 1000.0, expected, 0.01);
}

TEST(RendererTest, ANearerBoxOccludesAFartherOne) {
  const CameraPose pose = CameraPose::LookAt({0, 0, 0.4}, {3, 0, 0.2});
  RenderedView both =
      Render({{"near", {1.2, 0, 0}, 0.5, 3}, {"far", {3.0, 0, 0}, 0.3, 9}}, PinholeCamera{}, pose);
  const std::vector<int> ids = DetectedIds(both);
  EXPECT_THAT(ids, Contains(3));
  EXPECT_THAT(ids, Not(Contains(9)));
  RenderedView far_only = Render({{"far", {3.0, 0, 0}, 0.3, 9}}, PinholeCamera{}, pose);
  EXPECT_THAT(DetectedIds(far_only), Contains(9));
}

TEST(RendererTest, TurningTheCameraAwayHidesTheBox) {
  const std::vector<SceneBox> boxes = {{"hammer", {1.5, 0, 0}, 0.3, 7}};
  RenderedView away =
      Render(boxes, PinholeCamera{}, CameraPose::FromYawPitch({0, 0, 0.6}, M_PI / 2, 0.3));
  EXPECT_TRUE(DetectedIds(away).empty());
}

TEST(RendererTest, SkyHasNoDepthAndGroundHasDepth) {
  RenderedView view = Render({}, PinholeCamera{}, CameraPose::FromYawPitch({0, 0, 1.0}, 0, 0.0));
  EXPECT_EQ(view.depth_mm.at<uint16_t>(10, 320), 0);   // above the horizon
  EXPECT_GT(view.depth_mm.at<uint16_t>(470, 320), 0);  // the ground below
}

TEST(RendererTest, CameraFramesRoundTrip) {
  const CameraPose pose = CameraPose::FromYawPitch({1, 2, 0.5}, 0.7, 0.4);
  const Point3d p = {3.0, -1.0, 0.2};
  const Point3d back = pose.ToMap(pose.ToCamera(p));
  EXPECT_NEAR(back.x, p.x, 1e-12);
  EXPECT_NEAR(back.y, p.y, 1e-12);
  EXPECT_NEAR(back.z, p.z, 1e-12);
  // Camera z is forward: a point straight ahead has x = y = 0.
  const Point3d ahead = pose.ToCamera(pose.ToMap({0, 0, 2}));
  EXPECT_NEAR(ahead.x, 0, 1e-12);
  EXPECT_NEAR(ahead.z, 2, 1e-12);
}

}  // namespace
}  // namespace losae::sim
