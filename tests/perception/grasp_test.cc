// Grasp proposal on synthetic point clouds, and segmentation + grasp on rendered scenes.
#include "services/perception/core/grasp.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"
#include "services/perception/core/segmentation.h"
#include "services/perception/testing/rendered_scene.h"

namespace losae::perception {
namespace {

using geometry::Vec3;

// Points on the surface of an axis-aligned box of the given extents, centred at `centre`, rotated
// by `yaw` about z.
std::vector<Vec3> BoxCloud(Vec3 extents, Vec3 centre, double yaw, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-0.5, 0.5);
  std::uniform_int_distribution<int> face(0, 5);
  std::vector<Vec3> points;
  for (int i = 0; i < n; ++i) {
    double p[3] = {unit(rng) * extents.x, unit(rng) * extents.y, unit(rng) * extents.z};
    const int f = face(rng);
    const double e[3] = {extents.x, extents.y, extents.z};
    p[f / 2] = (f % 2 == 0 ? -0.5 : 0.5) * e[f / 2];
    const double x = std::cos(yaw) * p[0] - std::sin(yaw) * p[1];
    const double y = std::sin(yaw) * p[0] + std::cos(yaw) * p[1];
    points.push_back({centre.x + x, centre.y + y, centre.z + p[2]});
  }
  return points;
}

double AbsDot(const Vec3& a, const Vec3& b) { return std::abs(a.x * b.x + a.y * b.y + a.z * b.z); }

const Vec3 kUp = {0, 0, 1};
const Vec3 kView = {1, 0, -0.3};

TEST(GraspTest, ALongThinToolIsGraspedAcrossItsShaft) {
  for (double yaw : {0.0, 0.5, 1.2, 2.8}) {
    // A 0.8 m handle, 3 cm thick, lying on the ground.
    const auto cloud = BoxCloud({0.8, 0.03, 0.03}, {2, 0, 0.015}, yaw, 3000, 1);
    const GraspResult grasp = ProposeGrasp(cloud, kUp, kView, {});
    ASSERT_TRUE(grasp.found) << grasp.rejection_reason;
    const Vec3 shaft = {std::cos(yaw), std::sin(yaw), 0};
    EXPECT_LT(AbsDot(grasp.best.closing_dir, shaft), 0.1) << "yaw " << yaw;
    EXPECT_NEAR(grasp.best.width, 0.03, 0.005);
    EXPECT_EQ(grasp.best.approach, "top");
    EXPECT_GT(grasp.best.quality, 0.5);
  }
}

TEST(GraspTest, ABoxIsGraspedAcrossItsShortAxis) {
  for (double yaw : {0.0, 0.7, 2.0}) {
    // 30 × 8 × 15 cm standing on the ground: the jaws close across the 8 cm.
    const auto cloud = BoxCloud({0.30, 0.08, 0.15}, {1.5, 0.3, 0.075}, yaw, 4000, 2);
    const GraspResult grasp = ProposeGrasp(cloud, kUp, kView, {});
    ASSERT_TRUE(grasp.found) << grasp.rejection_reason;
    const Vec3 short_axis = {-std::sin(yaw), std::cos(yaw), 0};
    EXPECT_GT(AbsDot(grasp.best.closing_dir, short_axis), 0.95) << "yaw " << yaw;
    EXPECT_NEAR(grasp.best.width, 0.08, 0.01);
    // The pose: x along the approach, y along the closing axis.
    const geometry::Se3 pose = GraspPose(grasp);
    const Vec3 y_axis = {pose.Matrix()[1], pose.Matrix()[4], pose.Matrix()[7]};
    EXPECT_GT(AbsDot(y_axis, short_axis), 0.95);
    EXPECT_NEAR(pose.t.x, 1.5, 0.02);
    EXPECT_NEAR(pose.t.y, 0.3, 0.02);
  }
}

TEST(GraspTest, RejectsObjectsWiderThanTheGripperWithAReason) {
  const auto crate = BoxCloud({0.5, 0.4, 0.3}, {2, 0, 0.15}, 0.3, 3000, 3);
  const GraspResult grasp = ProposeGrasp(crate, kUp, kView, {});
  EXPECT_FALSE(grasp.found);
  EXPECT_NE(grasp.rejection_reason.find("too wide"), std::string::npos) << grasp.rejection_reason;
  EXPECT_NE(grasp.rejection_reason.find("0.165"), std::string::npos) << grasp.rejection_reason;
  // A wider gripper takes it.
  GripperConfig wide;
  wide.max_opening_m = 0.6;
  EXPECT_TRUE(ProposeGrasp(crate, kUp, kView, wide).found);
}

TEST(GraspTest, RejectsCloudsTooSmall) {
  const auto few = BoxCloud({0.05, 0.05, 0.05}, {1, 0, 0}, 0, 20, 4);
  const GraspResult grasp = ProposeGrasp(few, kUp, kView, {});
  EXPECT_FALSE(grasp.found);
  EXPECT_NE(grasp.rejection_reason.find("only 20 points"), std::string::npos);
  GripperConfig bad;
  bad.max_opening_m = -1;
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(SegmentAndGraspTest, RenderedToolBoxIsSegmentedAndGraspable) {
  using testing::CameraFacing;
  const sim::Point3d base = {0, 0, 0};
  const sim::SceneBox tool = {"hammer", base, 0.15, 3};
  for (double range : {1.0, 2.0, 3.0}) {
    const testing::Scene scene = testing::RenderScene({tool, {"post", {0.5, 0.6, 0}, 0.4, -1}},
                                                      CameraFacing(base, 0.15, range, 0.4, 0.9));
    const testing::SceneTruth truth = scene.Truth(0);
    // A detector's box covers only the marker: shrink the true box to its middle 70 %.
    const Box box = {
        truth.box.x_min + 0.15 * truth.box.width(), truth.box.y_min + 0.15 * truth.box.height(),
        truth.box.x_max - 0.15 * truth.box.width(), truth.box.y_max - 0.15 * truth.box.height()};
    const CameraView view = scene.Camera();
    absl::StatusOr<Segmentation> seg = Segment(scene.view.rgb, box, view, {});
    ASSERT_TRUE(seg.ok()) << seg.status();
    const int both = cv::countNonZero(seg->mask & truth.mask);
    const int either = cv::countNonZero(seg->mask | truth.mask);
    EXPECT_GT(static_cast<double>(both) / either, 0.9) << "range " << range;
    // Without the pose only depth and colour separate it from the ground: a looser outline.
    CameraView no_pose = view;
    no_pose.map_T_camera.reset();
    absl::StatusOr<Segmentation> by_colour = Segment(scene.view.rgb, box, no_pose, {});
    ASSERT_TRUE(by_colour.ok());
    const double colour_iou = static_cast<double>(cv::countNonZero(by_colour->mask & truth.mask)) /
                              cv::countNonZero(by_colour->mask | truth.mask);
    printf("range %.0f: IoU with the pose %.3f, without %.3f\n", range,
           static_cast<double>(both) / either, colour_iou);
    EXPECT_GT(colour_iou, 0.5);
    const Vec3 up = view.map_T_camera->Inverse().Apply({0, 0, 1});
    const Vec3 origin = view.map_T_camera->Inverse().Apply({0, 0, 0});
    const GraspResult grasp =
        ProposeGrasp(seg->points_camera, {up.x - origin.x, up.y - origin.y, up.z - origin.z},
                     seg->centroid_camera, {});
    ASSERT_TRUE(grasp.found) << grasp.rejection_reason;
    EXPECT_LE(grasp.best.width, 0.165);
    const cv::Point2d pixel = GraspPixel(grasp.centre, view.intrinsics, seg->mask);
    EXPECT_NE(truth.mask.at<uint8_t>(static_cast<int>(pixel.y), static_cast<int>(pixel.x)), 0)
        << "the pick pixel lies on the object";
  }
}

// Found by tests/fuzz/perception_request_fuzz.cc: a grasp centre all but on the camera plane
// projects 1e18 pixels away, and the pixel's index was taken as an int (undefined behaviour);
// farther still, the squared distances to the mask overflowed to infinity and none was nearest.
TEST(GraspPixelTest, AProjectionFarOutsideTheImageFallsBackToTheNearestMaskPixel) {
  cv::Mat mask(8, 8, CV_8U, cv::Scalar(0));
  mask.at<uint8_t>(2, 5) = 255;
  const Intrinsics intrinsics{10, 10, 4, 4};
  for (const Vec3 centre : {Vec3{-7e9, 0.1, 1e-8}, Vec3{1e300, 0, 1}, Vec3{0, -1e300, 1}}) {
    const cv::Point2d pixel = GraspPixel(centre, intrinsics, mask);
    EXPECT_DOUBLE_EQ(pixel.x, 5.5);
    EXPECT_DOUBLE_EQ(pixel.y, 2.5);
  }
}

}  // namespace
}  // namespace losae::perception
