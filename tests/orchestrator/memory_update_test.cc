// What a stop's frames say about the memory, on its own: which remembered objects a frame should
// have shown (in the picture, in range, not hidden by what stands in front) and the stop's misses.
// Pure: no database, no gRPC.
#include "services/orchestrator/core/memory_update.h"

#include <cmath>

#include "gtest/gtest.h"

namespace losae::orchestrator {
namespace {

// A 640×480 camera at (0, 0, 1) looking along +x (optical z forward, x right, y down), the
// ground flat 1 m below, nothing else: the depth at a pixel is where its ray meets the ground,
// or `wall_m` along the axis when a wall stands that far ahead.
FrameGeometry Camera(double wall_m = 100) {
  FrameGeometry frame;
  // Columns of map_T_camera: camera x (right) = map −y, camera y (down) = map −z, camera z = map x.
  frame.map_T_camera = geometry::Se3::FromMatrix({0, 0, 1}, {0, 0, 1, -1, 0, 0, 0, -1, 0});
  frame.fx = frame.fy = 500;
  frame.cx = 320;
  frame.cy = 240;
  frame.width = 640;
  frame.height = 480;
  frame.depth_m = [wall_m](int, int v) -> std::optional<double> {
    // Rows below the centre see the ground at depth 1 m × fy / (v − cy).
    const double ground = v > 240 ? 500.0 / (v - 240) : 1e9;
    return std::min(ground, wall_m);
  };
  return frame;
}

TEST(MemoryUpdateTest, AnObjectInThePictureAndInRangeShouldShow) {
  const VisibilityConfig config;
  const FrameGeometry frame = Camera();
  EXPECT_TRUE(ShouldShow(config, frame, {2.0, 0.0, 0.5}));   // ahead, half a metre up
  EXPECT_FALSE(ShouldShow(config, frame, {-2.0, 0.0, 0.5}));  // behind the camera
  EXPECT_FALSE(ShouldShow(config, frame, {2.0, 3.0, 0.5}));   // beyond the left edge
  EXPECT_FALSE(ShouldShow(config, frame, {2.0, 1.1, 0.5}));   // inside the edge margin
  EXPECT_FALSE(ShouldShow(config, frame, {4.0, 0.0, 0.5}));   // too far to be read
  EXPECT_FALSE(ShouldShow(config, frame, {0.2, 0.0, 1.0}));   // too near
  EXPECT_TRUE(ShouldShow(config, frame, {2.8, 0.0, 0.1}));  // low, the ground just behind it
}

TEST(MemoryUpdateTest, WhatStandsInFrontHidesAndNoDepthImageSaysNothing) {
  VisibilityConfig config;
  EXPECT_FALSE(ShouldShow(config, Camera(1.2), {2.0, 0.0, 1.0}));  // a wall 1.2 m ahead
  EXPECT_TRUE(ShouldShow(config, Camera(1.8), {2.0, 0.0, 1.0}));   // its own front, 0.2 m short
  FrameGeometry blind = Camera();
  blind.depth_m = nullptr;
  EXPECT_FALSE(ShouldShow(config, blind, {2.0, 0.0, 1.0}));
  config.unread_depth_is_clear = false;
  EXPECT_FALSE(ShouldShow(config, blind, {2.0, 0.0, 1.0}));
}

// As the simulator's and a real depth camera's: no reading where the ray meets nothing within
// range. A thing on a shelf at the camera's height has nothing behind it; gone, it is missed.
TEST(MemoryUpdateTest, NoReadingWhereNothingIsInRangeIsClearUnlessDropoutsAreExpected) {
  VisibilityConfig config;
  FrameGeometry sky = Camera();
  sky.depth_m = [](int, int v) -> std::optional<double> {
    if (v <= 240) return std::nullopt;  // level and above: nothing within range
    return 500.0 / (v - 240);
  };
  EXPECT_TRUE(ShouldShow(config, sky, {2.0, 0.0, 1.0}));  // on a shelf at the camera's height
  EXPECT_FALSE(ShouldShow(config, sky, {2.0, 1.1, 1.0}));  // still not in the edge margin
  config.unread_depth_is_clear = false;
  EXPECT_FALSE(ShouldShow(config, sky, {2.0, 0.0, 1.0}));
  EXPECT_TRUE(ShouldShow(config, sky, {2.0, 0.0, 0.5}));  // below: the ground behind it reads
}

TEST(MemoryUpdateTest, AStopMissesWhatNoFrameShowedAndCountsEachOnce) {
  StopObservations stop;
  const std::vector<RememberedPlace> remembered = {
      {1, "bucket", {2.0, 0.0, 0.5}, std::nullopt},
      {2, "hose", {2.2, 0.3, 0.5}, std::nullopt},
      {3, "rake", {-2, 0, 0.5}, std::nullopt}};
  const FrameGeometry frame = Camera();
  ObjectSighting bucket{"bucket", {2.1, 0.05, 0.5}, 0.9, frame.map_T_camera};
  ObjectSighting far{"crate", {3.5, 0.0, 0.5}, 0.9, frame.map_T_camera};
  stop.AddFrame(frame, {bucket, far}, remembered);
  stop.AddFrame(frame, {}, remembered);  // the hose again not seen: still one miss
  EXPECT_EQ(stop.frames(), 2);
  EXPECT_EQ(stop.Missed(), std::vector<int64_t>{2});  // the rake was behind: no miss
  EXPECT_EQ(stop.matched(), std::set<int64_t>{1});
  // The crate, 3.5 m off, is too far to trust: not a sighting.
  ASSERT_EQ(stop.sightings().size(), 1u);
  EXPECT_EQ(stop.sightings()[0].label, "bucket");
  // One frame is not enough to miss a thing; nor, for a detector that reads things from one side
  // only (max_view_angle), one that looks at it from its other side.
  StopObservations once;
  once.AddFrame(frame, {}, remembered);
  EXPECT_TRUE(once.Missed().empty());
  VisibilityConfig one_sided;
  one_sided.max_view_angle = 1.05;
  StopObservations behind(one_sided);
  std::vector<RememberedPlace> seen_from_beyond = remembered;
  seen_from_beyond[1].seen_from = geometry::Vec3{4.5, 0.3, 1.0};  // the hose, seen from beyond it
  behind.AddFrame(frame, {}, seen_from_beyond);
  behind.AddFrame(frame, {}, seen_from_beyond);
  EXPECT_EQ(behind.Missed(), std::vector<int64_t>{1});  // the bucket only
  StopObservations any_side;  // the default: a thing is read from every side
  any_side.AddFrame(frame, {}, seen_from_beyond);
  any_side.AddFrame(frame, {}, seen_from_beyond);
  EXPECT_EQ(any_side.Missed(), (std::vector<int64_t>{1, 2}));
  seen_from_beyond[1].seen_from = geometry::Vec3{0.5, 0.5, 1.0};  // from this side: it counts
  StopObservations near_side(one_sided);
  near_side.AddFrame(frame, {}, seen_from_beyond);
  near_side.AddFrame(frame, {}, seen_from_beyond);
  EXPECT_EQ(near_side.Missed(), (std::vector<int64_t>{1, 2}));
  // A later frame that shows the hose takes its miss back.
  ObjectSighting hose{"hose", {2.25, 0.3, 0.5}, 0.9, frame.map_T_camera};
  stop.AddFrame(frame, {hose}, remembered);
  EXPECT_TRUE(stop.Missed().empty());
  VisibilityConfig bad;
  bad.max_range_m = 0.1;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace losae::orchestrator
