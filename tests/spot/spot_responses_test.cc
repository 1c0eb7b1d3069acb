// What the client accepts from a robot: a well-formed hand capture, and each way a faulty or
// hostile answer is refused before it reaches the orchestrator.
#include "common/spot_client/responses.h"

#include "common/spot_client/pose_proto.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace losae::spot {
namespace {

namespace api = bosdyn::api;
using ::testing::HasSubstr;

void AddFrame(api::FrameTreeSnapshot* tree, const std::string& child, const std::string& parent,
              double x) {
  api::FrameTreeSnapshot::ParentEdge& edge = (*tree->mutable_child_to_parent_edge_map())[child];
  edge.set_parent_frame_name(parent);
  edge.mutable_parent_tform_child()->mutable_position()->set_x(x);
  edge.mutable_parent_tform_child()->mutable_rotation()->set_w(1);
}

// A 3 × 2 capture: colour and depth, the camera 1.5 m along odom's x.
api::GetImageResponse Capture() {
  api::GetImageResponse response;
  api::ImageResponse* color = response.add_image_responses();
  color->set_status(api::ImageResponse::STATUS_OK);
  color->mutable_source()->set_name(kHandColorSource);
  color->mutable_source()->mutable_pinhole()->mutable_intrinsics()->mutable_focal_length()->set_x(
      100);
  api::ImageCapture* shot = color->mutable_shot();
  shot->mutable_image()->set_cols(3);
  shot->mutable_image()->set_rows(2);
  shot->mutable_image()->set_format(api::Image::FORMAT_RAW);
  shot->mutable_image()->set_data(std::string(18, '\x7f'));
  shot->set_frame_name_image_sensor("hand_color_image_sensor");
  AddFrame(shot->mutable_transforms_snapshot(), "odom", "", 0);
  AddFrame(shot->mutable_transforms_snapshot(), "hand_color_image_sensor", "odom", 1.5);
  shot->mutable_acquisition_time()->set_seconds(1'800'000'000);
  api::ImageResponse* depth = response.add_image_responses();
  depth->set_status(api::ImageResponse::STATUS_OK);
  depth->mutable_source()->set_name(kHandDepthSource);
  depth->mutable_source()->set_depth_scale(1000);
  depth->mutable_shot()->mutable_image()->set_cols(3);
  depth->mutable_shot()->mutable_image()->set_rows(2);
  depth->mutable_shot()->mutable_image()->set_format(api::Image::FORMAT_RAW);
  depth->mutable_shot()->mutable_image()->set_data(std::string(12, '\x01'));
  return response;
}

void ExpectDataLoss(const api::GetImageResponse& response, const std::string& message) {
  absl::StatusOr<HandCapture> capture = HandCaptureFromResponse(response);
  EXPECT_EQ(capture.status().code(), absl::StatusCode::kDataLoss) << capture.status();
  EXPECT_THAT(std::string(capture.status().message()), HasSubstr(message));
}

TEST(HandCaptureTest, AWellFormedCaptureIsTaken) {
  absl::StatusOr<HandCapture> capture = HandCaptureFromResponse(Capture());
  ASSERT_TRUE(capture.ok()) << capture.status();
  EXPECT_EQ(capture->image.width, 3);
  EXPECT_EQ(capture->image.height, 2);
  EXPECT_EQ(capture->image.rgb.size(), 18u);
  EXPECT_EQ(capture->image.depth_mm.size(), 6u);
  EXPECT_EQ(capture->image.depth_mm[0], 0x0101);
  EXPECT_EQ(capture->image.depth_scale, 1000);
  EXPECT_DOUBLE_EQ(capture->image.fx, 100);
  EXPECT_DOUBLE_EQ(capture->image.odom_T_camera.t.x, 1.5);
  EXPECT_EQ(absl::ToUnixSeconds(capture->image.time), 1'800'000'000);
}

// Found while writing tests/fuzz/spot_response_fuzz.cc: sizes were multiplied as size_t from
// int32 headers, so -1 × -1 made one pixel and a 3-byte "image" -1 wide was taken.
TEST(HandCaptureTest, SizesOutsideOneToTheLargestSideAreRefused) {
  for (auto [cols, rows] : {std::pair{-1, -1}, std::pair{0, 2}, std::pair{9000, 1}}) {
    api::GetImageResponse response = Capture();
    api::Image* image = response.mutable_image_responses(0)->mutable_shot()->mutable_image();
    image->set_cols(cols);
    image->set_rows(rows);
    image->set_data(std::string(3, '\0'));
    ExpectDataLoss(response, "each side must be within 1..8192");
  }
}

TEST(HandCaptureTest, MisshapenAnswersAreRefusedNamingTheProblem) {
  api::GetImageResponse response = Capture();
  response.mutable_image_responses(1)->mutable_shot()->mutable_image()->set_cols(4);
  ExpectDataLoss(response, "depth image is 4×2, colour 3×2: they must be aligned");

  response = Capture();
  response.mutable_image_responses(1)->mutable_shot()->mutable_image()->set_data("short");
  ExpectDataLoss(response, "depth image: 5 bytes for 3×2 DEPTH_U16");

  response = Capture();
  response.mutable_image_responses(1)->mutable_source()->set_name(kHandColorSource);
  ExpectDataLoss(response, "expected one hand_color_image and one");

  response = Capture();
  response.mutable_image_responses()->RemoveLast();
  ExpectDataLoss(response, "got 1 images");

  response = Capture();
  response.mutable_image_responses(0)->mutable_shot()->mutable_acquisition_time()->set_seconds(
      250'000'000'000);
  ExpectDataLoss(response, "acquisition_time 250000000000 s 0 ns is out of range");

  response = Capture();
  response.mutable_image_responses(0)->mutable_source()->mutable_pinhole()->mutable_intrinsics()
      ->mutable_principal_point()->set_x(std::nan(""));
  ExpectDataLoss(response, "intrinsics not finite");
}

TEST(HandCaptureTest, AFailedSourceIsTheRobotsError) {
  api::GetImageResponse response = Capture();
  response.mutable_image_responses(1)->set_status(api::ImageResponse::STATUS_IMAGE_DATA_ERROR);
  absl::StatusOr<HandCapture> capture = HandCaptureFromResponse(response);
  EXPECT_TRUE(IsRobotError(capture.status(), RobotError::kUnavailable)) << capture.status();
}

TEST(FrameTreeTest, FramesOfTwoTreesAreNotRelated) {
  api::FrameTreeSnapshot tree;
  AddFrame(&tree, "odom", "", 0);
  AddFrame(&tree, "body", "odom", 2);
  AddFrame(&tree, "vision", "", 0);
  AddFrame(&tree, "hand", "vision", 1);
  absl::StatusOr<geometry::Se3> same = FrameTreeTransform(tree, "odom", "body");
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_DOUBLE_EQ(same->t.x, 2);
  absl::StatusOr<geometry::Se3> apart = FrameTreeTransform(tree, "odom", "hand");
  EXPECT_EQ(apart.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(apart.status().message()), HasSubstr("are in different trees"));
}

}  // namespace
}  // namespace losae::spot
