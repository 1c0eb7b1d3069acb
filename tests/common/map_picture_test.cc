// The map pictures: decoded back with OpenCV, of the size asked for, with the episode drawn on
// the farm; sizes and maps that cannot be drawn are refused with the reason.
#include "common/mapviz/map_picture.h"

#include <vector>

#include "gtest/gtest.h"
#include "opencv2/imgcodecs.hpp"

namespace losae::mapviz {
namespace {

// a (tool storage) — b (tool storage) — c, 10 m apart; a hammer at b.
v1::WaypointGraph Map() {
  v1::WaypointGraph map;
  const char* rooms[] = {"tool storage", "tool storage", ""};
  for (int i = 0; i < 3; ++i) {
    v1::Waypoint* w = map.add_waypoints();
    w->set_id(std::string(1, static_cast<char>('a' + i)));
    w->set_x(10.0 * i);
    w->set_room(rooms[i]);
  }
  for (const auto& [from, to] : {std::pair<const char*, const char*>{"a", "b"}, {"b", "c"}}) {
    v1::Edge* e = map.add_edges();
    e->set_from(from);
    e->set_to(to);
  }
  return map;
}

std::vector<v1::SeenObject> Objects() {
  v1::SeenObject hammer;
  hammer.set_id("o1");
  hammer.set_label("hammer");
  hammer.set_waypoint_id("b");
  hammer.mutable_position()->set_x(10.5);
  return {hammer};
}

cv::Mat Decode(const std::string& png) {
  const std::vector<uint8_t> bytes(png.begin(), png.end());
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

// Pixels of this BGR colour, give or take anti-aliasing.
int Count(const cv::Mat& image, cv::Vec3b colour) {
  int n = 0;
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) n += image.at<cv::Vec3b>(y, x) == colour;
  }
  return n;
}

TEST(MapPictureTest, AnEpisodeIsDrawnAtTheSizeAskedFor) {
  v1::Episode episode;
  episode.set_start_waypoint_id("a");
  episode.mutable_request()->set_target_label("nails");
  episode.set_state(v1::EPISODE_STATE_SUCCEEDED);
  episode.add_stops()->set_waypoint_id("b");
  episode.set_found(true);
  episode.mutable_found_position()->set_x(10.8);
  v1::ScoredObject* p = episode.add_distribution();
  p->set_object_id("o1");
  p->set_probability(1.0);
  for (const PictureSize size : {PictureSize{1100, 800}, PictureSize{320, 240}}) {
    absl::StatusOr<std::string> png = DrawEpisodePng(Map(), "tiny", episode, Objects(), size);
    ASSERT_TRUE(png.ok()) << png.status();
    const cv::Mat image = Decode(*png);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, size.width);
    EXPECT_EQ(image.rows, size.height);
    // The path walked (BGR 200, 90, 20) and the likely hammer (red) are on it.
    EXPECT_GT(Count(image, {200, 90, 20}), 10) << size.width;
    EXPECT_GT(Count(image, {0, 60, 255}), 4) << size.width;
  }
}

TEST(MapPictureTest, TheFarmShowsTheRememberedObjects) {
  absl::StatusOr<std::string> png = DrawFarmPng(Map(), "", Objects(), {640, 480});
  ASSERT_TRUE(png.ok()) << png.status();
  const cv::Mat image = Decode(*png);
  EXPECT_EQ(image.cols, 640);
  EXPECT_EQ(image.rows, 480);
  // Nothing but the farm: a blank map differs from one with the hammer.
  absl::StatusOr<std::string> empty = DrawFarmPng(Map(), "", {}, {640, 480});
  ASSERT_TRUE(empty.ok());
  EXPECT_NE(*png, *empty);
}

TEST(MapPictureTest, SizesAreBoundedAndAnEmptyMapIsRefused) {
  EXPECT_EQ(CheckSize(0, 0)->width, 1100);
  EXPECT_EQ(CheckSize(0, 0)->height, 800);
  EXPECT_EQ(CheckSize(550, 0)->height, 400) << "the default's aspect";
  EXPECT_EQ(CheckSize(0, 400)->width, 550);
  // The aspect cannot be kept within 64..4096: refused, saying what can be given.
  const absl::Status too_high = CheckSize(0, 4096).status();
  EXPECT_EQ(too_high.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_high.message().find("a height of at most 2978"), absl::string_view::npos)
      << too_high;
  EXPECT_EQ(CheckSize(0, 2978)->width, 4094);
  EXPECT_EQ(CheckSize(64, 0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckSize(88, 0)->height, 64);
  EXPECT_EQ(CheckSize(4096, 4096)->width, 4096);
  const absl::Status too_wide = CheckSize(4097, 100).status();
  EXPECT_EQ(too_wide.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(too_wide.message().find("width"), absl::string_view::npos) << too_wide;
  EXPECT_EQ(CheckSize(100, -1).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(CheckSize(100, 10).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(DrawFarmPng(v1::WaypointGraph(), "", {}, {}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace losae::mapviz
